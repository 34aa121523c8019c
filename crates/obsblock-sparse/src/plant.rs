//! The plant on a sparse Laplacian: `L` in CSR, the three node sets, symmetry and the norm scale,
//! and the `O(nnz)` products every other module builds on (parallel over rows with rayon for
//! large networks).

use std::sync::OnceLock;

use obsblock_graph::{CsrMatrix, Network};
use obsblock_linalg::C64;
use rayon::prelude::*;

use crate::SparseError;

use crate::kernel::{Kernel, PAR_CHUNK};

/// A network plant `x' = -L x + B u`, `y_O = C_O x`, `y_A = C_A x`, with `L` sparse.
///
/// Node indices are 0-based here and 1-based in messages.
#[derive(Debug, Clone)]
pub struct SparsePlant {
    /// `L` in CSR, dropped when the kernel holds all of it (every network's Laplacian does)
    /// and built again from the kernel on first use: the products need only the kernel, and at
    /// 10^7 nodes the CSR is 1.2 GB the Lanczos run would otherwise keep beside its basis.
    laplacian: OnceLock<CsrMatrix>,
    kernel: Kernel,
    actuators: Vec<usize>,
    sensors: Vec<usize>,
    compromised: Vec<usize>,
    symmetric: bool,
    scale: f64,
}

impl SparsePlant {
    /// Validate and build a plant, with the same rules (and the same scale) as the dense
    /// `obsblock_assign::Plant`: square finite `L`, node ids in range and not repeated, at least
    /// one actuator and one compromised node. `O(nnz)`.
    pub fn new(
        laplacian: CsrMatrix,
        actuators: Vec<usize>,
        sensors: Vec<usize>,
        compromised: Vec<usize>,
    ) -> Result<Self, SparseError> {
        Self::build(laplacian, actuators, sensors, compromised, false)
    }

    /// [`SparsePlant::new`]; with `undirected`, `L` is known to be symmetric (an undirected
    /// network's, by construction) and not tested (at 10^7 nodes the test is seconds of random
    /// reads).
    fn build(
        laplacian: CsrMatrix,
        actuators: Vec<usize>,
        sensors: Vec<usize>,
        compromised: Vec<usize>,
        undirected: bool,
    ) -> Result<Self, SparseError> {
        let invalid = |reason: String| SparseError::InvalidPlant { reason };
        let n = laplacian.nrows();
        if n == 0 || laplacian.ncols() != n {
            return Err(invalid(format!(
                "L must be square and non-empty, got {} x {}",
                n,
                laplacian.ncols()
            )));
        }
        for r in 0..n {
            let (cols, vals) = laplacian.row(r);
            if let Some(p) = vals.iter().position(|x| !x.is_finite()) {
                return Err(invalid(format!(
                    "L({}, {}) is not finite",
                    r + 1,
                    cols[p] + 1
                )));
            }
        }
        obsblock_assign::check_roles(n, &actuators, &sensors, &compromised).map_err(invalid)?;
        // Both without a transpose (at 10^7 nodes 1.7 GB, and 7% of a design's page faults).
        let symmetric = undirected || laplacian.is_symmetric();
        let scale = if symmetric {
            laplacian.norm_inf()
        } else {
            laplacian.norm_inf().max(laplacian.norm_one())
        };
        let kernel = Kernel::new(&laplacian)?;
        let kept = OnceLock::new();
        if !kernel.holds(&laplacian) {
            kept.get_or_init(|| laplacian);
        }
        Ok(Self {
            kernel,
            laplacian: kept,
            actuators,
            sensors,
            compromised,
            symmetric,
            scale,
        })
    }

    /// The plant of a network with the given roles (`L` from [`Network::laplacian_csr`]).
    pub fn from_network(
        network: &Network,
        actuators: &[usize],
        sensors: &[usize],
        compromised: &[usize],
    ) -> Result<Self, SparseError> {
        Self::build(
            network.laplacian_csr(),
            actuators.to_vec(),
            sensors.to_vec(),
            compromised.to_vec(),
            !network.is_directed(),
        )
    }

    /// `L` in CSR (rebuilt from the product kernel on the first call when it was dropped,
    /// `O(nnz)`).
    pub fn laplacian(&self) -> &CsrMatrix {
        self.laplacian.get_or_init(|| self.kernel.to_csr())
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.kernel.dim()
    }

    /// Number of stored entries of `L` (the cost of one product).
    pub fn nnz(&self) -> usize {
        self.kernel.nnz()
    }

    /// Actuation nodes, in gain-row order.
    pub fn actuators(&self) -> &[usize] {
        &self.actuators
    }

    /// Sensor nodes, in `y_O` order.
    pub fn sensors(&self) -> &[usize] {
        &self.sensors
    }

    /// Compromised nodes, in `y_A` order.
    pub fn compromised(&self) -> &[usize] {
        &self.compromised
    }

    /// `L` is exactly symmetric (undirected network).
    pub fn is_symmetric(&self) -> bool {
        self.symmetric
    }

    /// `max(||L||_1, ||L||_inf)`, the scale of every tolerance (as on the dense path).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// `y = L x` (real), parallel over row blocks for large `n`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.kernel.apply(x, y);
    }

    /// `y = L x` (complex).
    pub fn apply_complex(&self, x: &[C64], y: &mut [C64]) {
        self.kernel.apply(x, y);
    }

    /// `y_r = f((L x)_r, x_r, y_r)` in one pass (a product fused with an elementwise update).
    pub(crate) fn update<T: obsblock_graph::KernelScalar>(
        &self,
        x: &[T],
        y: &mut [T],
        f: impl Fn(T, T, T) -> T + Sync,
    ) {
        self.kernel.update(x, y, f);
    }
}

/// The diagonal of `a` (GMRES's Jacobi preconditioner, Gershgorin's disc centres).
pub(crate) fn diagonal(a: &obsblock_graph::CsrMatrix) -> Vec<f64> {
    (0..a.nrows())
        .map(|r| {
            let (cols, vals) = a.row(r);
            cols.iter()
                .zip(vals)
                .filter(|(c, _)| **c == r)
                .map(|(_, v)| v)
                .sum()
        })
        .collect()
}

/// Dot product, parallel for long vectors ([`crate::kernel::sum_blocks`]).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let part = |r: std::ops::Range<usize>| {
        a[r.clone()]
            .iter()
            .zip(&b[r])
            .map(|(p, q)| p * q)
            .sum::<f64>()
    };
    crate::kernel::sum_blocks(a.len(), part, |x, y| x + y)
}

/// `y += alpha x`, parallel for long vectors.
pub(crate) fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    if y.len() >= PAR_CHUNK {
        y.par_chunks_mut(PAR_CHUNK)
            .zip(x.par_chunks(PAR_CHUNK))
            .for_each(|(yc, xc)| yc.iter_mut().zip(xc).for_each(|(p, q)| *p += alpha * q));
    } else {
        y.iter_mut().zip(x).for_each(|(p, q)| *p += alpha * q);
    }
}

/// Euclidean norm.
pub(crate) fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Euclidean norm of a complex vector.
pub(crate) fn norm_complex(a: &[C64]) -> f64 {
    a.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}

/// `||lv - lambda v||`: the eigen-residual of `v` given `lv = L v` (or `L_cl v`).
pub(crate) fn residual_norm(lv: &[C64], v: &[C64], lambda: C64) -> f64 {
    lv.iter()
        .zip(v)
        .map(|(a, b)| (a - b * lambda).norm_sqr())
        .sum::<f64>()
        .sqrt()
}
