//! LU (nalgebra's, partial pivoting) and QR (the crate's Householder QR with full `Q`).

use nalgebra::linalg::LU;
use nalgebra::{ComplexField, DMatrix, DVector};

use crate::householder::qr_full;
use crate::types::{check_finite, check_square};
use crate::{LinalgError, Lu, Qr};

/// `P A = L U` with partial pivoting; a singular `A` factors fine (zero pivot) and fails at
/// solve time. `O(n^3)`.
pub(super) fn lu<T: ComplexField<RealField = f64> + Copy>(
    a: &DMatrix<T>,
    operation: &'static str,
) -> Result<Lu<T>, LinalgError> {
    check_square(operation, a)?;
    let n = a.nrows();
    let lu = LU::new(a.clone());
    let mut perm = DVector::from_iterator(n, 0..n);
    lu.p().permute_rows(&mut perm);
    Ok(Lu {
        factors: lu.lu_internal().clone(),
        perm: perm.iter().copied().collect(),
    })
}

/// Householder QR with the full square `Q`. `O(m^2 n)`.
pub(super) fn qr<T: ComplexField<RealField = f64> + Copy>(
    a: &DMatrix<T>,
    operation: &'static str,
) -> Result<Qr<T>, LinalgError> {
    check_finite(operation, a)?;
    Ok(qr_full(a))
}
