//! State feedback `u = -F2 x` that keeps every eigenvalue of `L` and every eigenvector but `v_p`,
//! which becomes `vhat` (zero on the blocking set). Two formulas, which agree:
//!
//! * low rank (default): `F2 = g w_p^T / (w_p^T vhat)` for real `lambda_p` (rank one), and
//!   `F2 = G (W_S Vhat_S)^{-1} W_S` with `G = [g, conj g]`, `W_S = [w_p^T; w_p^H]`,
//!   `Vhat_S = [vhat, conj vhat]` for a complex pair (rank two). Needs only `lambda_p`, its left
//!   eigenvector and the null-space step: `O(q n)` once those are known.
//! * full: `B F2 = V' Lambda V'^{-1} - L` with `V'` the open-loop modal matrix with `v_p` replaced;
//!   the rows of the right side at non-actuated nodes vanish. `O(n^3)`, for cross-checks.
//!
//! Why the low-rank form is right: `w_p^T v_i = 0` for `i != p`, so `F2 v_i = 0` and every other
//! eigenpair is untouched; and `(L + B F2) vhat = L vhat + B g = lambda_p vhat` by the null-space step.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::{Backend, C64};

use crate::{DesignError, Modes, NullSpaceStep, Plant, Spectrum};

/// Which formula produced a state-feedback gain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GainFormula {
    /// `F2 = G (W_S Vhat_S)^{-1} W_S` (rank one or two).
    #[default]
    LowRank,
    /// `B F2 = V' Lambda V'^{-1} - L`.
    Full,
}

/// A state-feedback gain and how it was obtained.
#[derive(Debug, Clone)]
pub struct StateFeedback {
    /// `F2` (q x n), rows in actuator order.
    pub f2: DMatrix<f64>,
    /// Real factors with `F2 = left * right` (q x r and r x n, r = 1 or 2).
    pub left: DMatrix<f64>,
    /// See `left`.
    pub right: DMatrix<f64>,
    /// The formula used.
    pub formula: GainFormula,
    /// Largest imaginary part dropped when forming the real gain, relative to `max |F2|`.
    pub imaginary_residual: f64,
    /// For the full formula: largest entry of `V' Lambda V'^{-1} - L` at non-actuated rows,
    /// relative to `scale` (zero for the low-rank formula, which has no such rows).
    pub off_actuator_residual: f64,
}

impl StateFeedback {
    /// The low-rank formula. `p` is the index of `lambda_p` in `spectrum`.
    pub fn low_rank(
        spectrum: &Spectrum,
        p: usize,
        step: &NullSpaceStep,
    ) -> Result<Self, DesignError> {
        let w = spectrum.left_vector(p);
        let (left, right) =
            low_rank_factors(&w, &step.vhat, &step.g, step.lambda, spectrum.is_real(p))?;
        Ok(Self {
            f2: &left * &right,
            left,
            right,
            formula: GainFormula::LowRank,
            // 2 Re(g a^T) is the exact sum of the conjugate pair's terms: nothing is dropped.
            imaginary_residual: 0.0,
            off_actuator_residual: 0.0,
        })
    }

