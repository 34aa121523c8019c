//! The [`Nalgebra`] backend: nalgebra 0.35's own decompositions, completed where nalgebra stops.
//!
//! | method | from nalgebra | derived here | cost |
//! |---|---|---|---|
//! | `eigen` | real Schur form (Francis QR) | 2x2 blocks standardised, eigenvectors by substitution on `T` | `O(n^3)` |
//! | `symmetric_eigen` | `SymmetricEigen` (tridiagonal QR) | ascending sort | `O(n^3)` (vectors always formed) |
//! | `svd`, `svd_complex` | `SVD` of the square core (start for Jacobi) | Householder QR to a square core, one-sided Jacobi polish (nalgebra's vectors are wrong on many rank-deficient inputs), sort | `O(m n k + max(m,n)^2 k + sweeps k^3)`, `k = min(m,n)` |
//! | `singular_values` | as `svd_complex` | — | as `svd_complex` |
//! | `lu`, `lu_complex` | `LU` (partial pivoting) | permutation vector | `O(n^3)` |
//! | `qr`, `qr_complex` | — | Householder QR with full `Q` (crate's own) | `O(m^2 n)` |
//! | `schur` | real Schur form | 2x2 blocks standardised | `O(n^3)` |

mod eigen;
mod factor;
mod jacobi;
mod svd;

use nalgebra::{DMatrix, DVector};

use crate::{
    Backend, C64, Eigen, EigenVectors, LinalgError, Lu, Qr, RealSchur, Svd, SymmetricEigen,
};

/// The nalgebra backend (pure Rust, single threaded, unblocked): always available.
#[derive(Debug, Clone, Copy, Default)]
pub struct Nalgebra;

/// Iteration budget of nalgebra's QR iterations for an `n x n` problem: generous, it only
/// turns a (never observed) endless loop into [`LinalgError::NoConvergence`].
fn max_iterations(n: usize) -> usize {
    100 * n.max(10)
}

impl Backend for Nalgebra {
    const NAME: &'static str = "nalgebra";

    forward_to_backend_modules!();

    fn schur(&self, a: &DMatrix<f64>) -> Result<RealSchur, LinalgError> {
        Ok(eigen::real_schur(a, "Schur")?.0)
    }
}
