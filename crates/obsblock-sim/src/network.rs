//! The plant `x' = -L x + B u`, `y_O = C_O x`, `y_A = C_A x`, and the gains that close loops on it.

use nalgebra::{DMatrix, DVector};

use crate::SimError;
use crate::error::{check_finite_matrix, check_finite_vector, check_shape};
use crate::operator::LinearOperator;

/// A small matrix kept as its nonzeros: `B`, `C_O`, `C_A` are selectors (one 1 per column or
/// row), so a product with them costs as many flops as they have nonzeros.
#[derive(Debug, Clone)]
pub(crate) struct Sparse {
    rows: usize,
    entries: Vec<(usize, usize, f64)>,
}

impl Sparse {
    pub(crate) fn from_dense(m: &DMatrix<f64>) -> Self {
        let mut entries = Vec::new();
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                if m[(i, j)] != 0.0 {
                    entries.push((i, j, m[(i, j)]));
                }
            }
        }
        Self {
            rows: m.nrows(),
            entries,
        }
    }

    /// `y += alpha * M x`.
    pub(crate) fn mul_add(&self, alpha: f64, x: &[f64], y: &mut [f64]) {
        for &(i, j, v) in &self.entries {
            y[i] += alpha * v * x[j];
        }
    }

    /// `M x` as a new vector.
    pub(crate) fn mul(&self, x: &[f64]) -> Vec<f64> {
        self.mul_at(&|j| x[j])
    }

    /// `M x` for an `x` given entry by entry (only the [`Sparse::columns`] are read).
    pub(crate) fn mul_at(&self, x: &dyn Fn(usize) -> f64) -> Vec<f64> {
        let mut y = vec![0.0; self.rows];
        for &(i, j, v) in &self.entries {
            y[i] += v * x(j);
        }
        y
    }

    /// The columns that hold nonzeros (with repeats).
    pub(crate) fn columns(&self) -> impl Iterator<Item = usize> + '_ {
        self.entries.iter().map(|e| e.1)
    }
}

/// Rows `e_i^T` for the given 0-based nodes: the output matrix of sensors at those nodes
/// (transpose it for an input matrix `B`).
pub fn selector(n: usize, nodes: &[usize]) -> Result<DMatrix<f64>, SimError> {
    let mut c = DMatrix::zeros(nodes.len(), n);
    for (r, &i) in nodes.iter().enumerate() {
        if i >= n {
            return Err(SimError::DimensionMismatch {
                what: "node list".into(),
                expected: format!("nodes in 1..={n}"),
                found: format!("node {}", i + 1),
            });
        }
        c[(r, i)] = 1.0;
    }
    Ok(c)
}

/// The node a row (of an output matrix) or column (of an input matrix) selects, when it is a unit
/// vector `e_i`; used to label traces by node.
pub(crate) fn selected_node(v: impl Iterator<Item = f64>) -> Option<usize> {
    let mut node = None;
    for (i, x) in v.enumerate() {
        if x == 1.0 && node.is_none() {
            node = Some(i);
        } else if x != 0.0 {
            return None;
        }
    }
    node
}

/// The network dynamics `x' = -L x + B u` with the operator's outputs `y_O = C_O x` and the
/// adversary's outputs `y_A = C_A x`. `M` is the Laplacian (dense or sparse; note the sign: the
/// operator is `L`, the dynamics `-L`).
#[derive(Debug, Clone)]
pub struct Network<M> {
    laplacian: M,
    b: DMatrix<f64>,
    c_o: DMatrix<f64>,
    c_a: DMatrix<f64>,
    pub(crate) b_sparse: Sparse,
    pub(crate) c_o_sparse: Sparse,
    pub(crate) c_a_sparse: Sparse,
}

impl<M: LinearOperator> Network<M> {
    /// A network from its Laplacian `L` (n x n), input matrix `B` (n x q), operator's output
    /// matrix `C_O` (h x n) and adversary's output matrix `C_A` (m x n).
    pub fn new(
        laplacian: M,
        b: DMatrix<f64>,
        c_o: DMatrix<f64>,
        c_a: DMatrix<f64>,
    ) -> Result<Self, SimError> {
        let n = laplacian.dim();
        if n == 0 {
            return Err(SimError::DimensionMismatch {
                what: "Laplacian".into(),
                expected: "at least one node".into(),
                found: "an empty matrix".into(),
            });
        }
        check_shape("input matrix B", &b, n, b.ncols())?;
        check_shape("operator's output matrix C_O", &c_o, c_o.nrows(), n)?;
        check_shape("adversary's output matrix C_A", &c_a, c_a.nrows(), n)?;
        check_finite_matrix("input matrix B", &b)?;
        check_finite_matrix("operator's output matrix C_O", &c_o)?;
        check_finite_matrix("adversary's output matrix C_A", &c_a)?;
        let (b_sparse, c_o_sparse, c_a_sparse) = (
            Sparse::from_dense(&b),
            Sparse::from_dense(&c_o),
            Sparse::from_dense(&c_a),
        );
        Ok(Self {
            laplacian,
            b,
            c_o,
            c_a,
            b_sparse,
            c_o_sparse,
            c_a_sparse,
        })
    }

