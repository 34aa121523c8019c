//! LU with partial pivoting and Householder QR with full `Q`, on faer.

use faer::dyn_stack::MemStack;
use faer::linalg::lu::partial_pivoting::factor as lu_factor;
use faer::linalg::solvers::Qr as FaerQr;
use nalgebra::DMatrix;

use super::view::{Scalar, buffer, par, view, view_mut};
use crate::types::{check_finite, check_square};
use crate::{LinalgError, Lu, Qr};

/// `P A = L U`, factors packed in one matrix. `O(n^3)`.
pub(super) fn lu<T: Scalar>(a: &DMatrix<T>, operation: &'static str) -> Result<Lu<T>, LinalgError> {
    check_square(operation, a)?;
    let n = a.nrows();
    let mut factors = a.clone();
    let mut fwd = vec![0usize; n];
    let mut bwd = vec![0usize; n];
    let p = par(n);
    let mut mem = buffer(lu_factor::lu_in_place_scratch::<usize, T>(
        n,
        n,
        p,
        Default::default(),
    ));
    lu_factor::lu_in_place(
        view_mut(&mut factors),
        &mut fwd,
        &mut bwd,
        p,
        MemStack::new(&mut mem),
        Default::default(),
    );
    Ok(Lu { factors, perm: fwd })
}

/// Householder QR with the full square `Q`. `O(m^2 n)`.
pub(super) fn qr<T: Scalar>(a: &DMatrix<T>, operation: &'static str) -> Result<Qr<T>, LinalgError> {
    check_finite(operation, a)?;
    let (m, n) = a.shape();
    let f = FaerQr::new(view(a));
    let q = f.compute_Q();
    let r = f.R();
    Ok(Qr {
        q: DMatrix::from_fn(m, m, |i, j| q[(i, j)]),
        r: DMatrix::from_fn(m, n, |i, j| if i <= j { r[(i, j)] } else { T::zero() }),
    })
}
