//! What an adversary could learn from the compromised outputs: the modes of a linear model
//! identified from uniformly sampled free-response data.
//!
//! The Eigensystem Realization Algorithm (Juang and Pappa, 1985; Ho–Kalman realization):
//! samples `y_k = C Phi^k x0` of a free response (`Phi = exp(A dt)`) fill the block Hankel
//! matrices `H0[i][j] = y_(i+j)` and `H1[i][j] = y_(i+j+1)`. With the SVD `H0 = U S V^T`
//! truncated to the `r` singular values above `tolerance * s_1`, the realised state matrix is
//! `Phi_r = S^-1/2 U_r^T H1 V_r S^-1/2`, and the identified continuous-time modes are
//! `log(eig(Phi_r)) / dt`. Only modes that are both excited and observable from the data
//! appear: a mode blocked at the compromised nodes is missing from any model the adversary
//! fits to `y_A`, however long it records.

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::SimError;

/// The modes identified from output samples.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifiedModel {
    /// Continuous-time modes `log(mu) / dt` of the realised model (the system's eigenvalues).
    pub modes: Vec<C64>,
    /// Singular values of the Hankel matrix, descending.
    pub hankel_singular_values: Vec<f64>,
    /// The model order: singular values above the tolerance.
    pub order: usize,
}

impl IdentifiedModel {
    /// Distance from `mode` to the nearest identified mode (infinite for an empty model).
    pub fn distance_to(&self, mode: C64) -> f64 {
        self.modes
            .iter()
            .map(|m| (m - mode).norm())
            .fold(f64::INFINITY, f64::min)
    }
}

/// Identify the modes from the columns of `y` (one sample per column, `dt` apart), with a model
/// of order at most `max_order` and the relative singular-value `tolerance` (e.g. 1e-9).
pub fn identify_modes<B: Backend>(
    backend: &B,
    y: &DMatrix<f64>,
    dt: f64,
    max_order: usize,
    tolerance: f64,
) -> Result<IdentifiedModel, SimError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimError::InvalidStep { dt });
    }
    if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) || max_order == 0 {
        return Err(SimError::InvalidOption {
            what: "identification settings",
            reason: "the order must be at least 1 and the tolerance in (0, 1)".into(),
        });
    }
    crate::error::check_finite_matrix("output samples", y)?;
    let m = y.nrows().max(1);
    let cols = 2 * max_order + 1;
    let rows = (2 * max_order).div_ceil(m) + 1;
    if y.ncols() < rows + cols + 1 || y.nrows() == 0 {
        return Err(SimError::DimensionMismatch {
            what: "output samples for identification".into(),
            expected: format!(
                "at least {} samples of at least one output",
                rows + cols + 1
            ),
            found: format!("{} samples of {} outputs", y.ncols(), y.nrows()),
        });
    }
    let hankel =
        |shift: usize| DMatrix::from_fn(rows * m, cols, |r, c| y[(r % m, r / m + c + shift)]);
    let (h0, h1) = (hankel(0), hankel(1));
    let svd = backend.svd(&h0)?;
    let s: Vec<f64> = svd.s.iter().copied().collect();
    let s1 = s.first().copied().unwrap_or(0.0);
    let order = s
        .iter()
        .take(max_order)
        .filter(|&&x| x > tolerance * s1)
        .count();
    if order == 0 {
        return Ok(IdentifiedModel {
            modes: Vec::new(),
            hankel_singular_values: s,
            order,
        });
    }
    let u = svd.u.columns(0, order);
    let v = svd.v.columns(0, order);
    let isq = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        order,
        s[..order].iter().map(|x| 1.0 / x.sqrt()),
    ));
    let phi = &isq * u.transpose() * &h1 * v * &isq;
    let eig = backend.eigen(&phi, EigenVectors::None)?;
    let modes = eig.values.iter().map(|mu| mu.ln() / dt).collect();
    Ok(IdentifiedModel {
        modes,
        hankel_singular_values: s,
        order,
    })
}