    /// A network with actuators, sensors and compromised nodes given as 0-based node indices
    /// (`B = [e_r1 .. e_rq]`, `C_O` rows `e_z^T`, `C_A` rows `e_s^T`).
    pub fn with_nodes(
        laplacian: M,
        actuators: &[usize],
        sensors: &[usize],
        compromised: &[usize],
    ) -> Result<Self, SimError> {
        let n = laplacian.dim();
        let b = selector(n, actuators)?.transpose();
        Self::new(
            laplacian,
            b,
            selector(n, sensors)?,
            selector(n, compromised)?,
        )
    }

    /// Number of nodes n.
    pub fn nodes(&self) -> usize {
        self.laplacian.dim()
    }

    /// Number of inputs q.
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }

    /// The Laplacian `L`.
    pub fn laplacian(&self) -> &M {
        &self.laplacian
    }

    /// The input matrix `B` (n x q).
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }

    /// The operator's output matrix `C_O` (h x n).
    pub fn c_o(&self) -> &DMatrix<f64> {
        &self.c_o
    }

    /// The adversary's output matrix `C_A` (m x n).
    pub fn c_a(&self) -> &DMatrix<f64> {
        &self.c_a
    }
}

/// A state-feedback gain `F2` (q x n), dense or in low-rank form `F2 = G W^T` (G q x r, W n x r).
///
/// The observability-blocking gain is rank one, `F2 = g w_p^T / (w_p^T vhat)`, so on a large
/// network a product `F2 x` costs one dot product instead of q n flops.
#[derive(Debug, Clone, PartialEq)]
pub enum Gain {
    /// The full q x n matrix.
    Dense(DMatrix<f64>),
    /// `F2 = g w^T`, `g` q x r, `w` n x r.
    LowRank {
        /// Left factor (q x r).
        g: DMatrix<f64>,
        /// Right factor (n x r).
        w: DMatrix<f64>,
    },
}

impl Gain {
    /// The blocking gain `F2 = g w^T / (w^T vhat)` from the actuation direction `g` (length q),
    /// the left eigenvector `w` of `L` for the blocked eigenvalue and the blocked eigenvector `vhat`.
    pub fn rank_one(
        g: &DVector<f64>,
        w: &DVector<f64>,
        vhat: &DVector<f64>,
    ) -> Result<Self, SimError> {
        if w.len() != vhat.len() {
            return Err(SimError::DimensionMismatch {
                what: "rank-one gain".into(),
                expected: format!("w and vhat of equal length ({})", w.len()),
                found: format!("vhat of length {}", vhat.len()),
            });
        }
        check_finite_vector("actuation direction g", g.as_slice())?;
        check_finite_vector("left eigenvector w", w.as_slice())?;
        check_finite_vector("blocked eigenvector vhat", vhat.as_slice())?;
        let d = w.dot(vhat);
        if d.is_nan() || d.abs() <= 1e-12 * w.norm() * vhat.norm() {
            return Err(SimError::DegenerateRankOne { denominator: d });
        }
        let g = DMatrix::from_column_slice(g.len(), 1, g.as_slice());
        let w = DMatrix::from_column_slice(w.len(), 1, w.as_slice()) / d;
        Ok(Self::LowRank { g, w })
    }

    /// Rows q.
    pub fn rows(&self) -> usize {
        match self {
            Self::Dense(f) => f.nrows(),
            Self::LowRank { g, .. } => g.nrows(),
        }
    }

    /// Columns n.
    pub fn cols(&self) -> usize {
        match self {
            Self::Dense(f) => f.ncols(),
            Self::LowRank { w, .. } => w.nrows(),
        }
    }

    /// The full q x n matrix.
    pub fn to_dense(&self) -> DMatrix<f64> {
        match self {
            Self::Dense(f) => f.clone(),
            Self::LowRank { g, w } => g * w.transpose(),
        }
    }

    fn check(&self, q: usize, n: usize) -> Result<(), SimError> {
        match self {
            Self::Dense(f) => {
                check_shape("state-feedback gain F2", f, q, n)?;
                check_finite_matrix("state-feedback gain F2", f)
            }
            Self::LowRank { g, w } => {
                check_shape("left factor G of F2", g, q, g.ncols())?;
                check_shape("right factor W of F2", w, n, g.ncols())?;
                check_finite_matrix("left factor G of F2", g)?;
                check_finite_matrix("right factor W of F2", w)
            }
        }
    }

    /// `y += alpha * F2 x`.
    pub(crate) fn mul_add(&self, alpha: f64, x: &[f64], y: &mut [f64]) {
        self.mul_add_dots(alpha, &self.dots(x), y);
    }

