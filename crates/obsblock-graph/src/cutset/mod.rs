//! Minimum vertex cutsets between the actuation nodes and the compromised nodes (Corollaries 1 and
//! 3 of the paper), by max-flow on the node-split network (Menger's theorem).
//!
//! # Direction
//! Influence flows along arcs `i -> k` (row `k` of `L` depends on `x_i`). A cutset must block every
//! directed path from an actuator to a compromised node; for undirected networks that is every path.
//! An arc from a compromised node back to an actuator is harmless.
//!
//! # Construction
//! Every node `v` becomes `v_in -> v_out` with capacity 1 (unbounded for actuators and compromised
//! nodes, which may not be cut); every arc `i -> k` becomes `i_out -> k_in` with unbounded capacity; a
//! source feeds every actuator and every compromised node drains into a sink. By Menger's theorem
//! the maximum number of node-disjoint actuator-to-compromised paths equals the size of a minimum
//! cutset; they are found by breadth-first augmenting paths on the implicit residual network (see
//! `paths.rs`): O(c (n + arcs)) time for a cutset of size c, O(n) memory beyond the network, no
//! recursion.
//!
//! # Which minimum cutset
//! Among all minimum cutsets the one closest to the compromised nodes (the unique one whose
//! compromised side is smallest), read off the residual network from the sink. Everything is
//! processed in ascending node order, so the answer is a function of the network alone.

mod paths;

use paths::DisjointPaths;

use crate::error::{CutsetError, Role};
use crate::network::Network;
use crate::roles::check_role;

/// A vertex cutset and the two sides it separates (0-based nodes, each list ascending).
///
/// Guarantees: `cut`, `actuator_side` and `compromised_side` partition the nodes; every actuator is
/// in `actuator_side`, every compromised node in `compromised_side`; no arc leads from
/// `actuator_side` into `compromised_side`. `compromised_side` is the smallest set with these
/// properties for this cut: the nodes that can still influence a compromised node once the cut is
/// removed (so `L[V_2, V_2]` has as few eigenvalues to avoid as possible). Nodes linked to neither
/// side go to `actuator_side`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cutset {
    /// `V_cut`: the nodes to block at instead of the compromised nodes.
    pub cut: Vec<usize>,
    /// `V_1`: holds every actuator and no compromised node.
    pub actuator_side: Vec<usize>,
    /// `V_2`: holds every compromised node and no actuator.
    pub compromised_side: Vec<usize>,
}

impl Cutset {
    /// Number of cut nodes `|V_cut|`.
    pub fn size(&self) -> usize {
        self.cut.len()
    }
}

/// A minimum set of nodes, none of them actuators or compromised, whose removal blocks every
/// directed path from an actuator to a compromised node; with the two sides it separates.
///
/// The cut is empty when no such path exists. Runs in O(c (n + arcs)) for a cutset of size c.
///
/// # Errors
/// [`CutsetError::Roles`] for an empty, out-of-range or repeated set;
/// [`CutsetError::ActuatorCompromised`] when a node is in both sets;
/// [`CutsetError::ActuatorAdjacentToCompromised`] when an arc leads from an actuator straight to a
/// compromised node (the first such pair in ascending order).
///
/// # Example
/// ```
/// use obsblock_graph::{Edge, Network, minimum_vertex_cutset};
/// // A path 1 - 2 - 3: node 2 separates node 1 from node 3.
/// let net = Network::from_edges(3, false, [Edge::unit(0, 1), Edge::unit(1, 2)]).unwrap();
/// let cut = minimum_vertex_cutset(&net, &[0], &[2]).unwrap();
/// assert_eq!(cut.cut, vec![1]);
/// ```
pub fn minimum_vertex_cutset(
    network: &Network,
    actuators: &[usize],
    compromised: &[usize],
) -> Result<Cutset, CutsetError> {
    let n = network.node_count();
    check_role(Role::Actuators, actuators, n, false)?;
    check_role(Role::Compromised, compromised, n, false)?;
    let mut is_actuator = vec![false; n];
    for &a in actuators {
        is_actuator[a] = true;
    }
    let mut is_compromised = vec![false; n];
    for &c in compromised {
        is_compromised[c] = true;
    }
    if let Some(node) = (0..n).find(|&v| is_actuator[v] && is_compromised[v]) {
        return Err(CutsetError::ActuatorCompromised { node });
    }
    for a in (0..n).filter(|&v| is_actuator[v]) {
        if let Some(&c) = network
            .out_neighbours(a)
            .iter()
            .find(|&&c| is_compromised[c])
        {
            return Err(CutsetError::ActuatorAdjacentToCompromised {
                actuator: a,
                compromised: c,
            });
        }
    }

    let mut paths = DisjointPaths::new(network, &is_actuator, &is_compromised);
    paths.maximize();
    let reaches_sink = paths.reaching_sink();
    let cut: Vec<usize> = (0..n)
        .filter(|&v| reaches_sink[2 * v + 1] && !reaches_sink[2 * v])
        .collect();

    // V_2: nodes that can influence a compromised node along arcs avoiding the cut.
    let mut in_cut = vec![false; n];
    for &v in &cut {
        in_cut[v] = true;
    }
    let mut on_compromised_side = vec![false; n];
    let mut stack: Vec<usize> = compromised.to_vec();
    for &c in compromised {
        on_compromised_side[c] = true;
    }
    while let Some(k) = stack.pop() {
        for &i in network.in_neighbours(k) {
            if !in_cut[i] && !on_compromised_side[i] {
                on_compromised_side[i] = true;
                stack.push(i);
            }
        }
    }
    let compromised_side: Vec<usize> = (0..n).filter(|&v| on_compromised_side[v]).collect();
    let actuator_side: Vec<usize> = (0..n)
        .filter(|&v| !on_compromised_side[v] && !in_cut[v])
        .collect();
    Ok(Cutset {
        cut,
        actuator_side,
        compromised_side,
    })
}
