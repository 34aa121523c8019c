//! Output feedback `u = -F1 y_O` (the paper's Algorithm 1, in general labelling):
//! `F1 = (Z - L1 V_h) (C_O V_h)^{-1}` with `V_h` the eigenvectors of `Lambda_D` (`v_p` replaced by
//! `vhat`, and its conjugate for a complex pair), `Z` their actuator rows scaled by the eigenvalues
//! and `L1` the actuator rows of `L`. Only the `h` eigenvalues of `Lambda_D` are kept; the other
//! `n - h` move, possibly into the right half plane (see the verification's stability flag).
//!
//! Several modes at once: `Lambda_D` holds every blocked `lambda_i` (and conjugates), `V_h` has
//! each `vhat_i` in place of `v_i`, and the same formula gives one `F1` for which every `vhat_i` is
//! a closed-loop eigenvector: `(L + B F1 C_O) V_h = V_h Lambda_D` column by column. It needs as many
//! sensors as blocked eigenvalues, and Corollary 2 applies to each `vhat_i` on its own.
//!
//! Infeasibility is an outcome, not an error: when `C_O V_h` is singular for every admissible
//! `Lambda_D`, the result says why (Corollary 2), never a NaN gain.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::{Backend, C64};

use crate::error::{fmt_c, fmt_nodes};
use crate::spectrum::Spectrum;
use crate::verify::{ClosedLoop, Verification, VerifyParams};
use crate::{BlockedMode, BlockingSet, DesignError, Modes, Plant};

/// How `Lambda_D` was chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum LambdaDChoice {
    /// Given by the user (each value matched to the nearest eigenvalue).
    Given,
    /// Chosen to make `C_O V_h` best conditioned, over every admissible set (`exhaustive`) or
    /// greedily one eigenvalue (or conjugate pair) at a time.
    Automatic {
        /// Whether every admissible set was tried.
        exhaustive: bool,
        /// How many candidate sets were evaluated.
        evaluated: usize,
    },
}

impl std::fmt::Display for LambdaDChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Given => write!(f, "given"),
            Self::Automatic {
                exhaustive: true,
                evaluated,
            } => {
                write!(f, "best conditioned of all {evaluated} admissible sets")
            }
            Self::Automatic {
                exhaustive: false,
                evaluated,
            } => {
                write!(
                    f,
                    "chosen greedily for conditioning, {evaluated} candidates evaluated"
                )
            }
        }
    }
}

/// A designed output-feedback gain.
#[derive(Debug, Clone)]
pub struct OutputFeedback {
    /// The preserved eigenvalues `Lambda_D`, in sensor-column order of `V_h`.
    pub lambda_d: Vec<C64>,
    /// Their indices in the open-loop spectrum.
    pub lambda_d_indices: Vec<usize>,
    /// The desired closed-loop eigenvectors (n x h).
    pub v_h: DMatrix<C64>,
    /// `F1` (q x h): rows in actuator order, columns in sensor order.
    pub f1: DMatrix<f64>,
    /// 2-norm condition number of `C_O V_h` (columns of unit norm).
    pub condition: f64,
    /// Largest imaginary part dropped from `F1`, relative to `max |F1|`.
    pub imaginary_residual: f64,
    /// How `Lambda_D` was chosen.
    pub choice: LambdaDChoice,
}

/// Why output feedback cannot block the mode.
#[derive(Debug, Clone, PartialEq)]
pub enum InfeasibilityKind {
    /// No sensors were given.
    NoSensors,
    /// A complex `lambda_p` needs its conjugate in `Lambda_D`, so at least two sensors.
    TooFewSensors {
        /// Sensors available.
        have: usize,
        /// Sensors needed.
        need: usize,
    },
    /// `vhat` vanishes at every sensor, so `C_O V_h` has a zero column whatever `Lambda_D` is.
    SensorsMissBlockedEigenvector {
        /// The sensors (0-based).
        sensors: Vec<usize>,
    },
    /// The blocked eigenvectors (with the conjugates of complex ones), seen at the sensors, are
    /// linearly dependent: `C_O [vhat_1 .. vhat_k]` has reciprocal condition below the tolerance,
    /// so `C_O V_h` is singular whatever the other members of `Lambda_D` are.
    BlockedEigenvectorsDependentAtSensors {
        /// How many blocked eigenvectors (conjugates counted).
        blocked: usize,
        /// The reciprocal condition of `C_O [vhat_1 .. vhat_k]` (unit columns).
        reciprocal_condition: f64,
    },
    /// `C_O V_h` is singular (to the tolerance) for every admissible `Lambda_D`.
    SingularForEveryChoice {
        /// The best reciprocal condition number found.
        best_reciprocal_condition: f64,
    },
    /// `C_O V_h` is singular for the `Lambda_D` the user gave.
    SingularForGivenLambdaD {
        /// Its reciprocal condition number.
        reciprocal_condition: f64,
    },
}

