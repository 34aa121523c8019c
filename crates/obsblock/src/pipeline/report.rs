//! [`DesignReport`]: everything a design produced, as plain data. Its serde serialization *is*
//! the `obsblock design --json` output, on both engines, and `docs/design-report.md` documents
//! every key. Conventions: node ids are 1-based; complex quantities (eigenvalues, `v_hat`, `g`)
//! are always `[re, im]`; matrices are arrays of rows; norms are Frobenius unless the key says
//! otherwise; a quantity an engine did not compute is `null`, never absent.

use serde::{Deserialize, Serialize};

use super::Approach;

/// A complex number, serialized as `[re, im]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Complex(pub f64, pub f64);

impl From<obsblock_linalg::C64> for Complex {
    fn from(z: obsblock_linalg::C64) -> Self {
        Self(z.re, z.im)
    }
}

impl From<Complex> for obsblock_linalg::C64 {
    fn from(z: Complex) -> Self {
        Self::new(z.0, z.1)
    }
}

/// A real matrix as rows.
pub type Rows = Vec<Vec<f64>>;

/// How one part of the design ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Designed, and its verification passed.
    Ok,
    /// No gain of this kind exists here (a theorem's condition fails; `reason` says which).
    Infeasible,
    /// The computation failed (`reason` says why).
    Error,
    /// Not computed on this engine or for this request (`reason` says why).
    Skipped,
}

/// The whole report of `obsblock design`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignReport {
    /// The scenario's name, or the argument it was loaded from.
    pub scenario: String,
    /// The linear-algebra backend of the dense steps (`faer` or `nalgebra`).
    pub backend: String,
    /// The approach asked for (`all`, `state`, `output`, `observer`, `distributed`).
    pub approach: Approach,
    /// Number of nodes.
    pub nodes: usize,
    /// Whether the network is directed.
    pub directed: bool,
    /// Actuation nodes (1-based).
    pub actuators: Vec<usize>,
    /// Sensor nodes (1-based), after any override.
    pub sensors: Vec<usize>,
    /// Compromised nodes (1-based).
    pub compromised: Vec<usize>,
    /// Eigenvalues of `L` the engine computed, ascending by real part: all of them on the dense
    /// engine, the slowest few on the sparse one (`engine.computed_modes`).
    pub eigenvalues: Vec<Complex>,
    /// The blocked mode, where it is blocked, and the null-space step.
    pub blocked_mode: BlockedModeReport,
    /// Every blocked mode, `blocked_mode` first: one entry for one mode, several when one state
    /// feedback blocks several (`design.block`; a complex entry stands for its conjugate pair).
    pub blocked_modes: Vec<BlockedModeReport>,
    /// How the blocked modes were chosen by `--block-count` (null when they were given).
    pub mode_selection: Option<ModeSelectionReport>,
    /// Output feedback `u = -F1 y_O` (Algorithm 1); `null` when not asked for.
    pub output_feedback: Option<OutputFeedbackReport>,
    /// State feedback `u = -F2 x`; `null` when not asked for.
    pub state_feedback: Option<StateFeedbackReport>,
    /// The Luenberger observer for `u = -F2 xhat`; `null` when not asked for.
    pub observer: Option<ObserverReport>,
    /// Distributed observers (Theorem 3); `null` when not asked for.
    pub distributed: Option<DistributedReport>,
    /// Independent checks of each designed gain.
    pub verification: Verifications,
    /// Things the user should know that did not stop the design (a snapped `lambda_p`, ...).
    pub warnings: Vec<String>,
    /// Engine-only facts: which engine and solver ran, and what it computed.
    pub engine: EngineReport,
    /// Why the command failed although a report exists (every approach failed); `null` on success.
    pub error: Option<ErrorReport>,
}

/// A failure, as `--json` prints it (`{"error": {...}}` alone when there is no report).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ErrorReport {
    /// `bad_input`, `infeasible`, `too_costly` or `failed`.
    pub kind: String,
    /// What is wrong, in the user's terms.
    pub message: String,
    /// What to do about it, when there is something to say.
    pub hint: Option<String>,
}

