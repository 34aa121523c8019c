//! Full pole placement: a real gain `K` with `eig(A - B K) = poles` (the MATLAB/SciPy convention).
//!
//! Algorithm (Kautsky–Nichols–Van Dooren 1985):
//! 1. compress the inputs, `B = U0 Sigma V^T` (SVD, so rank-deficient B is handled);
//! 2. for every pole, an orthonormal basis of the admissible eigenvectors
//!    `S_j = null(U1^T (A - p_j I))` by a QR factorisation;
//! 3. choose one unit eigenvector per pole in its `S_j` ([`crate::PlaceMethod`]): KNV method 0
//!    sweeps for several inputs; for one input each `S_j` is a line, the eigenvectors are
//!    determined and KNV degenerates to the direct eigenvector method, which needs no powers of
//!    `A` and no controllability matrix (unlike Ackermann's formula) — only orthogonal
//!    factorisations and one LU solve;
//! 4. `M = X diag(p) X^{-1}` (formed in real arithmetic from the real and imaginary parts of
//!    conjugate eigenvectors), `K = V Sigma^{-1} U0^T (A - M)`.
//!
//! Then the result is checked independently: the eigenvalues of `A - B K` are recomputed, matched
//! to the requested poles, and compared with a tolerance derived from the conditioning.

mod knv;
mod subspace;

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64};

pub(crate) use subspace::InputCompression;

use crate::pbh::controllability_margins_with;
use crate::poles::{error_floor, matched, max_multiplicity, normalize, rel_error, spectrum};
use crate::util::{check_pair, norm_bound, thin_norm2};
use crate::{PlaceError, PlaceMethod, PlaceParams, PlaceWarning};

/// Safety factor of the first-order error prediction `c n eps cond(X) scale / |p|`.
const PREDICTION_FACTOR: f64 = 10.0;

/// A computed gain and its independent check.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// `K` (m x n): `eig(A - B K)` are the poles.
    pub gain: DMatrix<f64>,
    /// The requested poles in placement order (conjugate pairs adjacent, positive imaginary
    /// part first).
    pub poles: Vec<C64>,
    /// The recomputed eigenvalues of `A - B K`, `achieved_poles[j]` matched to `poles[j]`.
    pub achieved_poles: Vec<C64>,
    /// Each pole's relative error `|achieved - requested| / max(|p|, 1e-3 * scale)` (see
    /// [`crate::poles`](crate) docs).
    pub rel_errors: Vec<f64>,
    /// The largest of [`Placement::rel_errors`].
    pub max_rel_error: f64,
    /// First-order prediction of the largest relative error from the conditioning:
    /// `10 n eps cond(X) (norm(A) + norm(B) norm(K)) / max(|p|, floor)`.
    pub predicted_error: f64,
    /// 2-norm condition number of the unit-column closed-loop eigenvector matrix.
    pub eigenvector_condition: f64,
    /// Spectral norm of the gain.
    pub gain_norm: f64,
    /// KNV sweeps (0 for the direct method).
    pub iterations: usize,
    /// The sweeps met the convergence tolerance (always true for the direct method).
    pub converged: bool,
    /// The method actually used.
    pub method: PlaceMethod,
    /// What the caller must know; empty when the placement is accurate and the gain moderate.
    pub warnings: Vec<PlaceWarning>,
}

impl Placement {
    /// No [`PlaceWarning::PolesMissed`] or [`PlaceWarning::WorseThanPredicted`].
    pub fn is_accurate(&self) -> bool {
        !self
            .warnings
            .iter()
            .any(|w| !matches!(w, PlaceWarning::LargeGain { .. }))
    }
}

