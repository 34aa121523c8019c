//! SVD on faer: full `U` and `V` straight from faer, values checked descending.

use faer::diag::DiagMut;
use faer::dyn_stack::MemStack;
use faer::linalg::svd::{self, ComputeSvdVectors};
use nalgebra::{DMatrix, DVector};

use super::view::{Scalar, buffer, no_convergence, par, view, view_mut};
use crate::types::{check_finite, sorted_singular_values, sorted_svd};
use crate::{C64, LinalgError, NullSpace, RankTolerance, Svd};

/// faer's SVD of `a` with vectors of the given kind written to `u`, `v` (if any); the values.
fn run<T: Scalar>(
    a: &DMatrix<T>,
    u: Option<&mut DMatrix<T>>,
    v: Option<&mut DMatrix<T>>,
    operation: &'static str,
) -> Result<DVector<f64>, LinalgError> {
    let (m, n) = a.shape();
    let mut s = vec![T::zero(); m.min(n)];
    let p = par(m.max(n));
    let kind = |x: &Option<&mut DMatrix<T>>| {
        if x.is_some() {
            ComputeSvdVectors::Full
        } else {
            ComputeSvdVectors::No
        }
    };
    let (ku, kv) = (kind(&u), kind(&v));
    let mut mem = buffer(svd::svd_scratch::<T>(m, n, ku, kv, p, Default::default()));
    let stack = MemStack::new(&mut mem);
    let (u, v) = (u.map(view_mut), v.map(view_mut));
    svd::svd(
        view(a),
        DiagMut::from_slice_mut(&mut s),
        u,
        v,
        p,
        stack,
        Default::default(),
    )
    .map_err(|_| no_convergence(operation))?;
    Ok(DVector::from_iterator(
        s.len(),
        s.iter().map(|z| z.modulus()),
    ))
}

/// Full SVD `A = U diag(s) V^H`. `O(m n min(m, n) + m^3 + n^3)`.
pub(super) fn full_svd<T: Scalar>(
    a: &DMatrix<T>,
    operation: &'static str,
) -> Result<Svd<T>, LinalgError> {
    check_finite(operation, a)?;
    let (m, n) = a.shape();
    let mut u = DMatrix::<T>::zeros(m, m);
    let mut v = DMatrix::<T>::zeros(n, n);
    let s = run(a, Some(&mut u), Some(&mut v), operation)?;
    sorted_svd(u, s, v, no_convergence(operation))
}

/// Singular values only, descending. `O(m n min(m, n))`.
pub(super) fn singular_values(a: &DMatrix<C64>) -> Result<DVector<f64>, LinalgError> {
    let operation = "singular values";
    check_finite(operation, a)?;
    let s = run(a, None, None, operation)?;
    sorted_singular_values(s, no_convergence(operation))
}

/// Null space from `V` alone (faer skips `U`, which a null space does not need); falls back to
/// the full SVD in the (unseen) case that faer's values come back unsorted. `O(m n^2 + n^3)`.
pub(super) fn null_space(
    a: &DMatrix<C64>,
    tol: RankTolerance,
) -> Result<NullSpace<C64>, LinalgError> {
    let operation = "null space";
    check_finite(operation, a)?;
    let (m, n) = a.shape();
    let mut v = DMatrix::<C64>::zeros(n, n);
    let s = run(a, None, Some(&mut v), operation)?;
    let sorted = s.iter().zip(s.iter().skip(1)).all(|(x, y)| x >= y);
    let finite = v.iter().all(|z| z.re.is_finite() && z.im.is_finite());
    if !(sorted && finite && s.iter().all(|x| x.is_finite())) {
        let svd = full_svd(a, operation)?;
        return Ok(NullSpace::from_svd(&svd, m, n, tol));
    }
    Ok(NullSpace::from_values_and_v(s, &v, m, n, tol))
}