impl DesignReport {
    /// Whether the approach asked for produced a verified design: state or output feedback for
    /// `all`, `state` and `output`; the observer-based design and `F2` for `observer` and
    /// `distributed`.
    pub fn any_designed(&self) -> bool {
        let ok = |s: Option<Status>| s == Some(Status::Ok);
        let state = ok(self.state_feedback.as_ref().map(|s| s.status));
        let output = ok(self.output_feedback.as_ref().map(|s| s.status));
        match self.approach {
            Approach::Observer => state && ok(self.observer.as_ref().map(|s| s.status)),
            Approach::Distributed => state && ok(self.distributed.as_ref().map(|s| s.status)),
            _ => state || output,
        }
    }

    /// Why each approach failed, in one line.
    pub fn failure_reasons(&self) -> String {
        let mut reasons = Vec::new();
        let mut add = |what: &str, status: Option<Status>, reason: Option<&String>| {
            if let (Some(s), Some(r)) = (status, reason)
                && s != Status::Ok
            {
                reasons.push(format!("{what}: {r}"));
            }
        };
        if let Some(s) = &self.state_feedback {
            add("state feedback", Some(s.status), s.reason.as_ref());
        }
        if let Some(s) = &self.output_feedback {
            add("output feedback", Some(s.status), s.reason.as_ref());
        }
        if let Some(s) = &self.observer {
            add("observer", Some(s.status), s.reason.as_ref());
        }
        if let Some(s) = &self.distributed {
            add("distributed observers", Some(s.status), s.reason.as_ref());
        }
        reasons.join("; ")
    }
}

impl StateFeedbackReport {
    /// A section that produced no gain.
    pub fn failed(status: Status, reason: String) -> Self {
        Self {
            status,
            reason: Some(reason),
            f2: None,
            v_hat: None,
            closed_loop_eigenvalues: None,
            formula: None,
            rank: None,
            factors: None,
            gain_norm: None,
            coupling_condition: None,
            robustness: None,
        }
    }
}

impl OutputFeedbackReport {
    /// A section that produced no gain.
    pub fn failed(status: Status, reason: String) -> Self {
        Self {
            status,
            reason: Some(reason),
            kind: None,
            lambda_d: None,
            f1: None,
            v_hat: None,
            closed_loop_eigenvalues: None,
            condition_co_vh: None,
            lambda_d_choice: None,
            stable: None,
            robustness: None,
        }
    }
}

impl ObserverReport {
    /// A section that produced no gain.
    pub fn failed(status: Status, reason: String) -> Self {
        Self {
            status,
            reason: Some(reason),
            k: None,
            poles: None,
            achieved_poles: None,
            method: None,
            max_rel_error: None,
            eigenvector_condition: None,
            gain_norm: None,
            warnings: Vec::new(),
            separation_max_rel_error: None,
        }
    }
}

impl DistributedReport {
    /// A section that produced no gain.
    pub fn failed(status: Status, reason: String) -> Self {
        Self {
            status,
            reason: Some(reason),
            observers: Vec::new(),
            max_gain_norm: None,
            separation_max_rel_error: None,
        }
    }
}

/// Above the tolerance, or not a number (a NaN certificate proves nothing).
fn exceeds(value: f64, tolerance: f64) -> bool {
    value.is_nan() || value > tolerance
}

impl VerificationReport {
    /// The first certificate above [`VerificationReport::tolerance`], with its value; `None`
    /// when the design is proven. Both engines judge their designs by this one function.
    pub fn failure(&self) -> Option<(&'static str, f64)> {
        let tol = self.tolerance;
        let checks = [
            ("eigen-residual of a kept pair", self.max_kept_residual),
            (
                "residual of the blocked pair, ||L_cl vhat - lambda_p vhat||",
                self.blocked_residual,
            ),
            (
                "||C_A vhat||, what the adversary sees of the mode",
                self.adversary_residual,
            ),
            ("PBH certificate at lambda_p", self.pbh_certificate),
        ];
        if let Some(&(name, value)) = checks.iter().find(|(_, v)| exceeds(*v, tol)) {
            return Some((name, value));
        }
        if let Some(m) = self.pbh_blocked
            && exceeds(m, tol)
        {
            return Some(("PBH margin at lambda_p (relative sigma_min)", m));
        }
        match self.blocked_multiplicity {
            Some(k) if k > 1 => Some((
                "copies of lambda_p in the closed-loop spectrum (a moved eigenvalue landed on it; its \
                 eigenvector may still be seen)",
                k as f64,
            )),
            _ => None,
        }
    }
}

