//! Dense linear algebra for obsblock: one [`Backend`] trait of decompositions, two implementations.
//!
//! Matrices are nalgebra's column-major [`DMatrix`] / [`DVector`] everywhere, over `f64` or [`C64`].
//! Cheap operations (products, slicing, norms) are plain nalgebra; the expensive decompositions go
//! through [`Backend`], so algorithm crates are written once and a benchmark that swaps the backend
//! measures what matters.
//!
//! * [`Nalgebra`]: nalgebra's own decompositions; what nalgebra lacks (nonsymmetric eigenvectors, a
//!   full SVD, left eigenvectors) is derived here from the real Schur form and Householder QR, and
//!   its SVD (whose vectors are wrong for many rank-deficient inputs) is polished by one-sided
//!   Jacobi. Single threaded and unblocked: the reference, and the build without faer.
//! * [`Faer`] (cargo feature `faer`, on by default): faer's blocked, multithreaded decompositions,
//!   on rayon's global pool (`RAYON_NUM_THREADS`) from order 512 up. faer 0.24 keeps its real Schur
//!   form private, so `Faer::schur` is the nalgebra backend's.
//!
//! # Conventions
//! * Right eigenvectors: `A v_i = lambda_i v_i`, each column of unit 2-norm.
//! * Left eigenvectors: `w_i^T A = lambda_i w_i^T` (transpose, not conjugate transpose), each column
//!   of unit 2-norm. For a real symmetric matrix `w_i = v_i`.
//! * Symmetric eigenvalues are sorted ascending; general eigenvalues in the order of the Schur form,
//!   complex-conjugate pairs adjacent with positive imaginary part first.
//! * The SVD is full: `A = U diag(s) V^H` with square `U` (m x m) and `V` (n x n), `s` descending.
//! * Rank decisions use [`RankTolerance`], by default `max(m, n) * eps * sigma_max` (as LAPACK-based
//!   tools do).
//!
//! # Hard inputs (documented results)
//! * NaN or infinite entries: [`LinalgError::NonFinite`] naming the first bad entry; empty or
//!   wrongly shaped input: [`LinalgError::Empty`], [`LinalgError::NotSquare`],
//!   [`LinalgError::DimensionMismatch`]. A failed iteration: [`LinalgError::NoConvergence`].
//! * Defective (non-diagonalisable) matrices, e.g. a Jordan block: `eigen` succeeds; each returned
//!   pair has a residual at rounding level, the values of a Jordan block of order `k` scatter by
//!   about `eps^(1/k)`, and the vectors of the block come out nearly parallel, so `V` is
//!   numerically singular. Check `V`'s conditioning (e.g. [`Backend::singular_values`]) before
//!   inverting it. The substitution perturbs zero pivots to `eps * ||T||`, so vectors stay finite.
//! * Nearly singular systems: [`Lu::solve`] refuses when the pivot ratio `min |u_ii| / max |u_ii|`
//!   is at most `n * eps` ([`LinalgError::Singular`]); this is a cheap heuristic, not a condition
//!   estimate: ill-conditioned but regular systems (Hilbert 8, Kahan 20) still solve, backward
//!   stably.
//!
//! # Example
//! ```
//! use nalgebra::DMatrix;
//! use obsblock_linalg::{Backend, Nalgebra};
//!
//! // The Laplacian of a path on three nodes has eigenvalues 0, 1 and 3.
//! let l = DMatrix::from_row_slice(3, 3, &[1.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0]);
//! let eig = Nalgebra.symmetric_eigen(&l, true).unwrap();
//! assert!((eig.values[0] - 0.0).abs() < 1e-12);
//! assert!((eig.values[1] - 1.0).abs() < 1e-12);
//! assert!((eig.values[2] - 3.0).abs() < 1e-12);
//! ```

use nalgebra::{DMatrix, DVector};

mod error;
pub mod format;
mod householder;
mod schur;
mod types;

pub use error::LinalgError;
pub use types::{
    Eigen, EigenVectors, Lu, NullSpace, Qr, RankTolerance, RealSchur, Svd, SymmetricEigen,
};

/// Complex double precision, nalgebra's (and faer's) `Complex<f64>`.
pub type C64 = nalgebra::Complex<f64>;

