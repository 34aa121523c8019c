//! SVD on nalgebra: its thin SVD, completed to square `U` and `V`, sorted descending.

use nalgebra::linalg::SVD;
use nalgebra::{ComplexField, DMatrix, DVector};

use super::max_iterations;
use crate::householder::complete_basis;
use crate::types::{check_finite, sorted_singular_values, sorted_svd};
use crate::{C64, LinalgError, Svd};

/// Full SVD `A = U diag(s) V^H`. `O(m n min(m, n))` for the thin factors plus `O(m^3 + n^3)` for
/// the completion (only when `U` or `V` is not square already).
pub(super) fn full_svd<T: ComplexField<RealField = f64> + Copy>(
    a: &DMatrix<T>,
    operation: &'static str,
) -> Result<Svd<T>, LinalgError> {
    check_finite(operation, a)?;
    let iterations = max_iterations(a.nrows() + a.ncols());
    let fail = LinalgError::NoConvergence {
        operation,
        iterations,
    };
    let svd = SVD::try_new(a.clone(), true, true, f64::EPSILON, iterations).ok_or(fail.clone())?;
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(fail);
    };
    let (u, v) = (complete_basis(&u), complete_basis(&v_t.adjoint()));
    sorted_svd(u, svd.singular_values, v, fail)
}

/// Singular values only, descending. `O(m n min(m, n))`.
pub(super) fn singular_values(a: &DMatrix<C64>) -> Result<DVector<f64>, LinalgError> {
    let operation = "singular values";
    check_finite(operation, a)?;
    let iterations = max_iterations(a.nrows() + a.ncols());
    let fail = LinalgError::NoConvergence {
        operation,
        iterations,
    };
    let svd =
        SVD::try_new(a.clone(), false, false, f64::EPSILON, iterations).ok_or(fail.clone())?;
    sorted_singular_values(svd.singular_values, fail)
}
