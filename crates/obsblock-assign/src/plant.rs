//! The plant `x' = -L x + B u`, `y_O = C_O x`, `y_A = C_A x`, described by the matrix `L` and three
//! node sets in general labelling (no relabelling to "actuators first, compromised last").

use nalgebra::{DMatrix, DVector};
use obsblock_graph::selection_matrix;
use obsblock_linalg::C64;

use crate::DesignError;

/// A network plant: the state matrix is `-L`; `B`, `C_O`, `C_A` select nodes.
///
/// Node indices are 0-based here (1-based in files and messages). `L` need not be a Laplacian:
/// the designs hold for any real square state matrix `-L` (the paper's remark 3 of Section III-A).
#[derive(Debug, Clone)]
pub struct Plant {
    laplacian: DMatrix<f64>,
    actuators: Vec<usize>,
    sensors: Vec<usize>,
    compromised: Vec<usize>,
    symmetric: bool,
    scale: f64,
}

impl Plant {
    /// Validate and build a plant. Errors name the offending node (1-based): out of range, repeated,
    /// empty actuator or compromised set, non-square or non-finite `L`. Sensors may be empty
    /// (state feedback needs none; output feedback and observers do).
    pub fn new(
        laplacian: DMatrix<f64>,
        actuators: Vec<usize>,
        sensors: Vec<usize>,
        compromised: Vec<usize>,
    ) -> Result<Self, DesignError> {
        let invalid = |reason: String| DesignError::InvalidPlant { reason };
        let n = laplacian.nrows();
        if n == 0 || laplacian.ncols() != n {
            return Err(invalid(format!(
                "L must be square and non-empty, got {} x {}",
                n,
                laplacian.ncols()
            )));
        }
        if let Some(k) = laplacian.iter().position(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "L({}, {}) is not finite",
                k % n + 1,
                k / n + 1
            )));
        }
        check_roles(n, &actuators, &sensors, &compromised).map_err(invalid)?;
        let symmetric = is_symmetric(&laplacian);
        let scale = norm_scale(&laplacian);
        Ok(Self {
            laplacian,
            actuators,
            sensors,
            compromised,
            symmetric,
            scale,
        })
    }

    /// `L + B F`, the closed loop of the state-space gain `gain` (q x n, rows in actuator order;
    /// the state matrix is its negative).
    pub fn closed_loop(&self, gain: &DMatrix<f64>) -> DMatrix<f64> {
        let mut l_cl = self.laplacian.clone();
        for (j, &r) in self.actuators.iter().enumerate() {
            let mut row = l_cl.row_mut(r);
            row += gain.row(j);
        }
        l_cl
    }

    /// The matrix `L` (the state matrix is `-L`).
    pub fn laplacian(&self) -> &DMatrix<f64> {
        &self.laplacian
    }

    /// Number of nodes `n`.
    pub fn node_count(&self) -> usize {
        self.laplacian.nrows()
    }

    /// Actuation nodes `r_1..r_q` (0-based), in the order gains are reported.
    pub fn actuators(&self) -> &[usize] {
        &self.actuators
    }

    /// Sensor nodes `z_1..z_h` (0-based), in the order of `y_O`.
    pub fn sensors(&self) -> &[usize] {
        &self.sensors
    }

    /// Compromised nodes `s_1..s_m` (0-based), in the order of `y_A`.
    pub fn compromised(&self) -> &[usize] {
        &self.compromised
    }

    /// `||C_A v|| / ||v||`: how much of the direction `v` the adversary sees (0: hidden).
    pub fn visibility(&self, v: &DVector<C64>) -> f64 {
        v.select_rows(self.compromised.iter()).norm() / v.norm()
    }

    /// Whether `L` is exactly symmetric (an undirected network): real spectrum, `w_p = v_p`.
    pub fn is_symmetric(&self) -> bool {
        self.symmetric
    }

    /// `max(||L||_1, ||L||_inf)`, the scale every tolerance is relative to (an upper bound on
    /// `||L||_2`, exact up to a factor `sqrt(n)`, and cheap).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The same plant with other sensors (e.g. to compare sensor placements).
    pub fn with_sensors(&self, sensors: Vec<usize>) -> Result<Self, DesignError> {
        Self::new(
            self.laplacian.clone(),
            self.actuators.clone(),
            sensors,
            self.compromised.clone(),
        )
    }

    /// `B` (n x q), columns `e_r` in actuator order.
    pub fn input_matrix(&self) -> DMatrix<f64> {
        selection_matrix(self.node_count(), &self.actuators).transpose()
    }

    /// `C_O` (h x n), rows `e_z^T` in sensor order.
    pub fn sensor_matrix(&self) -> DMatrix<f64> {
        selection_matrix(self.node_count(), &self.sensors)
    }

    /// `C_A` (m x n), rows `e_s^T` in compromised order.
    pub fn adversary_matrix(&self) -> DMatrix<f64> {
        selection_matrix(self.node_count(), &self.compromised)
    }
}

fn is_symmetric(a: &DMatrix<f64>) -> bool {
    let n = a.nrows();
    (0..n).all(|j| (j + 1..n).all(|i| a[(i, j)] == a[(j, i)]))
}

pub(crate) fn norm_scale(a: &DMatrix<f64>) -> f64 {
    let one = a
        .column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let inf = a
        .row_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    one.max(inf)
}

/// The node sets of a plant on `n` nodes, checked alike by both engines: every node in range
/// and listed once per set, at least one actuator and one compromised node (sensors may be
/// empty). The message names the node 1-based.
pub fn check_roles(
    n: usize,
    actuators: &[usize],
    sensors: &[usize],
    compromised: &[usize],
) -> Result<(), String> {
    for (name, set) in [
        ("actuators", actuators),
        ("sensors", sensors),
        ("compromised", compromised),
    ] {
        let mut seen = vec![false; n];
        for (pos, &k) in set.iter().enumerate() {
            if k >= n {
                return Err(format!(
                    "{name}, entry {}: node {} is out of range 1..={n}",
                    pos + 1,
                    k + 1
                ));
            }
            if seen[k] {
                return Err(format!("{name}: node {} is listed twice", k + 1));
            }
            seen[k] = true;
        }
    }
    if actuators.is_empty() {
        return Err("there are no actuators: give at least one actuation node".into());
    }
    if compromised.is_empty() {
        return Err("there are no compromised nodes: nothing to block".into());
    }
    Ok(())
}
