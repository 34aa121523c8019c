//! Eigendecompositions on nalgebra: general ones from its real Schur form, symmetric ones from
//! `SymmetricEigen` sorted ascending.

use nalgebra::DMatrix;
use nalgebra::linalg::{Schur, SymmetricEigen as NaSymmetricEigen};

use super::max_iterations;
use crate::schur::{Block, eigen_from_schur, standardize};
use crate::types::{check_square, sorted_symmetric};
use crate::{Eigen, EigenVectors, LinalgError, RealSchur, SymmetricEigen};

/// The standardised real Schur form `A = Q T Q^T` and its diagonal blocks. `O(n^3)`.
pub(super) fn real_schur(
    a: &DMatrix<f64>,
    operation: &'static str,
) -> Result<(RealSchur, Vec<Block>), LinalgError> {
    check_square(operation, a)?;
    let iterations = max_iterations(a.nrows());
    let schur =
        Schur::try_new(a.clone(), f64::EPSILON, iterations).ok_or(LinalgError::NoConvergence {
            operation,
            iterations,
        })?;
    let (mut q, mut t) = schur.unpack();
    if !(q.iter().all(|x| x.is_finite()) && t.iter().all(|x| x.is_finite())) {
        return Err(LinalgError::NoConvergence {
            operation,
            iterations,
        });
    }
    let blocks = standardize(&mut q, &mut t, operation)?;
    Ok((RealSchur { q, t }, blocks))
}

/// General eigendecomposition: Schur form, then eigenvectors by substitution. `O(n^3)`.
pub(super) fn eigen(a: &DMatrix<f64>, which: EigenVectors) -> Result<Eigen, LinalgError> {
    let (s, blocks) = real_schur(a, "eigen")?;
    Ok(eigen_from_schur(&s.q, &s.t, &blocks, which, |x, y| x * y))
}

/// Symmetric eigendecomposition (lower triangle read), values ascending. `O(n^3)`.
pub(super) fn symmetric_eigen(
    a: &DMatrix<f64>,
    vectors: bool,
) -> Result<SymmetricEigen, LinalgError> {
    let operation = "symmetric eigen";
    check_square(operation, a)?;
    let iterations = max_iterations(a.nrows());
    let fail = LinalgError::NoConvergence {
        operation,
        iterations,
    };
    let eig = NaSymmetricEigen::try_new(a.clone(), f64::EPSILON, iterations).ok_or(fail.clone())?;
    sorted_symmetric(eig.eigenvalues, vectors.then_some(eig.eigenvectors), fail)
}
