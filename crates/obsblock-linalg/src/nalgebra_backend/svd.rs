//! SVD on nalgebra: its thin SVD, sorted descending, completed to square `U` and `V`.

use nalgebra::linalg::SVD;
use nalgebra::{ComplexField, DMatrix, DVector};

use super::max_iterations;
use crate::householder::complete_basis;
use crate::types::check_finite;
use crate::{C64, LinalgError, Svd};

/// Full SVD `A = U diag(s) V^H`. `O(m n min(m, n))` for the thin factors plus `O(m^3 + n^3)` for
/// the completion (only when `U` or `V` is not square already).
pub(super) fn full_svd<T: ComplexField<RealField = f64> + Copy>(
    a: &DMatrix<T>,
    operation: &'static str,
) -> Result<Svd<T>, LinalgError> {
    check_finite(operation, a)?;
    let iterations = max_iterations(a.nrows() + a.ncols());
    let svd = SVD::try_new(a.clone(), true, true, f64::EPSILON, iterations).ok_or(
        LinalgError::NoConvergence {
            operation,
            iterations,
        },
    )?;
    let fail = LinalgError::NoConvergence {
        operation,
        iterations,
    };
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(fail);
    };
    let s = svd.singular_values;
    let finite = |z: &T| z.real().is_finite() && z.imaginary().is_finite();
    if !(s.iter().all(|x| x.is_finite()) && u.iter().all(finite) && v_t.iter().all(finite)) {
        return Err(fail);
    }
    let order = crate::types::descending_order(&s);
    let s = DVector::from_iterator(s.len(), order.iter().map(|&i| s[i]));
    let u = u.select_columns(&order);
    let v = v_t.adjoint().select_columns(&order);
    Ok(Svd {
        u: complete_basis(&u),
        s,
        v: complete_basis(&v),
    })
}

/// Singular values only, descending. `O(m n min(m, n))`.
pub(super) fn singular_values(a: &DMatrix<C64>) -> Result<DVector<f64>, LinalgError> {
    let operation = "singular values";
    check_finite(operation, a)?;
    let iterations = max_iterations(a.nrows() + a.ncols());
    let svd = SVD::try_new(a.clone(), false, false, f64::EPSILON, iterations).ok_or(
        LinalgError::NoConvergence {
            operation,
            iterations,
        },
    )?;
    let s = svd.singular_values;
    if !s.iter().all(|x| x.is_finite()) {
        return Err(LinalgError::NoConvergence {
            operation,
            iterations,
        });
    }
    let order = crate::types::descending_order(&s);
    Ok(DVector::from_iterator(s.len(), order.iter().map(|&i| s[i])))
}