/// A gain `K` with `eig(A - B K) = poles` (see the module docs for the method).
///
/// Errors: shapes ([`PlaceError::DimensionMismatch`]), non-finite data, wrong pole count, poles not
/// self-conjugate, a pole repeated more than `rank(B)` times, an uncontrollable mode (PBH margin
/// below `params.pbh_threshold`, naming the mode). An inaccurate result is returned with warnings
/// (or rejected with `params.strict`).
///
/// ```
/// use nalgebra::DMatrix;
/// use obsblock_linalg::{Nalgebra, C64};
/// use obsblock_observer::{place, PlaceParams};
///
/// let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -1.0, -2.0, -3.0]);
/// let b = DMatrix::from_row_slice(3, 2, &[0.0, 1.0, 1.0, 0.0, 0.0, 1.0]);
/// let poles = [C64::new(-2.0, 1.0), C64::new(-2.0, -1.0), C64::new(-5.0, 0.0)];
/// let p = place(&Nalgebra, &a, &b, &poles, &PlaceParams::default()).unwrap();
/// assert!(p.max_rel_error < 1e-10 && p.warnings.is_empty());
/// assert_eq!(p.gain.shape(), (2, 3));
/// ```
pub fn place<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[C64],
    params: &PlaceParams,
) -> Result<Placement, PlaceError> {
    check_pair(a, b, "B")?;
    let n = a.nrows();
    if poles.len() != n {
        return Err(PlaceError::PoleCount {
            expected: n,
            found: poles.len(),
        });
    }
    let poles = normalize(poles)?;
    let comp = InputCompression::new(backend, a, b)?;
    let (multiplicity, pole) = max_multiplicity(&poles);
    if multiplicity > comp.rank {
        return Err(PlaceError::Multiplicity {
            pole,
            multiplicity,
            rank: comp.rank,
        });
    }
    let pbh = controllability_margins_with(backend, a, b, params.pbh_threshold)?;
    if !pbh.passed {
        return Err(PlaceError::Uncontrollable {
            mode: pbh.worst.mode,
            margin: pbh.worst.margin,
            threshold: pbh.threshold,
        });
    }
    let Solved {
        gain,
        x,
        iterations,
        converged,
        method,
    } = solve(backend, a, &comp, &poles, params)?;
    let kappa = condition(backend, &x)?;
    assess(
        backend, a, b, gain, poles, kappa, iterations, converged, method, params,
    )
}

/// What steps 2-4 produce.
pub(crate) struct Solved {
    /// The gain.
    pub gain: DMatrix<f64>,
    /// The chosen eigenvectors (unit columns).
    pub x: DMatrix<C64>,
    /// KNV sweeps.
    pub iterations: usize,
    /// Whether the sweeps converged.
    pub converged: bool,
    /// The method used.
    pub method: PlaceMethod,
}

/// Steps 2-4 of the module docs on validated input.
pub(crate) fn solve<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    comp: &InputCompression,
    poles: &[C64],
    params: &PlaceParams,
) -> Result<Solved, PlaceError> {
    // One basis per distinct pole (repeated poles share it and get independent starting vectors).
    let mut distinct: Vec<(C64, DMatrix<C64>)> = Vec::new();
    let mut index = Vec::with_capacity(poles.len());
    for &p in poles {
        if let Some(i) = distinct.iter().position(|(q, _)| *q == p) {
            index.push(i);
        } else {
            distinct.push((p, comp.admissible(backend, p)?));
            index.push(distinct.len() - 1);
        }
    }
    let subspaces: Vec<&DMatrix<C64>> = index.iter().map(|&i| &distinct[i].1).collect();
    let x0 = knv::initial(&subspaces, poles);
    let method = match params.method {
        PlaceMethod::Auto if comp.rank > 1 => PlaceMethod::RobustKnv0,
        PlaceMethod::Auto => PlaceMethod::Direct,
        PlaceMethod::RobustKnv0 if comp.rank == 1 => PlaceMethod::Direct,
        m => m,
    };
    let (x, iterations, converged) = if method == PlaceMethod::RobustKnv0 {
        let e = knv::knv0(
            backend,
            &subspaces,
            poles,
            x0,
            params.max_iterations,
            params.convergence_tolerance,
        )?;
        (e.x, e.iterations, e.converged)
    } else {
        (x0, 0, true)
    };
    let gain = gain_from_eigenvectors(backend, a, comp, &x, poles)?;
    Ok(Solved {
        gain,
        x,
        iterations,
        converged,
        method,
    })
}