/// The blocked mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockedModeReport {
    /// `lambda_p`, an eigenvalue of `L` (the mode is `-lambda_p`).
    pub lambda_p: Complex,
    /// Its 1-based position in the ascending spectrum.
    pub index: usize,
    /// Distance from `lambda_p` to the nearest other eigenvalue the engine computed.
    pub gap: f64,
    /// Where `vhat` vanishes (1-based).
    pub blocking_set: Vec<usize>,
    /// `compromised` or `cutset`.
    pub blocking: String,
    /// Why this blocking set.
    pub reason: String,
    /// `dim null(N4)`: how many directions `h` were possible.
    pub freedom: usize,
    /// The rule that chose `h` (`closest_to_v_p`, `least_gain` or `least_leak`; `--direction`).
    pub direction: String,
    /// `||F2||_F` of blocking this mode alone under each rule, when `freedom > 1` (else null).
    pub gain_by_direction: Option<DirectionGains>,
    /// With `--direction least-leak`: the worst-case leak of the state feedback under each rule
    /// and the search's; else null.
    #[serde(default)]
    pub leak_by_direction: Option<DirectionLeaks>,
    /// How the null-space basis was computed (`bordered` or `svd`).
    pub null_space_method: String,
    /// `||(L - lambda_p I) vhat + B g|| / (scale ||vhat||)`.
    pub null_space_residual: f64,
    /// `max |vhat_k|` over the blocking set.
    pub blocking_residual: f64,
    /// `g = N2 h` (q entries).
    pub g: Vec<Complex>,
    /// The open-loop eigenvector `v_p` (unit norm), what the adversary saw before; up to the
    /// size limit of `F2`. Its phase is fixed: the first entry of largest modulus is real and
    /// positive, on both engines.
    pub v_p: Option<Vec<Complex>>,
    /// The minimum vertex cutset, when blocking there.
    pub cutset: Option<CutsetReport>,
    /// `vhat`, the closed-loop eigenvector the adversary cannot see (zero on the blocking set);
    /// up to the size limit of `F2`.
    pub v_hat: Option<Vec<Complex>>,
}

/// The least-gain choice of the blocked modes (`--block-count K --block-among M`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeSelectionReport {
    /// How many modes were to be blocked.
    pub count: usize,
    /// The candidates: the slowest simple nonzero modes (1-based indices; a pair once).
    pub candidates: Vec<usize>,
    /// Candidates that cannot be blocked alone, with why (left out of the search).
    pub excluded: Vec<ExcludedMode>,
    /// `exact` (every set) or `greedy` (one mode at a time).
    pub method: String,
    /// How many sets were evaluated.
    pub sets_evaluated: usize,
    /// The best sets, least joint gain first; the first is the one designed.
    pub ranked: Vec<RankedSet>,
}

/// A candidate mode left out of the search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExcludedMode {
    /// 1-based index.
    pub index: usize,
    /// Why it cannot be blocked.
    pub reason: String,
}

/// One set of modes and the gain of blocking them together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RankedSet {
    /// 1-based mode indices.
    pub modes: Vec<usize>,
    /// `||F2||_F` of the one gain blocking them all.
    pub gain: f64,
    /// Condition number of `W^T Vhat`.
    pub coupling_condition: f64,
}

/// `||F2||_F` of the one-mode state feedback under each rule for `h`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectionGains {
    /// With `vhat` closest to the open-loop `v_p`.
    pub closest_to_v_p: f64,
    /// With the least-gain `h`.
    pub least_gain: f64,
}

/// The worst-case leak ([`RobustnessReport::worst_case_leak`]) of the one-mode state feedback
/// under each rule for `h`, and the least-leak search's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectionLeaks {
    /// With `vhat` closest to the open-loop `v_p`.
    pub closest_to_v_p: f64,
    /// With the least-gain `h`.
    pub least_gain: f64,
    /// With the chosen (least-leak) `h`: at most both of the above.
    pub least_leak: f64,
    /// `||F2||_F` with the chosen `h`.
    pub gain: f64,
    /// Leak Jacobians the search computed.
    pub evaluations: usize,
}

