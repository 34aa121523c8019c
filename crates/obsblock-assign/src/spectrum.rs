//! The open-loop eigenstructure of `L`: sorted eigenvalues, right and left eigenvectors, gaps, and
//! choosing the mode to block.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::{DesignError, Modes, Plant};

/// Eigenvalues of `L` ascending by real part (then imaginary part descending, so a conjugate pair
/// is adjacent with the positive imaginary part first), with unit right and left eigenvectors in
/// the same order: `L v_i = lambda_i v_i`, `w_i^T L = lambda_i w_i^T`.
#[derive(Debug, Clone)]
pub struct Spectrum {
    /// Eigenvalues of `L` (the modes of the plant are their negatives).
    pub values: Vec<C64>,
    /// Right eigenvectors as unit columns.
    pub right: DMatrix<C64>,
    /// Left eigenvectors as unit columns (equal to `right` for symmetric `L`).
    pub left: DMatrix<C64>,
    /// `L` was symmetric: every eigenvalue and eigenvector is real.
    pub symmetric: bool,
}

/// How to choose the mode `lambda_p` to block.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ModeChoice {
    /// The eigenvalue of `L` nearest to this number.
    Nearest(C64),
    /// The i-th eigenvalue (0-based) in the sorted spectrum.
    Index(usize),
    /// The slowest simple mode other than the consensus mode ([`crate::slowest_nontrivial`]):
    /// the default on both engines.
    #[default]
    SlowestNontrivial,
    /// The candidate mode whose state-feedback gain `F2` has the smallest Frobenius norm. The
    /// candidates are all simple modes for `n <= 60`, otherwise the 10 slowest simple modes.
    SmallestGain,
}

impl Spectrum {
    /// Eigendecomposition of `L` on the given backend: `symmetric_eigen` for symmetric `L`,
    /// the general eigendecomposition with left and right vectors otherwise. `O(n^3)`.
    pub fn compute<B: Backend>(backend: &B, plant: &Plant) -> Result<Self, DesignError> {
        let l = plant.laplacian();
        let n = plant.node_count();
        if plant.is_symmetric() {
            let eig = backend.symmetric_eigen(l, true)?;
            let v = eig
                .vectors
                .unwrap_or_else(|| DMatrix::identity(n, n))
                .map(|x| C64::new(x, 0.0));
            let values = eig.values.iter().map(|&x| C64::new(x, 0.0)).collect();
            return Ok(Self {
                values,
                right: v.clone(),
                left: v,
                symmetric: true,
            });
        }
        let eig = backend.eigen(l, EigenVectors::Both)?;
        let right = eig.right.unwrap_or_else(|| DMatrix::zeros(n, n));
        let left = eig.left.unwrap_or_else(|| DMatrix::zeros(n, n));
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| {
            let (x, y) = (eig.values[a], eig.values[b]);
            x.re.total_cmp(&y.re).then(y.im.total_cmp(&x.im))
        });
        let values = order.iter().map(|&i| eig.values[i]).collect();
        let pick = |m: &DMatrix<C64>| DMatrix::from_fn(n, n, |i, j| m[(i, order[j])]);
        Ok(Self {
            values,
            right: pick(&right),
            left: pick(&left),
            symmetric: false,
        })
    }

    /// Check that eigenvalue `i` is simple: gap at least `rel_tol * scale`.
    pub fn require_simple(
        &self,
        i: usize,
        rel_tol: f64,
        scale: f64,
        role: &'static str,
    ) -> Result<(), DesignError> {
        let gap = self.gap(i);
        let tolerance = rel_tol * scale;
        if gap < tolerance {
            return Err(DesignError::ModeNotSimple {
                lambda: self.values[i],
                gap,
                tolerance,
                role,
            });
        }
        Ok(())
    }
}

impl Modes for Spectrum {
    fn len(&self) -> usize {
        self.values.len()
    }
    fn value(&self, i: usize) -> C64 {
        self.values[i]
    }
    fn right_vector(&self, i: usize) -> DVector<C64> {
        self.right.column(i).into_owned()
    }
    fn left_vector(&self, i: usize) -> DVector<C64> {
        self.left.column(i).into_owned()
    }
    fn is_real(&self, i: usize) -> bool {
        self.symmetric || self.values[i].im == 0.0
    }
}
