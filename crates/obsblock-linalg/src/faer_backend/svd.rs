//! SVD on faer: full `U` and `V` straight from faer, values checked descending.

use faer::diag::DiagMut;
use faer::dyn_stack::MemStack;
use faer::linalg::svd::{self, ComputeSvdVectors};
use nalgebra::{DMatrix, DVector};

use super::view::{Scalar, buffer, par, view, view_mut};
use crate::types::{check_finite, descending_order};
use crate::{C64, LinalgError, Svd};

/// Full SVD `A = U diag(s) V^H`. `O(m n min(m, n) + m^3 + n^3)`.
pub(super) fn full_svd<T: Scalar>(
    a: &DMatrix<T>,
    operation: &'static str,
) -> Result<Svd<T>, LinalgError> {
    check_finite(operation, a)?;
    let (m, n) = a.shape();
    let k = m.min(n);
    let mut s = vec![T::zero(); k];
    let mut u = DMatrix::<T>::zeros(m, m);
    let mut v = DMatrix::<T>::zeros(n, n);
    let p = par(m.max(n));
    let full = ComputeSvdVectors::Full;
    let mut mem = buffer(svd::svd_scratch::<T>(
        m,
        n,
        full,
        full,
        p,
        Default::default(),
    ));
    svd::svd(
        view(a),
        DiagMut::from_slice_mut(&mut s),
        Some(view_mut(&mut u)),
        Some(view_mut(&mut v)),
        p,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| LinalgError::NoConvergence {
        operation,
        iterations: 0,
    })?;
    let s = DVector::from_iterator(k, s.iter().map(|z| z.modulus()));
    let finite = |z: &T| z.real().is_finite() && z.imaginary().is_finite();
    if !(s.iter().all(|x| x.is_finite()) && u.iter().all(finite) && v.iter().all(finite)) {
        return Err(LinalgError::NoConvergence {
            operation,
            iterations: 0,
        });
    }
    let order = descending_order(&s);
    if order.iter().enumerate().all(|(i, &j)| i == j) {
        return Ok(Svd { u, s, v });
    }
    // Reorder the leading k columns; the complements stay.
    let permute = |x: &DMatrix<T>| {
        let mut y = x.clone();
        for (dst, &src) in order.iter().enumerate() {
            y.set_column(dst, &x.column(src));
        }
        y
    };
    let s = DVector::from_iterator(k, order.iter().map(|&i| s[i]));
    Ok(Svd {
        u: permute(&u),
        s,
        v: permute(&v),
    })
}

/// Singular values only, descending. `O(m n min(m, n))`.
pub(super) fn singular_values(a: &DMatrix<C64>) -> Result<DVector<f64>, LinalgError> {
    let operation = "singular values";
    check_finite(operation, a)?;
    let (m, n) = a.shape();
    let k = m.min(n);
    let mut s = vec![C64::new(0.0, 0.0); k];
    let p = par(m.max(n));
    let no = ComputeSvdVectors::No;
    let mut mem = buffer(svd::svd_scratch::<C64>(m, n, no, no, p, Default::default()));
    svd::svd(
        view(a),
        DiagMut::from_slice_mut(&mut s),
        None,
        None,
        p,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| LinalgError::NoConvergence {
        operation,
        iterations: 0,
    })?;
    let s = DVector::from_iterator(k, s.iter().map(|z| z.norm()));
    if !s.iter().all(|x| x.is_finite()) {
        return Err(LinalgError::NoConvergence {
            operation,
            iterations: 0,
        });
    }
    let order = descending_order(&s);
    Ok(DVector::from_iterator(k, order.iter().map(|&i| s[i])))
}