/// A minimum vertex cutset and the two sides it separates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CutsetReport {
    /// The cut nodes.
    pub cut: Vec<usize>,
    /// The actuators' side.
    pub v1: Vec<usize>,
    /// The compromised nodes' side.
    pub v2: Vec<usize>,
    /// Distance from `lambda_p` to the spectrum of `L[V_2, V_2]` (the cutset condition).
    pub distance_to_spectrum_of_l_v2: f64,
}

/// State feedback.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateFeedbackReport {
    /// How it ended.
    pub status: Status,
    /// Why not, unless `ok`.
    pub reason: Option<String>,
    /// `F2` (actuators x nodes), up to [`crate::pipeline::FULL_MATRIX_LIMIT`] nodes or with `full`.
    #[serde(rename = "F2")]
    pub f2: Option<Rows>,
    /// `vhat`, the closed-loop eigenvector of `lambda_p` (unit norm, zero on the blocking set);
    /// up to the same size limit as `F2`.
    pub v_hat: Option<Vec<Complex>>,
    /// Eigenvalues of `L + B F2`, where computed (dense, up to the verification's size limit).
    pub closed_loop_eigenvalues: Option<Vec<Complex>>,
    /// `low_rank` or `full`.
    pub formula: Option<String>,
    /// Rank of `F2`.
    pub rank: Option<usize>,
    /// `F2 = left * right`, always given when designed.
    pub factors: Option<Factors>,
    /// `||F2||_F`.
    pub gain_norm: Option<f64>,
    /// Several modes: the 2-norm condition number of the coupling matrix `W^T Vhat` of
    /// `F2 = G (W^T Vhat)^{-1} W^T` (`||F2||` grows with it); `null` for one mode.
    pub coupling_condition: Option<f64>,
    /// With `--robustness`: how fast the blocking leaks under edge-weight error; else `null`.
    #[serde(default)]
    pub robustness: Option<RobustnessReport>,
}

/// How fast the blocking leaks when the true edge weights differ from the model's, the
/// designed controller fixed (first order; `obsblock_assign::Leak`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustnessReport {
    /// The blocked mode (1-based index).
    pub mode: usize,
    /// Its eigenvalue.
    pub lambda: Complex,
    /// The edges in the scenario's order, `[from, to]` (1-based): the columns of
    /// `leak_jacobian`; up to the full-matrix size limit or with `--full`.
    pub edges: Option<Vec<[usize; 2]>>,
    /// `J[s][e] = d (C_A v)_s / d w_e` (`v` the unit closed-loop eigenvector): one row per
    /// compromised node (report order), one column per edge; real numbers for a real mode,
    /// `[re, im]` for a complex one; same size limit as `edges`.
    pub leak_jacobian: Option<LeakJacobian>,
    /// `max_s sum_e w_e |J[s][e]|`: weights off by at most `eps w_e` let the compromised nodes see
    /// at most `eps * worst_case_leak` of the blocked mode's amplitude (first order).
    pub worst_case_leak: f64,
    /// The compromised node (1-based) attaining it.
    pub worst_node: usize,
    /// The most sensitive edges, largest first.
    pub critical_edges: Vec<CriticalEdge>,
    /// Normwise backward error of the adjoint solves (the Jacobian's certificate; at most the
    /// design's certificate tolerance, else the section is not computed and a warning says why).
    #[serde(default)]
    pub solve_residual: f64,
    /// Several blocked modes: the same for each further one (its own `also` empty).
    pub also: Vec<RobustnessReport>,
}

/// The leak Jacobian's entries: real for a real blocked mode, complex for a pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LeakJacobian {
    /// Real entries.
    Real(Rows),
    /// `[re, im]` entries.
    Complex(Vec<Vec<Complex>>),
}

/// An edge whose weight must be known best.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriticalEdge {
    /// Its position in the scenario's edge list (1-based).
    pub edge: usize,
    /// Tail (1-based).
    pub from: usize,
    /// Head (1-based).
    pub to: usize,
    /// Its weight.
    pub weight: f64,
    /// The compromised node (1-based) where its error leaks most.
    pub node: usize,
    /// `w_e |J[node][e]|`: the leak there per unit relative error of this weight alone.
    pub sensitivity: f64,
}