    /// The linear functionals of `x` that `F2 x` is made of: `W^T x` for a low-rank gain, the
    /// rows' products `F2 x` for a dense one.
    pub(crate) fn dots(&self, x: &[f64]) -> Vec<f64> {
        match self {
            Self::Dense(f) => {
                let mut d = vec![0.0; f.nrows()];
                for (j, &xj) in x.iter().enumerate() {
                    for (di, fij) in d.iter_mut().zip(f.column(j).iter()) {
                        *di += fij * xj;
                    }
                }
                d
            }
            Self::LowRank { w, .. } => w
                .column_iter()
                .map(|c| crate::vector::dot(c.as_slice(), x))
                .collect(),
        }
    }

    /// `y += alpha * F2 x` from [`Gain::dots`] of `x`.
    pub(crate) fn mul_add_dots(&self, alpha: f64, dots: &[f64], y: &mut [f64]) {
        match self {
            Self::Dense(_) => y.iter_mut().zip(dots).for_each(|(yi, d)| *yi += alpha * d),
            Self::LowRank { g, .. } => {
                for (gk, &t) in g.column_iter().zip(dots) {
                    for (yi, gik) in y.iter_mut().zip(gk.iter()) {
                        *yi += alpha * gik * t;
                    }
                }
            }
        }
    }

    /// Row i of `F2` times `x`.
    pub(crate) fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        match self {
            Self::Dense(f) => f.row(i).iter().zip(x).map(|(a, b)| a * b).sum(),
            Self::LowRank { g, w } => (0..g.ncols())
                .map(|k| g[(i, k)] * crate::vector::dot(w.column(k).as_slice(), x))
                .sum(),
        }
    }
}

/// One observer of the distributed scheme: the local output matrix `C_Oi` (h_i x n) and gain
/// `K_i` (n x h_i).
#[derive(Debug, Clone, PartialEq)]
pub struct LocalObserver {
    /// The observer's output matrix `C_Oi`.
    pub c_o: DMatrix<f64>,
    /// The observer gain `K_i`.
    pub k: DMatrix<f64>,
}

/// How the loop is closed.
#[derive(Debug, Clone, PartialEq)]
pub enum Controller {
    /// No control: `x' = -L x`.
    Open,
    /// Static output feedback `u = -F1 y_O` (F1 q x h): `x' = -(L + B F1 C_O) x`.
    OutputFeedback {
        /// The gain `F1`.
        f1: DMatrix<f64>,
    },
    /// Ideal state feedback `u = -F2 x` (the loop the observer-based design converges to).
    StateFeedback {
        /// The gain `F2`.
        f2: Gain,
    },
    /// One Luenberger observer `xhat' = -L xhat + B u + K (y_O - C_O xhat)` and `u = -F2 xhat`.
    ObserverBased {
        /// The gain `F2`.
        f2: Gain,
        /// The observer gain `K` (n x h).
        k: DMatrix<f64>,
    },
    /// One observer per actuation node i with its own `C_Oi`, `K_i`; `u_i = -f_i^T xhat_i`,
    /// `f_i^T` row i of `F2`; every observer sees the shared `u`.
    Distributed {
        /// The gain `F2`; row i belongs to actuation node i.
        f2: Gain,
        /// The observers, one per input, in input order.
        observers: Vec<LocalObserver>,
    },
}

impl Controller {
    /// A short name: `open`, `output feedback`, `state feedback`, `observer-based`, `distributed`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Open => "open",
            Self::OutputFeedback { .. } => "output feedback",
            Self::StateFeedback { .. } => "state feedback",
            Self::ObserverBased { .. } => "observer-based",
            Self::Distributed { .. } => "distributed",
        }
    }

    /// Check the gains fit a network with n nodes, q inputs and h operator outputs.
    pub(crate) fn check(&self, n: usize, q: usize, h: usize) -> Result<(), SimError> {
        match self {
            Self::Open => Ok(()),
            Self::OutputFeedback { f1 } => {
                check_shape("output-feedback gain F1", f1, q, h)?;
                check_finite_matrix("output-feedback gain F1", f1)
            }
            Self::StateFeedback { f2 } => f2.check(q, n),
            Self::ObserverBased { f2, k } => {
                f2.check(q, n)?;
                check_shape("observer gain K", k, n, h)?;
                check_finite_matrix("observer gain K", k)
            }
            Self::Distributed { f2, observers } => {
                f2.check(q, n)?;
                if observers.len() != q {
                    return Err(SimError::DimensionMismatch {
                        what: "distributed observers".into(),
                        expected: format!("one observer per input ({q})"),
                        found: format!("{} observers", observers.len()),
                    });
                }
                for (i, o) in observers.iter().enumerate() {
                    let which = i + 1;
                    check_shape(
                        &format!("output matrix C_O{which} of observer {which}"),
                        &o.c_o,
                        o.c_o.nrows(),
                        n,
                    )?;
                    check_shape(
                        &format!("gain K_{which} of observer {which}"),
                        &o.k,
                        n,
                        o.c_o.nrows(),
                    )?;
                    check_finite_matrix(&format!("output matrix C_O{which}"), &o.c_o)?;
                    check_finite_matrix(&format!("gain K_{which}"), &o.k)?;
                }
                Ok(())
            }
        }
    }
}