/// An infeasible output-feedback request, with an explanation for people.
#[derive(Debug, Clone, PartialEq)]
pub struct Infeasibility {
    /// The machine-readable reason.
    pub kind: InfeasibilityKind,
    /// What it means and what to do.
    pub explanation: String,
}

/// The result of an output-feedback design.
#[derive(Debug, Clone)]
pub enum OutputFeedbackOutcome {
    /// A gain was found, and checked: one verification per blocked mode, in the order given.
    Designed(Box<OutputFeedback>, Vec<Verification>),
    /// No output feedback blocks the mode here.
    Infeasible(Infeasibility),
}

/// Settings of the output-feedback design.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputFeedbackParams {
    /// `Lambda_D` given by the user (matched to the nearest eigenvalues); automatic when `None`.
    pub lambda_d: Option<Vec<C64>>,
    /// `C_O V_h` counts as singular when its reciprocal condition number is below this.
    pub singular_tolerance: f64,
    /// Exhaustive search over admissible `Lambda_D` when there are at most this many; greedy beyond.
    pub exhaustive_limit: usize,
    /// Relative gap tolerance for members of `Lambda_D` (they must be simple eigenvalues).
    pub gap_tolerance: f64,
    /// The automatic `Lambda_D` chooses among this many of the slowest modes; `None`:
    /// [`crate::lambda_d_window`] (the rule both engines share).
    pub window: Option<usize>,
    /// Automatic `Lambda_D`: at most this many of the best-conditioned sets are tried in turn
    /// when a set's closed loop repeats `lambda_p` (a moved eigenvalue landing on it).
    pub retries: usize,
}

impl Default for OutputFeedbackParams {
    fn default() -> Self {
        Self {
            lambda_d: None,
            singular_tolerance: 1e-10,
            exhaustive_limit: 20_000,
            gap_tolerance: 1e-8,
            window: None,
            retries: 20,
        }
    }
}