    /// The full formula `B F2 = V' Lambda V'^{-1} - L`; `O(n^3)` and needs a well-conditioned `V'`.
    pub fn full<B: Backend>(
        backend: &B,
        plant: &Plant,
        spectrum: &Spectrum,
        p: usize,
        step: &NullSpaceStep,
    ) -> Result<Self, DesignError> {
        let n = plant.node_count();
        let mut v = spectrum.right.clone();
        v.set_column(p, &step.vhat);
        if let Some(pc) = spectrum.conjugate_of(p) {
            v.set_column(pc, &step.vhat.conjugate());
        }
        // M^T = V'^{-T} (V' Lambda)^T, so solve V'^T M^T = Lambda V'^T.
        let mut lambda_vt = v.transpose();
        for (i, &z) in spectrum.values.iter().enumerate() {
            for j in 0..n {
                lambda_vt[(i, j)] *= z;
            }
        }
        let mt = backend.lu_complex(&v.transpose())?.solve(&lambda_vt)?;
        let mut bf2 = mt.transpose();
        for j in 0..n {
            for i in 0..n {
                bf2[(i, j)] -= C64::new(plant.laplacian()[(i, j)], 0.0);
            }
        }
        let actuated: Vec<bool> = (0..n).map(|k| plant.actuators().contains(&k)).collect();
        let scale = plant.scale().max(f64::MIN_POSITIVE);
        let off = (0..n)
            .filter(|&k| !actuated[k])
            .flat_map(|k| (0..n).map(move |j| (k, j)))
            .map(|(k, j)| bf2[(k, j)].norm())
            .fold(0.0, f64::max);
        let exact = bf2.select_rows(plant.actuators().iter());
        let f2 = exact.map(|z| z.re);
        let imaginary_residual = max_abs_imag(&exact) / max_abs(&f2).max(f64::MIN_POSITIVE);
        Ok(Self {
            left: DMatrix::identity(plant.actuators().len(), plant.actuators().len()),
            right: f2.clone(),
            f2,
            formula: GainFormula::Full,
            imaginary_residual,
            off_actuator_residual: off / scale,
        })
    }

    /// Rank of the stored factorisation (1 for a real `lambda_p`, 2 for a complex pair; `q` for
    /// the full formula, whose result is not factored).
    pub fn rank(&self) -> usize {
        self.left.ncols()
    }

    /// Frobenius norm of `F2`.
    pub fn gain_norm(&self) -> f64 {
        self.f2.norm()
    }
}

pub(crate) fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

pub(crate) fn max_abs_imag(m: &DMatrix<C64>) -> f64 {
    m.iter().map(|z| z.im.abs()).fold(0.0, f64::max)
}

/// The low-rank factors `F2 = left * right` of the state feedback that keeps every eigenpair
/// but `lambda_p`'s, shared by both engines: `F2 = g w_p^T / (w_p^T vhat)` (rank one) for a real
/// `lambda_p`; for a complex pair `F2 = G (W_S Vhat_S)^{-1} W_S = 2 Re(g a^T)` with `a^T` the
/// first row of `(W_S Vhat_S)^{-1} W_S` (rank two, real factors `[2 Re g, -2 Im g]` and
/// `[Re a; Im a]`). `w` is the left eigenvector (`w^T L = lambda_p w^T`).
pub fn low_rank_factors(
    w: &DVector<C64>,
    vhat: &DVector<C64>,
    g: &DVector<C64>,
    lambda: C64,
    real: bool,
) -> Result<(DMatrix<f64>, DMatrix<f64>), DesignError> {
    let (n, q) = (w.len(), g.len());
    let overlap = w.dot(vhat);
    if overlap.norm() <= 1e-12 * w.norm() * vhat.norm() {
        return Err(DesignError::DegenerateEigenvector {
            lambda,
            overlap: overlap.norm(),
        });
    }
    if real {
        let left = DMatrix::from_fn(q, 1, |j, _| g[j].re);
        let right = DMatrix::from_fn(1, n, |_, k| (w[k] / overlap).re);
        return Ok((left, right));
    }
    let wc = w.conjugate();
    let vc = vhat.conjugate();
    let x = [[w.dot(vhat), w.dot(&vc)], [wc.dot(vhat), wc.dot(&vc)]];
    let det = x[0][0] * x[1][1] - x[0][1] * x[1][0];
    if det.norm() <= 1e-12 * (x[0][0].norm() * x[1][1].norm()).max(f64::MIN_POSITIVE) {
        return Err(DesignError::DegenerateEigenvector {
            lambda,
            overlap: det.norm(),
        });
    }
    // Row 1 of X^{-1} = [x11, -x01] / det.
    let a: Vec<C64> = (0..n)
        .map(|k| (w[k] * x[1][1] - wc[k] * x[0][1]) / det)
        .collect();
    let left = DMatrix::from_fn(q, 2, |j, c| {
        if c == 0 {
            2.0 * g[j].re
        } else {
            -2.0 * g[j].im
        }
    });
    let right = DMatrix::from_fn(2, n, |r, k| if r == 0 { a[k].re } else { a[k].im });
    Ok((left, right))
}