/// The decompositions obsblock's algorithms need, over nalgebra matrices.
///
/// Every method checks its input (square where needed, finite entries, non-empty) and returns a
/// [`LinalgError`] rather than panicking or returning NaN.
pub trait Backend: Copy + Default + Send + Sync + std::fmt::Debug + 'static {
    /// Short name used in reports and benchmarks (`"nalgebra"`, `"faer"`).
    const NAME: &'static str;

    /// Eigendecomposition of a general real square matrix, with the eigenvectors asked for.
    fn eigen(&self, a: &DMatrix<f64>, vectors: EigenVectors) -> Result<Eigen, LinalgError>;

    /// Eigendecomposition of a real symmetric matrix (only the lower triangle is read).
    /// Values ascending; with `vectors`, orthonormal eigenvectors as columns.
    fn symmetric_eigen(
        &self,
        a: &DMatrix<f64>,
        vectors: bool,
    ) -> Result<SymmetricEigen, LinalgError>;

    /// Full SVD of a real matrix.
    fn svd(&self, a: &DMatrix<f64>) -> Result<Svd<f64>, LinalgError>;

    /// Full SVD of a complex matrix.
    fn svd_complex(&self, a: &DMatrix<C64>) -> Result<Svd<C64>, LinalgError>;

    /// Singular values only (descending), of a complex matrix.
    fn singular_values(&self, a: &DMatrix<C64>) -> Result<DVector<f64>, LinalgError>;

    /// LU factorization with partial pivoting of a real square matrix.
    fn lu(&self, a: &DMatrix<f64>) -> Result<Lu<f64>, LinalgError>;

    /// LU factorization with partial pivoting of a complex square matrix.
    fn lu_complex(&self, a: &DMatrix<C64>) -> Result<Lu<C64>, LinalgError>;

    /// Householder QR of a real matrix with the full square `Q`.
    fn qr(&self, a: &DMatrix<f64>) -> Result<Qr<f64>, LinalgError>;

    /// Householder QR of a complex matrix with the full square `Q`.
    fn qr_complex(&self, a: &DMatrix<C64>) -> Result<Qr<C64>, LinalgError>;

    /// Real Schur form `A = Q T Q^T` (T quasi upper triangular, 1x1 and 2x2 blocks).
    fn schur(&self, a: &DMatrix<f64>) -> Result<RealSchur, LinalgError>;

    /// Orthonormal basis of the null space of a complex matrix (from the full SVD).
    fn null_space(
        &self,
        a: &DMatrix<C64>,
        tol: RankTolerance,
    ) -> Result<NullSpace<C64>, LinalgError> {
        let svd = self.svd_complex(a)?;
        Ok(NullSpace::from_svd(&svd, a.nrows(), a.ncols(), tol))
    }

    /// Orthonormal basis of the null space of a real matrix (from the full SVD).
    fn null_space_real(
        &self,
        a: &DMatrix<f64>,
        tol: RankTolerance,
    ) -> Result<NullSpace<f64>, LinalgError> {
        let svd = self.svd(a)?;
        Ok(NullSpace::from_svd(&svd, a.nrows(), a.ncols(), tol))
    }

    /// Solve `A X = B` for square real `A` by LU; a numerically singular `A` is an error.
    fn solve(&self, a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
        self.lu(a)?.solve(b)
    }

    /// Solve `A X = B` for square complex `A` by LU; a numerically singular `A` is an error.
    fn solve_complex(
        &self,
        a: &DMatrix<C64>,
        b: &DMatrix<C64>,
    ) -> Result<DMatrix<C64>, LinalgError> {
        self.lu_complex(a)?.solve(b)
    }
}

/// The [`Backend`] methods each backend forwards to its own `eigen`, `svd` and `factor`
/// modules (same function names in both), so the two `impl`s differ only where they must.
macro_rules! forward_to_backend_modules {
    () => {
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
    };
}

mod nalgebra_backend;
pub use nalgebra_backend::Nalgebra;

#[cfg(feature = "faer")]
mod faer_backend;
#[cfg(feature = "faer")]
pub use faer_backend::Faer;