impl OutputFeedbackOutcome {
    /// Run Algorithm 1 for the blocked modes `blocked` (one or several, each with its
    /// null-space step done): `Lambda_D` holds every blocked eigenvalue and its conjugate, and
    /// `V_h` has each `vhat_i` in place of `v_i`. One verification per blocked mode, in order.
    pub fn design<B: Backend>(
        backend: &B,
        plant: &Plant,
        spectrum: &Spectrum,
        blocked: &[&BlockedMode],
        params: &OutputFeedbackParams,
        verify: &VerifyParams,
    ) -> Result<Self, DesignError> {
        if blocked.is_empty() {
            return Err(DesignError::InvalidModes {
                reason: "no mode to block: output feedback needs at least one blocked mode".into(),
            });
        }
        let h = plant.sensors().len();
        let sensed: Vec<SensedMode<'_>> = blocked
            .iter()
            .map(|m| SensedMode {
                lambda: m.lambda,
                complex: !spectrum.is_real(m.index),
                vhat: &m.step.vhat,
                blocking: &m.blocking,
            })
            .collect();
        if let Some(why) = precheck(backend, plant.sensors(), &sensed, params.singular_tolerance)? {
            return Ok(Self::Infeasible(why));
        }
        let infeasible =
            |kind, explanation| Ok(Self::Infeasible(Infeasibility { kind, explanation }));
        let vhats: Vec<(usize, &DVector<C64>)> =
            blocked.iter().map(|m| (m.index, &m.step.vhat)).collect();
        let core = forced_members(spectrum, &vhats);
        let cols_for = |set: &[usize]| -> DMatrix<C64> {
            let mut v = DMatrix::zeros(plant.node_count(), set.len());
            for (c, &i) in set.iter().enumerate() {
                let col =
                    blocked_column(spectrum, &vhats, i).unwrap_or_else(|| spectrum.right_vector(i));
                v.set_column(c, &col);
            }
            v
        };
        let given = params.lambda_d.is_some();
        let (ranked, choice): (Vec<(Vec<usize>, f64)>, LambdaDChoice) = match &params.lambda_d {
            Some(given) => {
                let set = match_lambda_d(
                    spectrum,
                    given,
                    &core,
                    h,
                    params.gap_tolerance,
                    plant.scale(),
                )?;
                let rcond = reciprocal_condition(backend, &cols_for(&set), plant.sensors())?;
                if rcond < params.singular_tolerance {
                    return infeasible(
                        InfeasibilityKind::SingularForGivenLambdaD {
                            reciprocal_condition: rcond,
                        },
                        format!(
                            "C_O V_h is singular for the given Lambda_D (reciprocal condition {rcond:.2e}): condition 3 \
                             of Theorem 1 fails; choose other eigenvalues or leave Lambda_D out to search automatically"
                        ),
                    );
                }
                (vec![(set, rcond)], LambdaDChoice::Given)
            }
            None => {
                let top = vhats.iter().map(|&(i, _)| i).max().unwrap_or(0);
                let window = params
                    .window
                    .unwrap_or_else(|| crate::lambda_d_window(top, h));
                let tolerance = params.gap_tolerance * plant.scale();
                let units =
                    crate::candidate_units(spectrum, &core, window, tolerance, plant.scale());
                let search = crate::search_lambda_d(
                    &core,
                    &units,
                    h,
                    params.exhaustive_limit,
                    &mut |set: &[usize]| {
                        reciprocal_condition(backend, &cols_for(set), plant.sensors())
                    },
                )?;
                let best = search.ranked.first().map_or(0.0, |(_, r)| *r);
                if best < params.singular_tolerance {
                    let evaluated = search.evaluated;
                    return infeasible(
                        InfeasibilityKind::SingularForEveryChoice {
                            best_reciprocal_condition: best,
                        },
                        format!(
                            "C_O V_h is singular for every admissible Lambda_D among the {window} slowest modes \
                             ({evaluated} evaluated, best reciprocal condition {best:.2e}): condition 3 of Theorem 1 \
                             fails; move or add sensors, give Lambda_D, or use the observer-based design"
                        ),
                    );
                }
                let ranked: Vec<_> = search
                    .ranked
                    .into_iter()
                    .filter(|(_, r)| *r >= params.singular_tolerance)
                    .take(params.retries.max(1))
                    .collect();
                let choice = LambdaDChoice::Automatic {
                    exhaustive: search.exhaustive,
                    evaluated: search.evaluated,
                };
                (ranked, choice)
            }
        };
        // F1 for one Lambda_D and its verification at every blocked mode.
        let gain_for = |set: Vec<usize>,
                        rcond: f64|
         -> Result<(OutputFeedback, Vec<Verification>), DesignError> {
            let v_h = cols_for(&set);
            let lambda_d: Vec<C64> = set.iter().map(|&i| spectrum.values[i]).collect();
            let (f1, imaginary_residual) = real_gain(&gain(backend, plant, &v_h, &lambda_d)?);
            let state_gain = &f1 * plant.sensor_matrix();
            let kept_cols: Vec<usize> = (0..set.len())
                .filter(|&c| !core.contains(&set[c]))
                .collect();
            let kept_vectors = v_h.select_columns(kept_cols.iter());
            let v_ps: Vec<DVector<C64>> = blocked
                .iter()
                .map(|m| spectrum.right_vector(m.index))
                .collect();
            let loops: Vec<ClosedLoop<'_>> = blocked
                .iter()
                .zip(&v_ps)
                .map(|(m, v_p)| ClosedLoop {
                    gain: &state_gain,
                    gain_norm: f1.norm(),
                    lambda_p: m.step.lambda,
                    vhat: &m.step.vhat,
                    v_p,
                    kept_values: kept_cols.iter().map(|&c| lambda_d[c]).collect(),
                    kept_vectors: &kept_vectors,
                    also_blocked: blocked
                        .iter()
                        .filter(|o| o.index != m.index)
                        .map(|o| o.lambda)
                        .collect(),
                })
                .collect();
            let verifications = Verification::compute_each(backend, plant, &loops, verify)?;
            let of = OutputFeedback {
                lambda_d,
                lambda_d_indices: set,
                v_h,
                f1,
                condition: 1.0 / rcond,
                imaginary_residual,
                choice: choice.clone(),
            };
            Ok((of, verifications))
        };
        // The best-conditioned set whose closed loop repeats no blocked eigenvalue; the first
        // when none avoids it (its verification then reports the failure) or the set was given.
        let mut first = None;
        for (set, rcond) in ranked {
            let (of, verifications) = gain_for(set, rcond)?;
            let repeats = verifications
                .iter()
                .any(|v| v.blocked_multiplicity.is_some_and(|k| k > 1));
            if !repeats || given {
                first = Some((of, verifications));
                break;
            }
            first.get_or_insert((of, verifications));
        }
        let Some((of, verifications)) = first else {
            return Err(DesignError::InvalidPlant {
                reason: "no admissible Lambda_D".into(),
            });
        };
        Ok(Self::Designed(Box::new(of), verifications))
    }
}

