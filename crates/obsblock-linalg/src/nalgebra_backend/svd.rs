//! SVD on nalgebra: its thin SVD, completed to square `U` and `V`, sorted descending.

use nalgebra::linalg::SVD;
use nalgebra::{ComplexField, DMatrix, DVector};

use super::jacobi::polish;
use super::max_iterations;
use crate::householder::qr_full;
use crate::types::{check_finite, sorted_svd};
use crate::{C64, LinalgError, Svd};

/// `(U, s, V)` of a square core.
type Factors<T> = (DMatrix<T>, DVector<f64>, DMatrix<T>);

/// Full SVD `A = U diag(s) V^H`.
///
/// A rectangular matrix is first reduced to a square core by Householder QR (`A = Q [R; 0]` when
/// tall, `A^H = Q [R; 0]` when wide) and only the square core goes through nalgebra's SVD: nalgebra
/// 0.35's SVD of a rectangular matrix can return a long-side singular vector for a tiny singular
/// value that is orthonormal but not a singular vector (seen: `||A v_2|| = 1e-3` with
/// `sigma_2 = 4e-16` for a 2 x 4 matrix), which would corrupt null spaces. With the reduction the
/// complement comes exactly from `Q`; the square SVD is then polished by one-sided Jacobi
/// (nalgebra's square SVD was seen 1e-2 off as well). `O(m n min(m, n) + max(m, n)^2 min(m, n))`.
pub(super) fn full_svd<T: ComplexField<RealField = f64> + Copy>(
    a: &DMatrix<T>,
    operation: &'static str,
) -> Result<Svd<T>, LinalgError> {
    check_finite(operation, a)?;
    // Scaled by a power of two to entries of order one (exact): nalgebra squares entries inside
    // its SVD, so entries near 1e155 overflow to NaN there (and it panics sorting them), entries
    // near 1e-155 underflow. The singular values are scaled back at the end.
    let largest = a.iter().map(|x| x.modulus()).fold(0.0, f64::max);
    let factor = if largest > 0.0 {
        2f64.powi(-(largest.log2().floor() as i32))
    } else {
        1.0
    };
    let scaled;
    let a = if factor == 1.0 {
        a
    } else {
        scaled = a.map(|x| x * T::from_real(factor));
        &scaled
    };
    let (m, n) = a.shape();
    let iterations = max_iterations(m + n);
    let fail = LinalgError::NoConvergence {
        operation,
        iterations,
    };
    // nalgebra's bidiagonal SVD as a start, polished by one-sided Jacobi to full accuracy.
    let square_svd = |core: DMatrix<T>| -> Result<Factors<T>, LinalgError> {
        let svd = SVD::try_new(core.clone(), false, true, f64::EPSILON, iterations)
            .ok_or(fail.clone())?;
        let v = svd.v_t.ok_or(fail.clone())?.adjoint();
        polish(&core, v).ok_or(fail.clone())
    };
    let (u, s, v) = if m == n {
        square_svd(a.clone())?
    } else if m > n {
        // A = Q [R; 0]: U = Q diag(U_R, I), V = V_R.
        let qr = qr_full(a);
        let (ur, s, vr) = square_svd(qr.r.rows(0, n).into_owned())?;
        let mut block = DMatrix::<T>::identity(m, m);
        block.view_mut((0, 0), (n, n)).copy_from(&ur);
        (&qr.q * block, s, vr)
    } else {
        // A^H = Q [R; 0], so A = R^H Q^H: U = U_c, V = Q diag(V_c, I) for the SVD of R^H.
        let qr = qr_full(&a.adjoint());
        let (uc, s, vc) = square_svd(qr.r.rows(0, m).adjoint())?;
        let mut block = DMatrix::<T>::identity(n, n);
        block.view_mut((0, 0), (m, m)).copy_from(&vc);
        (uc, s, &qr.q * block)
    };
    let mut svd = sorted_svd(u, s, v, fail)?;
    svd.s /= factor;
    Ok(svd)
}

/// Singular values only, descending: from the polished full SVD, because nalgebra's values-only
/// SVD can differ from its own full SVD (nalgebra issue 1211) and is not polished. `O(m n min(m, n))`.
pub(super) fn singular_values(a: &DMatrix<C64>) -> Result<DVector<f64>, LinalgError> {
    Ok(full_svd(a, "singular values")?.s)
}
