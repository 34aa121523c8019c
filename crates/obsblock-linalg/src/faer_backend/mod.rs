//! The [`Faer`] backend: faer 0.24's blocked, multithreaded decompositions on zero-copy views of
//! nalgebra's column-major buffers.
//!
//! | method | from faer | derived here | cost |
//! |---|---|---|---|
//! | `eigen` | `evd_real` (Hessenberg, multishift QR with AED, left and right vectors) | pair order, unit norm, `O(n^2)` residual probe | `O(n^3)` |
//! | `symmetric_eigen` | `self_adjoint_evd` (tridiagonal divide and conquer) | ascending sort | `O(n^3)` |
//! | `svd`, `svd_complex` | `svd` with full `U`, `V` | sort check | `O(m n min(m,n) + m^3 + n^3)` |
//! | `singular_values` | `svd` without vectors | sort | `O(m n min(m,n))` |
//! | `null_space` | `svd` with `V` only | rank decision | `O(m n^2 + n^3)` |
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
    Backend, C64, Eigen, EigenVectors, LinalgError, Lu, NullSpace, Qr, RankTolerance, RealSchur,
    Svd, SymmetricEigen,
};

/// The faer backend (pure Rust, blocked, SIMD, multithreaded): the fast choice for large networks.
#[derive(Debug, Clone, Copy, Default)]
pub struct Faer;

/// Matrix order from which faer runs multithreaded. Measured on 2 cores (whole dense
/// state-feedback designs of Watts-Strogatz networks, `RAYON_NUM_THREADS` 1 against 2): threads
/// cost 20% at order 200 and 10% at 500, break even near 600, and save 20% at 800 and 35% at
/// 2000. Below the threshold, independent calls (a thread pool of designs) scale instead of
/// contending for the pool.
pub const PARALLEL_FROM: usize = 512;

impl Backend for Faer {
    const NAME: &'static str = "faer";

    forward_to_backend_modules!();

    fn null_space(
        &self,
        a: &DMatrix<C64>,
        tol: RankTolerance,
    ) -> Result<NullSpace<C64>, LinalgError> {
        svd::null_space(a, tol)
    }

    fn schur(&self, a: &DMatrix<f64>) -> Result<RealSchur, LinalgError> {
        crate::nalgebra_backend::Nalgebra.schur(a)
    }
}
