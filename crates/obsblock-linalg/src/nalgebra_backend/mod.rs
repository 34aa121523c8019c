//! The [`Nalgebra`] backend: nalgebra 0.35's own decompositions, completed where nalgebra stops.
//!
//! | method | from nalgebra | derived here | cost |
//! |---|---|---|---|
//! | `eigen` | real Schur form (Francis QR) | 2x2 blocks standardised, eigenvectors by substitution on `T` | `O(n^3)` |
//! | `symmetric_eigen` | `SymmetricEigen` (tridiagonal QR) | ascending sort | `O(n^3)` (vectors always formed) |
//! | `svd`, `svd_complex` | thin `SVD` (bidiagonal QR) | sort, full `U`/`V` by Householder completion | `O(m n min(m,n) + m^3 + n^3)` |
//! | `singular_values` | `SVD` without vectors | sort | `O(m n min(m,n))` |
//! | `lu`, `lu_complex` | `LU` (partial pivoting) | permutation vector | `O(n^3)` |
//! | `qr`, `qr_complex` | — | Householder QR with full `Q` (crate's own) | `O(m^2 n)` |
//! | `schur` | real Schur form | 2x2 blocks standardised | `O(n^3)` |

mod eigen;
mod factor;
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

    fn eigen(&self, a: &DMatrix<f64>, vectors: EigenVectors) -> Result<Eigen, LinalgError> {
        eigen::eigen(a, vectors)
    }

    fn symmetric_eigen(
        &self,
        a: &DMatrix<f64>,
        vectors: bool,
    ) -> Result<SymmetricEigen, LinalgError> {
        eigen::symmetric_eigen(a, vectors)
    }

    fn svd(&self, a: &DMatrix<f64>) -> Result<Svd<f64>, LinalgError> {
        svd::full_svd(a, "SVD")
    }

    fn svd_complex(&self, a: &DMatrix<C64>) -> Result<Svd<C64>, LinalgError> {
        svd::full_svd(a, "complex SVD")
    }

    fn singular_values(&self, a: &DMatrix<C64>) -> Result<DVector<f64>, LinalgError> {
        svd::singular_values(a)
    }

    fn lu(&self, a: &DMatrix<f64>) -> Result<Lu<f64>, LinalgError> {
        factor::lu(a, "LU")
    }

    fn lu_complex(&self, a: &DMatrix<C64>) -> Result<Lu<C64>, LinalgError> {
        factor::lu(a, "complex LU")
    }

    fn qr(&self, a: &DMatrix<f64>) -> Result<Qr<f64>, LinalgError> {
        factor::qr(a, "QR")
    }

    fn qr_complex(&self, a: &DMatrix<C64>) -> Result<Qr<C64>, LinalgError> {
        factor::qr(a, "complex QR")
    }

    fn schur(&self, a: &DMatrix<f64>) -> Result<RealSchur, LinalgError> {
        Ok(eigen::real_schur(a, "Schur")?.0)
    }
}
