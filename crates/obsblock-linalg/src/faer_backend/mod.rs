//! The [`Faer`] backend: faer 0.24's blocked, multithreaded decompositions on zero-copy views of
//! nalgebra's column-major buffers.
//!
//! | method | from faer | derived here | cost |
//! |---|---|---|---|
//! | `eigen` | `evd_real` (Hessenberg, multishift QR with AED, left and right vectors) | pair order, unit norm, `O(n^2)` residual probe | `O(n^3)` |
//! | `symmetric_eigen` | `self_adjoint_evd` (tridiagonal divide and conquer) | ascending sort | `O(n^3)` |
//! | `svd`, `svd_complex` | `svd` with full `U`, `V` | sort check | `O(m n min(m,n) + m^3 + n^3)` |
//! | `singular_values` | `svd` without vectors | sort | `O(m n min(m,n))` |
//! | `lu`, `lu_complex` | `lu_in_place` (partial pivoting) | — | `O(n^3)` |
//! | `qr`, `qr_complex` | blocked Householder `Qr` with full `Q` | — | `O(m^2 n)` |
//! | `schur` | — (faer 0.24 keeps its real Schur form private) | the nalgebra backend's Schur form | `O(n^3)` |
//!
//! Threads: problems of order at least [`PARALLEL_FROM`] run on rayon's global pool (size it with
//! `RAYON_NUM_THREADS`), smaller ones sequentially.

mod eigen;
mod factor;
mod svd;
mod view;

use nalgebra::{DMatrix, DVector};

use crate::{
    Backend, C64, Eigen, EigenVectors, LinalgError, Lu, Qr, RealSchur, Svd, SymmetricEigen,
};

/// The faer backend (pure Rust, blocked, SIMD, multithreaded): the fast choice for large networks.
#[derive(Debug, Clone, Copy, Default)]
pub struct Faer;

/// Matrix order from which faer runs multithreaded.
pub const PARALLEL_FROM: usize = 96;

impl Backend for Faer {
    const NAME: &'static str = "faer";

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
        crate::nalgebra_backend::Nalgebra.schur(a)
    }
}