/// `K = V Sigma^{-1} U0^T (A - X Lambda X^{-1})`, in real arithmetic.
fn gain_from_eigenvectors<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    comp: &InputCompression,
    x: &DMatrix<C64>,
    poles: &[C64],
) -> Result<DMatrix<f64>, PlaceError> {
    let n = poles.len();
    let mut xr = DMatrix::<f64>::zeros(n, n);
    let mut lr = DMatrix::<f64>::zeros(n, n);
    let mut j = 0;
    while j < n {
        let p = poles[j];
        if p.im == 0.0 {
            xr.set_column(j, &x.column(j).map(|z| z.re));
            lr[(j, j)] = p.re;
            j += 1;
        } else {
            // A (xr + i xi) = (a + ib)(xr + i xi)  =>  A [xr xi] = [xr xi] [[a, b], [-b, a]].
            xr.set_column(j, &x.column(j).map(|z| z.re));
            xr.set_column(j + 1, &x.column(j).map(|z| z.im));
            lr[(j, j)] = p.re;
            lr[(j, j + 1)] = p.im;
            lr[(j + 1, j)] = -p.im;
            lr[(j + 1, j + 1)] = p.re;
            j += 2;
        }
    }
    // M X = X Lambda  <=>  X^T M^T = (X Lambda)^T.
    let m = match backend.lu(&xr)?.solve_transpose(&(&xr * &lr).transpose()) {
        Ok(mt) => mt.transpose(),
        Err(obsblock_linalg::LinalgError::Singular { rcond, .. }) => {
            return Err(PlaceError::IllConditioned {
                eigenvector_condition: 1.0 / rcond.max(f64::MIN_POSITIVE),
            });
        }
        Err(e) => return Err(e.into()),
    };
    Ok(&comp.v_sinv * (&comp.u0t * (a - m)))
}

/// 2-norm condition number of the unit-column eigenvector matrix.
pub(crate) fn condition<B: Backend>(backend: &B, x: &DMatrix<C64>) -> Result<f64, PlaceError> {
    let s = backend.singular_values(x)?;
    let smax = s.iter().copied().fold(0.0, f64::max);
    let smin = s.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    })
}

/// Recompute `eig(A - B K)`, match, measure, warn.
#[allow(clippy::too_many_arguments)]
pub(crate) fn assess<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    gain: DMatrix<f64>,
    poles: Vec<C64>,
    kappa: f64,
    iterations: usize,
    converged: bool,
    method: PlaceMethod,
    params: &PlaceParams,
) -> Result<Placement, PlaceError> {
    let computed = spectrum(backend, &(a - b * &gain))?;
    let norm_a = norm_bound(a);
    let norm_b = thin_norm2(backend, b)?;
    let gain_norm = thin_norm2(backend, &gain)?;
    let floor = error_floor(norm_a, &poles);
    let (achieved, max_rel_error) = matched(&poles, &computed, floor);
    let rel_errors = poles
        .iter()
        .zip(&achieved)
        .map(|(&p, &z)| rel_error(p, z, floor))
        .collect();
    let n = poles.len() as f64;
    let scale = norm_a + norm_b * gain_norm;
    let predicted_error = poles
        .iter()
        .map(|p| PREDICTION_FACTOR * n * f64::EPSILON * kappa * scale / p.norm().max(floor))
        .fold(0.0, f64::max);
    let mut warnings = Vec::new();
    if crate::util::exceeds(max_rel_error, params.accuracy) {
        warnings.push(PlaceWarning::PolesMissed {
            max_rel_error,
            accuracy: params.accuracy,
            eigenvector_condition: kappa,
        });
    } else if max_rel_error > predicted_error {
        warnings.push(PlaceWarning::WorseThanPredicted {
            max_rel_error,
            predicted: predicted_error,
            eigenvector_condition: kappa,
        });
    }
    let system_scale = poles.iter().map(|p| p.norm()).fold(norm_a, f64::max);
    let gain_threshold = params.gain_ratio * system_scale / norm_b.max(f64::MIN_POSITIVE);
    if gain_norm > gain_threshold {
        warnings.push(PlaceWarning::LargeGain {
            norm: gain_norm,
            threshold: gain_threshold,
        });
    }
    if let (true, Some(w)) = (params.strict, warnings.first()) {
        return Err(PlaceError::Inaccurate { warning: w.clone() });
    }
    Ok(Placement {
        gain,
        poles,
        achieved_poles: achieved,
        rel_errors,
        max_rel_error,
        predicted_error,
        eigenvector_condition: kappa,
        gain_norm,
        iterations,
        converged,
        method,
        warnings,
    })
}
