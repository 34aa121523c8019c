//! Real or complex arithmetic chosen per mode: a real `lambda_p` keeps the null-space step in real
//! arithmetic (four times cheaper than complex), a complex one needs complex. Internal.

use nalgebra::{ComplexField, DMatrix};
use obsblock_linalg::{Backend, C64, LinalgError, Lu, Qr};

/// `f64` or `C64`, with the backend calls the algorithms need.
pub(crate) trait Field: ComplexField<RealField = f64> + Copy {
    fn to_c64(self) -> C64;
    fn real_value(x: f64) -> Self;
    fn lu<B: Backend>(backend: &B, a: &DMatrix<Self>) -> Result<Lu<Self>, LinalgError>;
    fn qr<B: Backend>(backend: &B, a: &DMatrix<Self>) -> Result<Qr<Self>, LinalgError>;
}

impl Field for f64 {
    fn to_c64(self) -> C64 {
        C64::new(self, 0.0)
    }
    fn real_value(x: f64) -> Self {
        x
    }
    fn lu<B: Backend>(backend: &B, a: &DMatrix<Self>) -> Result<Lu<Self>, LinalgError> {
        backend.lu(a)
    }
    fn qr<B: Backend>(backend: &B, a: &DMatrix<Self>) -> Result<Qr<Self>, LinalgError> {
        backend.qr(a)
    }
}

impl Field for C64 {
    fn to_c64(self) -> C64 {
        self
    }
    fn real_value(x: f64) -> Self {
        C64::new(x, 0.0)
    }
    fn lu<B: Backend>(backend: &B, a: &DMatrix<Self>) -> Result<Lu<Self>, LinalgError> {
        backend.lu_complex(a)
    }
    fn qr<B: Backend>(backend: &B, a: &DMatrix<Self>) -> Result<Qr<Self>, LinalgError> {
        backend.qr_complex(a)
    }
}

/// Convert a field matrix to complex.
pub(crate) fn to_c64_matrix<T: Field>(m: &DMatrix<T>) -> DMatrix<C64> {
    m.map(T::to_c64)
}
