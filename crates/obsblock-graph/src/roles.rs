//! Node roles: actuation nodes `R` (input matrix `B`), the operator's sensors (`C_O`) and the
//! compromised nodes the adversary measures (`C_A`), validated against a network.

use nalgebra::DMatrix;

use crate::error::{Role, RoleError};
use crate::network::Network;

/// The selection matrix with one row `e_v^T` per node of `nodes` (len x n), in the given order.
///
/// `C_O = selection_matrix(n, sensors)`, `C_A = selection_matrix(n, compromised)`, and
/// `B = selection_matrix(n, actuators)^T`.
///
/// # Panics
/// If a node is `>= n`.
pub fn selection_matrix(n: usize, nodes: &[usize]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(nodes.len(), n);
    for (row, &v) in nodes.iter().enumerate() {
        m[(row, v)] = 1.0;
    }
    m
}

/// Check one role set: in range, no repeats, non-empty when required.
pub(crate) fn check_role(
    role: Role,
    nodes: &[usize],
    n: usize,
    may_be_empty: bool,
) -> Result<(), RoleError> {
    if nodes.is_empty() && !may_be_empty {
        return Err(RoleError::Empty { role });
    }
    let mut first_at = std::collections::HashMap::with_capacity(nodes.len());
    for (position, &node) in nodes.iter().enumerate() {
        if node >= n {
            return Err(RoleError::NodeOutOfRange {
                role,
                position,
                node,
                nodes: n,
            });
        }
        if let Some(&first) = first_at.get(&node) {
            return Err(RoleError::Repeated {
                role,
                first,
                second: position,
                node,
            });
        }
        first_at.insert(node, position);
    }
    Ok(())
}

/// Validated node roles of one network (0-based nodes, kept in the order given: column `j` of `B`
/// is actuator `j`, row `j` of `C_O` is sensor `j`).
///
/// Invariants: every node `< node_count()`, no node twice within a set, at least one actuator and
/// one compromised node. Sensors may be empty (a pure state-feedback study), and the sets may
/// overlap: a sensor can be compromised (node 7 in the paper), and an actuator can be compromised
/// (then no vertex cutset exists, see [`minimum_vertex_cutset`](crate::minimum_vertex_cutset)).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Roles {
    nodes: usize,
    actuators: Vec<usize>,
    sensors: Vec<usize>,
    compromised: Vec<usize>,
}

impl Roles {
    /// Validate roles against `network`.
    ///
    /// # Errors
    /// [`RoleError::Empty`] (actuators or compromised), [`RoleError::NodeOutOfRange`],
    /// [`RoleError::Repeated`]; sets are checked in the order actuators, sensors, compromised.
    pub fn new(
        network: &Network,
        actuators: &[usize],
        sensors: &[usize],
        compromised: &[usize],
    ) -> Result<Roles, RoleError> {
        Roles::for_node_count(network.node_count(), actuators, sensors, compromised)
    }

    /// Validate roles against a node count `n`.
    ///
    /// # Errors
    /// As [`Roles::new`].
    pub fn for_node_count(
        n: usize,
        actuators: &[usize],
        sensors: &[usize],
        compromised: &[usize],
    ) -> Result<Roles, RoleError> {
        check_role(Role::Actuators, actuators, n, false)?;
        check_role(Role::Sensors, sensors, n, true)?;
        check_role(Role::Compromised, compromised, n, false)?;
        Ok(Roles {
            nodes: n,
            actuators: actuators.to_vec(),
            sensors: sensors.to_vec(),
            compromised: compromised.to_vec(),
        })
    }

    /// The same roles with another sensor set (e.g. the paper's observer case, sensors {6, 7, 8}).
    ///
    /// # Errors
    /// As [`Roles::new`], for the sensors.
    pub fn with_sensors(&self, sensors: &[usize]) -> Result<Roles, RoleError> {
        Roles::for_node_count(self.nodes, &self.actuators, sensors, &self.compromised)
    }

    /// Number of nodes of the network the roles belong to.
    pub fn node_count(&self) -> usize {
        self.nodes
    }

    /// Actuation nodes `r_1..r_q` (0-based).
    pub fn actuators(&self) -> &[usize] {
        &self.actuators
    }

    /// Operator sensors `z_1..z_h` (0-based).
    pub fn sensors(&self) -> &[usize] {
        &self.sensors
    }

    /// Compromised nodes `s_1..s_m` (0-based).
    pub fn compromised(&self) -> &[usize] {
        &self.compromised
    }

    /// The nodes of a role set.
    pub fn nodes_of(&self, role: Role) -> &[usize] {
        match role {
            Role::Actuators => &self.actuators,
            Role::Sensors => &self.sensors,
            Role::Compromised => &self.compromised,
        }
    }

    /// `B` (n x q): column `j` is `e_{r_j}`.
    pub fn input_matrix(&self) -> DMatrix<f64> {
        selection_matrix(self.nodes, &self.actuators).transpose()
    }

    /// `C_O` (h x n): row `j` is `e_{z_j}^T`.
    pub fn sensor_matrix(&self) -> DMatrix<f64> {
        selection_matrix(self.nodes, &self.sensors)
    }

    /// `C_A` (m x n): row `j` is `e_{s_j}^T`.
    pub fn adversary_matrix(&self) -> DMatrix<f64> {
        selection_matrix(self.nodes, &self.compromised)
    }
}