/// A low-rank factorization `F = left * right`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Factors {
    /// Actuators x rank.
    pub left: Rows,
    /// Rank x nodes.
    pub right: Rows,
}

/// Output feedback.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputFeedbackReport {
    /// How it ended.
    pub status: Status,
    /// Why not, unless `ok`.
    pub reason: Option<String>,
    /// For `infeasible`: which condition fails (`no_sensors`, `too_few_sensors`,
    /// `sensors_miss_blocked_eigenvector`, `blocked_eigenvectors_dependent_at_sensors`,
    /// `singular_for_every_choice`, `singular_for_given_lambda_d`).
    pub kind: Option<String>,
    /// The preserved eigenvalues, one per sensor.
    pub lambda_d: Option<Vec<Complex>>,
    /// `F1` (actuators x sensors).
    #[serde(rename = "F1")]
    pub f1: Option<Rows>,
    /// `vhat`, as in `state_feedback`.
    pub v_hat: Option<Vec<Complex>>,
    /// Eigenvalues of `L + B F1 C_O`, where computed.
    pub closed_loop_eigenvalues: Option<Vec<Complex>>,
    /// 2-norm condition number of `C_O V_h` with unit columns.
    pub condition_co_vh: Option<f64>,
    /// How `Lambda_D` was chosen.
    pub lambda_d_choice: Option<String>,
    /// Whether the closed loop is stable (`null` where its spectrum was not computed).
    pub stable: Option<bool>,
    /// With `--robustness`: how fast the blocking leaks under edge-weight error; else `null`.
    #[serde(default)]
    pub robustness: Option<RobustnessReport>,
}

/// The Luenberger observer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverReport {
    /// How it ended.
    pub status: Status,
    /// Why not, unless `ok`.
    pub reason: Option<String>,
    /// `K` (nodes x sensors).
    #[serde(rename = "K")]
    pub k: Option<Rows>,
    /// Requested poles of `-(L + K C_O)`.
    pub poles: Option<Vec<Complex>>,
    /// Achieved poles.
    pub achieved_poles: Option<Vec<Complex>>,
    /// Placement method.
    pub method: Option<String>,
    /// Largest relative pole error.
    pub max_rel_error: Option<f64>,
    /// Condition number of the closed-loop eigenvector matrix.
    pub eigenvector_condition: Option<f64>,
    /// `||K||_F`.
    pub gain_norm: Option<f64>,
    /// Placement warnings.
    pub warnings: Vec<String>,
    /// Largest relative error of the spectrum of `[x; e]` against the union of both spectra.
    pub separation_max_rel_error: Option<f64>,
}

/// Distributed observers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistributedReport {
    /// How it ended.
    pub status: Status,
    /// Why not, unless `ok`.
    pub reason: Option<String>,
    /// One observer per actuation node.
    pub observers: Vec<LocalObserverReport>,
    /// Largest `||K_i||_F`.
    pub max_gain_norm: Option<f64>,
    /// Separation check of `[x; e_1; ...; e_q]`; `null` when that system has more than
    /// [`obsblock_observer::SEPARATION_CHECK_LIMIT`] states (`n (q + 1)`; its dense spectrum would
    /// cost hours).
    pub separation_max_rel_error: Option<f64>,
}

/// One local observer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalObserverReport {
    /// The actuation node it serves (1-based).
    pub node: usize,
    /// The nodes it reads (1-based).
    pub sensors: Vec<usize>,
    /// `K_i` (nodes x its sensors).
    #[serde(rename = "K")]
    pub k: Rows,
    /// Requested poles.
    pub poles: Vec<Complex>,
    /// Achieved poles.
    pub achieved_poles: Vec<Complex>,
    /// Largest relative pole error.
    pub max_rel_error: f64,
    /// `||K_i||_F`.
    pub gain_norm: f64,
    /// PBH observability margin of `(C_Oi, -L)`.
    pub observability_margin: f64,
    /// Its row of `F2`.
    pub feedback: Vec<f64>,
    /// Placement warnings.
    pub warnings: Vec<String>,
}

