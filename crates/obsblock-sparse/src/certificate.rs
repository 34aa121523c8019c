//! Residual certificates of a design in `O(nnz(L) k + q n k)`: nothing here trusts the formulas
//! that built the gain. With `L_cl = L + B F` (`F = F2`, or `F1 C_O`), applied as an operator:
//!
//! * `||L_cl vhat - lambda_p vhat|| / (scale ||vhat||)`: the blocked mode is kept;
//! * `||C_A vhat|| / ||vhat||`: the adversary cannot see it;
//! * `||[L_cl - lambda_p I; C_A] vhat|| / (scale ||vhat||)`: an upper bound on the PBH margin;
//! * `||L_cl v_i - lambda_i v_i|| / (scale ||v_i||)` for the computed modes promised to stay.
//!
//! The full closed-loop spectrum is not computed (it needs a dense `n x n` matrix); see
//! [`crate::closed_loop_spectrum`] for networks below the dense limit.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::C64;

use crate::SparsePlant;
use crate::plant::{norm_complex, residual_norm};

/// The certificates of one design (same definitions as `obsblock_assign::Verification`).
#[derive(Debug, Clone, PartialEq)]
pub struct Certificate {
    /// `||L_cl vhat - lambda_p vhat|| / (scale ||vhat||)`.
    pub blocked_residual: f64,
    /// `||C_A vhat|| / ||vhat||`.
    pub adversary_residual: f64,
    /// `||C_A v_p|| / ||v_p||` in the open loop.
    pub open_loop_adversary_margin: f64,
    /// `||[L_cl - lambda_p I; C_A] vhat|| / (scale ||vhat||)`.
    pub pbh_certificate: f64,
    /// The computed modes promised to stay, with `||L_cl v - lambda v|| / (scale ||v||)`.
    pub kept: Vec<(C64, f64)>,
    /// Largest kept residual (0 when no other mode was computed).
    pub max_kept_residual: f64,
    /// Frobenius norm of the designed gain (F2, or F1).
    pub gain_norm: f64,
}

impl Certificate {
    /// All residuals are at most `tolerance` (e.g. `1e-9`).
    pub fn passes(&self, tolerance: f64) -> bool {
        self.blocked_residual <= tolerance
            && self.adversary_residual <= tolerance
            && self.pbh_certificate <= tolerance
            && self.max_kept_residual <= tolerance
    }
}

/// The closed loop `L_cl x = L x + B (F x)`, with `F x` given by `state_gain`.
pub(crate) struct ClosedLoopOperator<'a> {
    pub plant: &'a SparsePlant,
    pub state_gain: &'a (dyn Fn(&[C64]) -> DVector<C64> + Sync),
}

impl ClosedLoopOperator<'_> {
    fn apply(&self, x: &[C64]) -> Vec<C64> {
        let mut y = vec![C64::new(0.0, 0.0); x.len()];
        self.plant.apply_complex(x, &mut y);
        let fx = (self.state_gain)(x);
        for (j, &r) in self.plant.actuators().iter().enumerate() {
            y[r] += fx[j];
        }
        y
    }

    /// `||L_cl v - lambda v|| / (scale ||v||)`.
    fn residual(&self, v: &[C64], lambda: C64) -> (f64, f64) {
        let scale = self.plant.scale().max(f64::MIN_POSITIVE);
        let r = residual_norm(&self.apply(v), v, lambda);
        (r / (scale * norm_complex(v)), r)
    }

    /// Compute every certificate.
    pub(crate) fn certify(
        &self,
        lambda_p: C64,
        vhat: &DVector<C64>,
        v_p: &DVector<C64>,
        kept_values: &[C64],
        kept_vectors: &DMatrix<C64>,
        gain_norm: f64,
    ) -> Certificate {
        use rayon::prelude::*;
        let scale = self.plant.scale().max(f64::MIN_POSITIVE);
        let compromised = self.plant.compromised();
        let vnorm = vhat.norm();
        let (blocked_residual, blocked_abs) = self.residual(vhat.as_slice(), lambda_p);
        let ca = compromised
            .iter()
            .map(|&s| vhat[s].norm_sqr())
            .sum::<f64>()
            .sqrt();
        let adversary_residual = ca / vnorm;
        let pbh_certificate = (blocked_abs * blocked_abs + ca * ca).sqrt() / (scale * vnorm);
        let open_loop_adversary_margin = compromised
            .iter()
            .map(|&s| v_p[s].norm_sqr())
            .sum::<f64>()
            .sqrt()
            / v_p.norm();
        let kept: Vec<(C64, f64)> = (0..kept_values.len())
            .into_par_iter()
            .map(|c| {
                let v: Vec<C64> = kept_vectors.column(c).iter().copied().collect();
                (kept_values[c], self.residual(&v, kept_values[c]).0)
            })
            .collect();
        let max_kept_residual = kept.iter().map(|k| k.1).fold(0.0, f64::max);
        Certificate {
            blocked_residual,
            adversary_residual,
            open_loop_adversary_margin,
            pbh_certificate,
            kept,
            max_kept_residual,
            gain_norm,
        }
    }
}
