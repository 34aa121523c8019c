//! TEMPORARY placeholder: the Faer backend is being written (see issue 2). Every method panics.

use nalgebra::{DMatrix, DVector};

use crate::{
    Backend, C64, Eigen, EigenVectors, LinalgError, Lu, Qr, RealSchur, Svd, SymmetricEigen,
};

/// The Faer backend.
#[derive(Debug, Clone, Copy, Default)]
pub struct Faer;

impl Backend for Faer {
    const NAME: &'static str = "faer";
    fn eigen(&self, _a: &DMatrix<f64>, _v: EigenVectors) -> Result<Eigen, LinalgError> {
        unimplemented!()
    }
    fn symmetric_eigen(&self, _a: &DMatrix<f64>, _v: bool) -> Result<SymmetricEigen, LinalgError> {
        unimplemented!()
    }
    fn svd(&self, _a: &DMatrix<f64>) -> Result<Svd<f64>, LinalgError> {
        unimplemented!()
    }
    fn svd_complex(&self, _a: &DMatrix<C64>) -> Result<Svd<C64>, LinalgError> {
        unimplemented!()
    }
    fn singular_values(&self, _a: &DMatrix<C64>) -> Result<DVector<f64>, LinalgError> {
        unimplemented!()
    }
    fn lu(&self, _a: &DMatrix<f64>) -> Result<Lu<f64>, LinalgError> {
        unimplemented!()
    }
    fn lu_complex(&self, _a: &DMatrix<C64>) -> Result<Lu<C64>, LinalgError> {
        unimplemented!()
    }
    fn qr(&self, _a: &DMatrix<f64>) -> Result<Qr<f64>, LinalgError> {
        unimplemented!()
    }
    fn qr_complex(&self, _a: &DMatrix<C64>) -> Result<Qr<C64>, LinalgError> {
        unimplemented!()
    }
    fn schur(&self, _a: &DMatrix<f64>) -> Result<RealSchur, LinalgError> {
        unimplemented!()
    }
}