/// The verifications of the designed gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Verifications {
    /// Of `F2`.
    pub state_feedback: Option<VerificationReport>,
    /// Of `F1`.
    pub output_feedback: Option<VerificationReport>,
    /// Of `F2` at every blocked mode when one gain blocks several (`blocked_modes` order; the
    /// first is `state_feedback`); empty for one mode.
    pub state_feedback_per_mode: Vec<VerificationReport>,
    /// Of `F1` at every blocked mode when one gain blocks several (`blocked_modes` order; the
    /// first is `output_feedback`); empty for one mode.
    #[serde(default)]
    pub output_feedback_per_mode: Vec<VerificationReport>,
}

/// Independent checks of one closed loop, recomputed from the gain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerificationReport {
    /// Whether every certificate is within `tolerance` (a design whose certificate fails is
    /// never reported as `ok`).
    pub passed: bool,
    /// The one threshold every residual and margin below is judged by (relative).
    pub tolerance: f64,
    /// Largest relative eigen-residual of the kept pairs.
    pub max_kept_residual: f64,
    /// Largest distance of a kept eigenvalue to the closed-loop spectrum, where computed.
    pub max_eigenvalue_error: Option<f64>,
    /// Each kept eigenpair.
    pub kept: Vec<KeptReport>,
    /// `||L_cl vhat - lambda_p vhat|| / (scale ||vhat||)`.
    pub blocked_residual: f64,
    /// `||C_A vhat|| / ||vhat||`: what the adversary sees of the mode now.
    pub adversary_residual: f64,
    /// `||C_A v_p|| / ||v_p||`: what the adversary saw before.
    pub open_loop_adversary_margin: f64,
    /// `||[lambda_p I - A_cl; C_A] vhat||` relative: the PBH certificate.
    pub pbh_certificate: f64,
    /// Smallest relative singular value of `[lambda_p I - A_cl; C_A]`, where computed.
    pub pbh_blocked: Option<f64>,
    /// The smallest PBH margin over the other closed-loop modes, where computed.
    pub pbh_other_modes_min: Option<ModeMargin>,
    /// How many closed-loop eigenvalues equal `lambda_p` (1 for a proper design; more means
    /// the adversary sees the mode through another eigenvector), where computed.
    pub blocked_multiplicity: Option<usize>,
    /// Whether no mode grows (`null` where the spectrum was not computed).
    pub stable: Option<bool>,
    /// `stable`, `marginal` (the consensus mode at 0) or `unstable`, where computed.
    pub stability: Option<String>,
    /// Largest real part of the closed-loop modes `-eig(L_cl)`, where computed.
    pub max_mode_real_part: Option<f64>,
    /// Frobenius norm of the gain.
    pub gain_norm: f64,
}

/// A kept eigenpair's residual.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeptReport {
    /// The eigenvalue.
    pub lambda: Complex,
    /// Its relative eigen-residual in the closed loop.
    pub residual: f64,
    /// Distance to the closed-loop spectrum, where computed.
    pub eigenvalue_error: Option<f64>,
}

/// A PBH margin at a mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeMargin {
    /// The relative margin.
    pub margin: f64,
    /// The mode's eigenvalue.
    pub lambda: Complex,
}

/// What the engine did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineReport {
    /// `dense` or `sparse`.
    pub name: String,
    /// Why this engine (the `auto` rule, or `asked for`).
    pub chosen_because: String,
    /// The solver that ran.
    pub solver: String,
    /// How many eigenpairs were computed.
    pub computed_modes: usize,
    /// Relative residual of each computed mode (sparse engine).
    pub mode_residuals: Option<Vec<f64>>,
    /// How many computed modes are accurate to the full tolerance (sparse engine).
    pub accurate_modes: Option<usize>,
    /// Iteration counts (sparse engine).
    pub work: Option<Work>,
}

/// Iterations spent by the sparse engine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Work {
    /// Operator applications of the eigensolver.
    pub eigen: usize,
    /// Krylov iterations of the bordered solves: conjugate gradients (symmetric `L`) or GMRES
    /// (directed `L` by products, the eigenpair's Newton refinement included); 0 with the LU.
    pub cg_iterations: usize,
}