/// The members `Lambda_D` must hold (both engines): every blocked index (`vhats` pairs each
/// with its `vhat`) and its conjugate, sorted.
pub fn forced_members(modes: &dyn Modes, vhats: &[(usize, &DVector<C64>)]) -> Vec<usize> {
    let mut core: Vec<usize> = vhats
        .iter()
        .flat_map(|&(i, _)| std::iter::once(i).chain(modes.conjugate_of(i)))
        .collect();
    core.sort_unstable();
    core.dedup();
    core
}

/// The column of `V_h` for mode `i` when it is blocked (its `vhat`) or the conjugate of a
/// blocked mode (the conjugate `vhat`); `None` for a mode kept with its own eigenvector.
pub fn blocked_column(
    modes: &dyn Modes,
    vhats: &[(usize, &DVector<C64>)],
    i: usize,
) -> Option<DVector<C64>> {
    vhats.iter().find_map(|&(p, vhat)| {
        if p == i {
            Some(vhat.clone())
        } else if modes.conjugate_of(p) == Some(i) {
            Some(vhat.conjugate())
        } else {
            None
        }
    })
}

/// `F1 = (Z - L1 V_h) (C_O V_h)^{-1}`, via `(C_O V_h)^T F1^T = (Z - L1 V_h)^T`.
fn gain<B: Backend>(
    backend: &B,
    plant: &Plant,
    v_h: &DMatrix<C64>,
    lambda_d: &[C64],
) -> Result<DMatrix<C64>, DesignError> {
    let l1 = plant
        .laplacian()
        .select_rows(plant.actuators().iter())
        .map(|x| C64::new(x, 0.0));
    let mut rhs = -(&l1 * v_h);
    for (c, &z) in lambda_d.iter().enumerate() {
        for (j, &r) in plant.actuators().iter().enumerate() {
            rhs[(j, c)] += z * v_h[(r, c)];
        }
    }
    let x = v_h.select_rows(plant.sensors().iter());
    Ok(solve_f1(backend, &x, &rhs)?)
}

/// `F1 = rhs X^{-1}` for `X = C_O V_h` (h x h) and `rhs = Z - L1 V_h` (q x h), through
/// `X^T F1^T = rhs^T`: the solve both engines share (they form `rhs` their own way).
pub fn solve_f1<B: Backend>(
    backend: &B,
    x: &DMatrix<C64>,
    rhs: &DMatrix<C64>,
) -> Result<DMatrix<C64>, obsblock_linalg::LinalgError> {
    Ok(backend
        .lu_complex(&x.transpose())?
        .solve(&rhs.transpose())?
        .transpose())
}

/// The real gain of a complex `F1` (real for a self-conjugate `Lambda_D`), and the largest
/// imaginary part dropped, relative to `max |F1|`.
pub fn real_gain(f1c: &DMatrix<C64>) -> (DMatrix<f64>, f64) {
    let f1 = f1c.map(|z| z.re);
    let big = f1
        .iter()
        .map(|x| x.abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let imaginary = f1c.iter().map(|z| z.im.abs()).fold(0.0, f64::max) / big;
    (f1, imaginary)
}

/// A blocked mode as the output-feedback precheck sees it.
#[derive(Debug, Clone, Copy)]
pub struct SensedMode<'a> {
    /// Its eigenvalue.
    pub lambda: C64,
    /// Whether it is complex (its conjugate is blocked with it and takes a sensor too).
    pub complex: bool,
    /// Its blocked eigenvector.
    pub vhat: &'a DVector<C64>,
    /// Where it is blocked.
    pub blocking: &'a BlockingSet,
}

