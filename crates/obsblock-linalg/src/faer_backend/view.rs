//! Zero-copy faer views of nalgebra matrices, workspace buffers and the thread policy.

use faer::dyn_stack::{MemBuffer, StackReq};
use faer::{MatMut, MatRef, Par};
use nalgebra::DMatrix;

use super::PARALLEL_FROM;

/// Scalars both libraries know: `f64` and `C64` (the same `num_complex::Complex<f64>` type).
pub(super) trait Scalar:
    nalgebra::ComplexField<RealField = f64> + faer::traits::ComplexField + Copy
{
}

impl<T: nalgebra::ComplexField<RealField = f64> + faer::traits::ComplexField + Copy> Scalar for T {}

/// A faer view of a nalgebra matrix (both column-major, contiguous).
pub(super) fn view<T: Scalar>(a: &DMatrix<T>) -> MatRef<'_, T> {
    MatRef::from_column_major_slice(a.as_slice(), a.nrows(), a.ncols())
}

/// A mutable faer view of a nalgebra matrix.
pub(super) fn view_mut<T: Scalar>(a: &mut DMatrix<T>) -> MatMut<'_, T> {
    let (m, n) = a.shape();
    MatMut::from_column_major_slice_mut(a.as_mut_slice(), m, n)
}

/// Sequential below [`PARALLEL_FROM`], rayon's global pool from there.
pub(super) fn par(n: usize) -> Par {
    if n < PARALLEL_FROM {
        Par::Seq
    } else {
        Par::rayon(0)
    }
}

/// A workspace of the requested layout.
pub(super) fn buffer(req: StackReq) -> MemBuffer {
    MemBuffer::new(req)
}

/// The error for a faer iteration that failed or returned non-finite output (faer reports no
/// iteration count).
pub(super) fn no_convergence(operation: &'static str) -> crate::LinalgError {
    crate::LinalgError::NoConvergence {
        operation,
        iterations: 0,
    }
}