/// The conditions of Theorem 1 that no choice of `Lambda_D` can repair, checked before any
/// search, by both engines, for one or several blocked modes: sensors exist, there are as many
/// as blocked eigenvalues (conjugates counted), no `vhat_i` vanishes at every sensor (Corollary
/// 2, mode by mode), and the blocked eigenvectors seen at the sensors are independent
/// (reciprocal condition of `C_O [vhat_1 .. vhat_k]` at least `singular_tolerance`). `None` when
/// output feedback may exist.
pub fn precheck<B: Backend>(
    backend: &B,
    sensors: &[usize],
    blocked: &[SensedMode<'_>],
    singular_tolerance: f64,
) -> Result<Option<Infeasibility>, obsblock_linalg::LinalgError> {
    let h = sensors.len();
    let need: usize = blocked.iter().map(|m| if m.complex { 2 } else { 1 }).sum();
    let hidden = blocked
        .iter()
        .find(|m| m.vhat.select_rows(sensors.iter()).norm() <= 1e-10 * m.vhat.norm());
    let (kind, explanation) = if h == 0 {
        (
            InfeasibilityKind::NoSensors,
            "no sensors are given; output feedback needs at least one".to_string(),
        )
    } else if h < need {
        let why = match blocked {
            [one] => format!(
                "lambda_p = {} is complex, so Lambda_D must hold it and its conjugate",
                fmt_c(one.lambda)
            ),
            _ => format!(
                "Lambda_D must hold every blocked eigenvalue ({}) and the conjugate of each complex one, {need} values",
                blocked
                    .iter()
                    .map(|m| fmt_c(m.lambda))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        (
            InfeasibilityKind::TooFewSensors { have: h, need },
            format!(
                "{why}: at least {need} sensors, {h} given (Algorithm 1 keeps one eigenvalue per sensor)"
            ),
        )
    } else if let Some(m) = hidden {
        (
            InfeasibilityKind::SensorsMissBlockedEigenvector {
                sensors: sensors.to_vec(),
            },
            corollary2_explanation(sensors, m.lambda, m.blocking),
        )
    } else {
        let seen = blocked_at_sensors(sensors, blocked);
        let rcond = sensing_condition(backend, seen)?;
        if rcond >= singular_tolerance {
            return Ok(None);
        }
        (
            InfeasibilityKind::BlockedEigenvectorsDependentAtSensors {
                blocked: need,
                reciprocal_condition: rcond,
            },
            format!(
                "the {need} blocked eigenvectors (conjugates counted), seen at the sensors {}, are linearly dependent \
                 (C_O [vhat_1 .. vhat_{need}] has reciprocal condition {rcond:.2e}), so C_O V_h is singular for every \
                 admissible Lambda_D (condition 3 of Theorem 1 fails). These sensors cannot tell the blocked modes apart; \
                 block fewer modes by output feedback, move or add sensors, or use the observer-based design",
                fmt_nodes(sensors)
            ),
        )
    };
    Ok(Some(Infeasibility { kind, explanation }))
}

/// `C_O [vhat_1 .. vhat_k]`: the blocked eigenvectors (a complex one with its conjugate) at the
/// sensors, one column each.
fn blocked_at_sensors(sensors: &[usize], blocked: &[SensedMode<'_>]) -> DMatrix<C64> {
    let cols: Vec<DVector<C64>> = blocked
        .iter()
        .flat_map(|m| std::iter::once(m.vhat.clone()).chain(m.complex.then(|| m.vhat.conjugate())))
        .map(|v| v.select_rows(sensors.iter()))
        .collect();
    DMatrix::from_fn(sensors.len(), cols.len(), |r, c| cols[c][r])
}

/// Reciprocal 2-norm condition of `C_O V` with unit columns.
fn reciprocal_condition<B: Backend>(
    backend: &B,
    v: &DMatrix<C64>,
    sensors: &[usize],
) -> Result<f64, DesignError> {
    Ok(sensing_condition(backend, v.select_rows(sensors.iter()))?)
}

/// `1 / cond(C_O V_h)` with unit columns, the conditioning both engines rank `Lambda_D` by, from
/// the sensor rows `x = C_O V_h` (h x k; while a greedy search grows the set, `k < h` and the
/// smallest of the `k` singular values counts). Zero for a zero column.
pub fn sensing_condition<B: Backend>(
    backend: &B,
    mut x: DMatrix<C64>,
) -> Result<f64, obsblock_linalg::LinalgError> {
    for mut c in x.column_iter_mut() {
        let nrm = c.norm();
        if nrm == 0.0 {
            return Ok(0.0);
        }
        c.unscale_mut(nrm);
    }
    let s = backend.singular_values(&x)?;
    let hi = s.iter().copied().fold(0.0, f64::max);
    let lo = s.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(if hi > 0.0 { lo / hi } else { 0.0 })
}

/// Match user-given `Lambda_D` values to distinct simple eigenvalues; it must contain every
/// blocked eigenvalue and its conjugate (`core`), be self-conjugate, and have exactly `h` members.
fn match_lambda_d(
    spectrum: &Spectrum,
    given: &[C64],
    core: &[usize],
    h: usize,
    gap_tol: f64,
    scale: f64,
) -> Result<Vec<usize>, DesignError> {
    let invalid = |reason: String| DesignError::InvalidLambdaD { reason };
    if given.len() != h {
        return Err(invalid(format!(
            "has {} values but there are {h} sensors; Algorithm 1 needs exactly one preserved eigenvalue per sensor",
            given.len()
        )));
    }
    let mut set = Vec::with_capacity(h);
    for (pos, &z) in given.iter().enumerate() {
        let i = spectrum.nearest(z);
        let d = (spectrum.values[i] - z).norm();
        let second = (0..spectrum.len())
            .filter(|&j| j != i)
            .map(|j| (spectrum.values[j] - z).norm())
            .fold(f64::INFINITY, f64::min);
        if d >= 0.5 * second {
            return Err(invalid(format!(
                "lambda_d, entry {}: {} is not clearly one eigenvalue of L (nearest {}, next nearest at distance {second:.3e})",
                pos + 1,
                fmt_c(z),
                fmt_c(spectrum.values[i])
            )));
        }
        if set.contains(&i) {
            return Err(invalid(format!(
                "lambda_d, entry {}: {} repeats an eigenvalue",
                pos + 1,
                fmt_c(z)
            )));
        }
        spectrum.require_simple(i, gap_tol, scale, "a member of Lambda_D")?;
        set.push(i);
    }
    if let Some(&missing) = core.iter().find(|i| !set.contains(i)) {
        return Err(invalid(format!(
            "must contain every blocked eigenvalue and its conjugate; {} is missing",
            fmt_c(spectrum.values[missing])
        )));
    }
    for &i in &set {
        if let Some(j) = spectrum.conjugate_of(i)
            && !set.contains(&j)
        {
            return Err(invalid(format!(
                "is not self-conjugate: {} lacks its conjugate",
                fmt_c(spectrum.values[i])
            )));
        }
    }
    Ok(set)
}

/// The Corollary 2 diagnosis when `vhat` vanishes at every sensor.
fn corollary2_explanation(sensors: &[usize], lambda: C64, blocking: &BlockingSet) -> String {
    let mut text = format!(
        "the blocked eigenvector vhat (lambda_p = {}) vanishes at every sensor {}, so C_O vhat = 0 and C_O V_h is \
         singular for every admissible Lambda_D (condition 3 of Theorem 1 fails). Output feedback cannot make a mode \
         unobservable at the compromised nodes without also hiding it from the sensors, and observability at the \
         output is invariant under output feedback (Corollary 2)",
        fmt_c(lambda),
        fmt_nodes(sensors)
    );
    if let crate::BlockingKind::Cutset {
        cut,
        compromised_side,
        ..
    } = &blocking.kind
    {
        let mut zone: Vec<usize> = cut.iter().chain(compromised_side.iter()).copied().collect();
        zone.sort_unstable();
        text.push_str(&format!(
            "; the sensors lie in V_cut ∪ V_2 = {}",
            fmt_nodes(&zone)
        ));
    }
    text.push_str(". Use the observer-based design (state feedback with an observer), which needs only (C_O, -L) observable");
    text
}
