//! [`check`]: what a scenario allows before designing anything, as a [`CheckReport`] (the
//! `obsblock check --json` output): the spectrum and its gaps, controllability of `(-L, B)` and
//! observability of `(C_O, -L)` and `(C_A, -L)` by PBH tests with margins, the actuators needed at
//! the compromised nodes, and the minimum vertex cutset.
//!
//! The dense engine (this file) covers the whole spectrum; the sparse engine
//! ([`super::check_sparse`]) the slowest modes only, at any size the sparse design reaches. The
//! report says which ([`CheckEngine`]).

use obsblock_assign::{DesignParams, Modes, Plant, Spectrum, actuators_needed, feasibility_map};
use obsblock_graph::{Scenario, minimum_vertex_cutset};
use obsblock_linalg::Backend;
use obsblock_observer::pbh::{
    DEFAULT_PBH_THRESHOLD, PbhReport, SVD_PBH_LIMIT, controllability_margins, modal_margins,
    observability_margins,
};
use serde::{Deserialize, Serialize};

use super::convert::{complex, complex_vec, nodes};
use super::{BackendChoice, Complex, Engine, PipelineError};

/// What `obsblock check` reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckReport {
    /// The scenario's name, or the argument it was loaded from.
    pub scenario: String,
    /// The backend.
    pub backend: String,
    /// Number of nodes.
    pub nodes: usize,
    /// Eigenvalues of `L`, ascending by real part: all of them on the dense engine, the
    /// slowest ones on the sparse engine ([`CheckEngine::whole_spectrum`]).
    pub eigenvalues: Vec<Complex>,
    /// The smallest distance between two eigenvalues (sparse engine: from one of the computed
    /// modes to the nearest other computed one, the window extended by one mode).
    pub smallest_gap: f64,
    /// `max(||L||_1, ||L||_inf)`, the unit of the relative tolerances.
    pub scale: f64,
    /// How many gaps are below `1e-8 * scale` (eigenvalues that count as repeated; sparse
    /// engine: among the computed modes).
    #[serde(rename = "gaps_below_1e-8_scale")]
    pub gaps_below_tolerance: usize,
    /// Actuators (1-based).
    pub actuators: Vec<usize>,
    /// Sensors (1-based).
    pub sensors: Vec<usize>,
    /// Compromised nodes (1-based).
    pub compromised: Vec<usize>,
    /// Actuators needed to block at the compromised nodes (Theorem 1; one more for a complex mode).
    pub actuators_needed_at_compromised: usize,
    /// The minimum vertex cutset between actuators and compromised nodes.
    pub cutset: CutsetCheck,
    /// PBH controllability of `(-L, B)`.
    pub controllability_actuators: PbhCheck,
    /// PBH observability of `(C_O, -L)`; `null` without sensors.
    pub observability_sensors: Option<PbhCheck>,
    /// PBH observability of `(C_A, -L)`: what the adversary can see without a controller.
    pub observability_compromised: PbhCheck,
    /// The feasibility map: for each mode (every one up to [`FEASIBILITY_ALL_LIMIT`] nodes,
    /// else the [`CheckOptions::modes`] slowest; one entry per conjugate pair), what blocking it
    /// alone would take. Dense engine only (empty on the sparse one).
    pub feasibility: Vec<ModeFeasibilityReport>,
    /// Which engine ran and how much of the spectrum the report covers (empty in a report
    /// saved before the sparse check, which had only the dense engine).
    #[serde(default)]
    pub engine: CheckEngine,
}

/// Which engine computed a check. On the sparse engine `eigenvalues`, `smallest_gap`,
/// `gaps_below_1e-8_scale` and the three PBH tests cover the `modes_computed` slowest modes
/// only (a mode above them may be closer to another or less visible), and the PBH margins are
/// always modal (the dense engine uses one SVD per mode up to
/// [`obsblock_observer::pbh::SVD_PBH_LIMIT`] nodes, a different measure of the same property);
/// the window never ends inside a cluster of equal eigenvalues or a conjugate pair. The
/// cutset is the same on both engines; so are the actuator counts, except that on a directed
/// network whose computed modes are all real the sparse engine still counts the extra actuator
/// a complex mode above them would need. A Krylov method started from one vector sees one copy
/// of a repeated eigenvalue: the sparse engine refuses networks whose eigenvalue 0 may be
/// repeated, but a repeated eigenvalue from a symmetry (a ring's pairs) can go unseen there.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckEngine {
    /// `dense` or `sparse`.
    pub name: String,
    /// Why this engine (`asked for`, or the automatic rule and the numbers it compared).
    pub chosen_because: String,
    /// `dense eigendecomposition`, `thick-restart Lanczos`, `shift-invert Arnoldi` or
    /// `thick-restart Arnoldi by products` (a directed network beyond the LU limits).
    pub solver: String,
    /// Whether `eigenvalues` is the whole spectrum (dense) or only its slowest part (sparse).
    pub whole_spectrum: bool,
    /// How many eigenvalues were computed (`n` on the dense engine).
    pub modes_computed: usize,
    /// How many of them (the first) are proven to be the slowest of the whole spectrum, so
    /// that their indices are the dense engine's: all for a symmetric `L` or on the dense
    /// engine; on a directed network those below the bound of
    /// [`obsblock_sparse::SparseModes::ordered_below`] (shift-invert), or the consensus mode
    /// alone (Arnoldi by products: nothing bounds what a Krylov space of `L` may have missed).
    pub proven_slowest: usize,
    /// Largest eigen-residual `||L v - lambda v|| / scale` of the computed modes (sparse;
    /// `null` on the dense engine, whose backward error is that of the full decomposition).
    pub max_mode_residual: Option<f64>,
    /// Products with `L` (Lanczos) or LU solves (Arnoldi) spent (sparse; `null` on dense).
    pub work: Option<usize>,
}

/// What blocking one mode would take (one row of the feasibility map).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeFeasibilityReport {
    /// 1-based index in the ascending spectrum.
    pub index: usize,
    /// The eigenvalue.
    pub lambda: Complex,
    /// Distance to the nearest other eigenvalue.
    pub gap: f64,
    /// `||C_A v|| / ||v||`: how much of the mode the adversary sees today (0: already hidden).
    pub visibility: f64,
    /// `||F2||_F` of blocking it alone at the compromised nodes; `null` when impossible.
    pub gain_at_compromised: Option<f64>,
    /// Why it cannot be blocked at the compromised nodes (`null` when it can).
    pub compromised_reason: Option<String>,
    /// `||F2||_F` of blocking it alone at a minimum vertex cutset; `null` when impossible.
    pub gain_at_cutset: Option<f64>,
    /// Why it cannot be blocked at a cutset (`null` when it can).
    pub cutset_reason: Option<String>,
    /// Whether output feedback with the scenario's sensors passes the conditions no `Lambda_D`
    /// repairs (sensor count, Corollary 2); a `Lambda_D` must still be found.
    pub output_feedback_possible: bool,
    /// Why output feedback cannot block it (`null` when it may).
    pub output_feedback_reason: Option<String>,
}

/// Up to this many nodes the feasibility map covers every mode by default; above, only the
/// number of slowest modes asked for ([`CheckOptions::modes`]), since each costs two `n^3` solves.
pub const FEASIBILITY_ALL_LIMIT: usize = 200;

/// The cutset, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CutsetCheck {
    /// Whether a vertex cutset exists.
    pub exists: bool,
    /// The cut (1-based).
    pub cut: Option<Vec<usize>>,
    /// The actuators' side.
    pub v1: Option<Vec<usize>>,
    /// The compromised nodes' side.
    pub v2: Option<Vec<usize>>,
    /// Actuators needed to block there.
    pub actuators_needed: Option<usize>,
    /// Why there is none.
    pub reason: Option<String>,
}

/// One PBH test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PbhCheck {
    /// Every mode's margin is at least `threshold`.
    pub passed: bool,
    /// The eigenvalue of `L` whose mode has the smallest margin.
    pub worst_mode_lambda: Complex,
    /// That margin (relative).
    pub margin: f64,
    /// The threshold.
    pub threshold: f64,
    /// `svd` (one SVD per mode) or `modal` (eigenvector norms).
    pub method: String,
}

impl PbhCheck {
    /// The report of one PBH test (of `A = -L`; `worst_mode_lambda` is of `L`), or its failure
    /// in the user's terms (both engines).
    pub(super) fn of(
        report: Result<PbhReport, obsblock_observer::PlaceError>,
    ) -> Result<Self, PipelineError> {
        let report = report.map_err(|e| PipelineError::bad_input(e.to_string()))?;
        Ok(Self {
            passed: report.passed,
            worst_mode_lambda: complex(-report.worst.mode),
            margin: report.worst.margin,
            threshold: report.threshold,
            method: report.method.name().into(),
        })
    }
}

/// What a check can be asked; `Default` is what `obsblock check SCENARIO` does.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOptions {
    /// Which backend runs the eigendecomposition.
    pub backend: BackendChoice,
    /// Refuse a check estimated to cost more than this many operations
    /// ([`super::DENSE_FLOP_LIMIT`]).
    pub dense_flop_limit: f64,
    /// How many of the slowest eigenvalues the feasibility map covers (a conjugate pair in one
    /// row); `None`: every mode up to [`FEASIBILITY_ALL_LIMIT`] nodes, none above. Dense engine.
    pub modes: Option<usize>,
    /// Which engine: dense (the whole spectrum), sparse (the [`CheckOptions::slowest`] slowest
    /// modes), or auto: dense while its estimated cost is within `dense_flop_limit` (and
    /// always when a feasibility map is asked for), else sparse.
    pub engine: Engine,
    /// How many of the slowest modes the sparse engine computes (at least 1; at most `n`).
    pub slowest: usize,
    /// Sparse engine, directed networks: shift-invert Arnoldi on a sparse LU while one
    /// factorization is estimated within this many operations
    /// ([`obsblock_sparse::LU_FLOP_LIMIT`]) and within the work of
    /// [`obsblock_sparse::SHIFT_INVERT_PRODUCTS`] Arnoldi steps by products; Arnoldi by
    /// products with `L` beyond (0: always).
    pub lu_flop_limit: f64,
    /// Sparse engine: products, factorizations, or the automatic rule.
    pub solver: super::SparseSolver,
}

/// The default [`CheckOptions::slowest`].
pub const SPARSE_CHECK_MODES: usize = 10;

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            backend: BackendChoice::Faer,
            dense_flop_limit: super::DENSE_FLOP_LIMIT,
            modes: None,
            engine: Engine::Auto,
            slowest: SPARSE_CHECK_MODES,
            lu_flop_limit: obsblock_sparse::LU_FLOP_LIMIT,
            solver: super::SparseSolver::Auto,
        }
    }
}

/// Check `scenario` on `backend` with the default budget ([`check_with`]).
pub fn check(
    scenario: &Scenario,
    backend: BackendChoice,
    label: &str,
) -> Result<CheckReport, PipelineError> {
    let options = CheckOptions {
        backend,
        ..CheckOptions::default()
    };
    check_with(scenario, &options, label)
}

/// Check `scenario` on the engine `options.engine` chooses. The dense engine takes up to
/// `obsblock_sparse::DENSE_LIMIT` nodes and is refused before anything runs when its estimated
/// cost is above `options.dense_flop_limit`; the sparse engine computes the
/// `options.slowest` slowest modes. The report names the scenario by its `name`, else by `label`
/// (the argument it was loaded from), as [`design`](super::design) does.
pub fn check_with(
    scenario: &Scenario,
    options: &CheckOptions,
    label: &str,
) -> Result<CheckReport, PipelineError> {
    super::cost::validate_limit(options.dense_flop_limit)?;
    if options.slowest == 0 {
        return Err(PipelineError::bad_input(
            "the sparse check needs at least one mode (--slowest 1 or more)",
        ));
    }
    let n = scenario.network().node_count();
    let modes = match options.modes {
        Some(k) => k.min(n),
        None if n <= FEASIBILITY_ALL_LIMIT => n,
        None => 0,
    };
    let (engine, because) =
        super::rules::check_engine(options, n, scenario.network().is_directed(), modes)?;
    let mut report = match (engine, options.backend) {
        (Engine::Sparse, BackendChoice::Nalgebra) => {
            super::check_sparse::run(&obsblock_linalg::Nalgebra, scenario, label, options)
        }
        (Engine::Sparse, BackendChoice::Faer) => {
            super::check_sparse::run(&obsblock_linalg::Faer, scenario, label, options)
        }
        (_, BackendChoice::Nalgebra) => {
            check_on(&obsblock_linalg::Nalgebra, scenario, label, modes)
        }
        (_, BackendChoice::Faer) => check_on(&obsblock_linalg::Faer, scenario, label, modes),
    }?;
    report.engine.chosen_because = because;
    Ok(report)
}

/// The minimum vertex cutset between the actuators and the compromised nodes, or why there is
/// none.
fn cutset_check(
    scenario: &Scenario,
    actuators: &[usize],
    compromised: &[usize],
    complex_modes: bool,
) -> CutsetCheck {
    match minimum_vertex_cutset(scenario.network(), actuators, compromised) {
        Ok(c) => CutsetCheck {
            exists: true,
            actuators_needed: Some(actuators_needed(c.size(), complex_modes)),
            cut: Some(nodes(&c.cut)),
            v1: Some(nodes(&c.actuator_side)),
            v2: Some(nodes(&c.compromised_side)),
            reason: None,
        },
        Err(e) => CutsetCheck {
            exists: false,
            cut: None,
            v1: None,
            v2: None,
            actuators_needed: None,
            reason: Some(e.to_string()),
        },
    }
}

fn check_on<B: Backend>(
    backend: &B,
    scenario: &Scenario,
    label: &str,
    feasibility_modes: usize,
) -> Result<CheckReport, PipelineError> {
    let plant = crate::plant_of(scenario)?;
    let spectrum = Spectrum::compute(backend, &plant)?;
    let n = plant.node_count();
    let threshold = DEFAULT_PBH_THRESHOLD;
    let a = -plant.laplacian();
    let modes: Vec<_> = spectrum.values.iter().map(|z| -z).collect();
    // The SVD test below the limit; above, the eigenvectors already computed (left ones for
    // controllability, right ones for observability) give the modal test at O(n^2) more.
    let control = |b: &nalgebra::DMatrix<f64>| -> Result<PbhReport, _> {
        if n <= SVD_PBH_LIMIT {
            controllability_margins(backend, &a, b)
        } else {
            modal_margins(backend, &modes, &spectrum.left, &b.transpose(), threshold)
        }
    };
    let observe = |c: &nalgebra::DMatrix<f64>| -> Result<PbhReport, _> {
        if n <= SVD_PBH_LIMIT {
            observability_margins(backend, &a, c)
        } else {
            modal_margins(backend, &modes, &spectrum.right, c, threshold)
        }
    };
    let actuators = PbhCheck::of(control(&plant.input_matrix()))?;
    let sensors = match plant.sensors().is_empty() {
        true => None,
        false => Some(PbhCheck::of(observe(&plant.sensor_matrix()))?),
    };
    let adversary = PbhCheck::of(observe(&plant.adversary_matrix()))?;
    let gaps: Vec<f64> = (0..spectrum.len()).map(|i| spectrum.gap(i)).collect();
    let complex_modes = spectrum.values.iter().any(|z| z.im != 0.0);
    let found = Findings {
        values: &spectrum.values,
        gaps: &gaps,
        scale: plant.scale(),
        complex_modes,
        controllability: actuators,
        observability_sensors: sensors,
        observability_compromised: adversary,
    };
    let feasibility = feasibility(backend, &plant, &spectrum, feasibility_modes)?;
    let engine = CheckEngine {
        name: "dense".into(),
        chosen_because: String::new(),
        solver: "dense eigendecomposition".into(),
        whole_spectrum: true,
        modes_computed: n,
        proven_slowest: n,
        max_mode_residual: None,
        work: None,
    };
    Ok(found.report(scenario, label, B::NAME, feasibility, engine))
}

/// What an engine found, from the modes it computed (the whole spectrum or its slowest part).
pub(super) struct Findings<'a> {
    /// The computed eigenvalues of `L`, sorted like the dense spectrum.
    pub values: &'a [obsblock_linalg::C64],
    /// Each one's distance to the nearest other computed one.
    pub gaps: &'a [f64],
    /// `max(||L||_1, ||L||_inf)`.
    pub scale: f64,
    /// Whether a mode is (or, above a directed window, may be) complex.
    pub complex_modes: bool,
    /// PBH controllability at the actuators.
    pub controllability: PbhCheck,
    /// PBH observability at the sensors (`None` without sensors).
    pub observability_sensors: Option<PbhCheck>,
    /// PBH observability at the compromised nodes.
    pub observability_compromised: PbhCheck,
}

impl Findings<'_> {
    /// The report both engines give: these findings, the scenario's roles, the cutset.
    pub(super) fn report(
        self,
        scenario: &Scenario,
        label: &str,
        backend: &str,
        feasibility: Vec<ModeFeasibilityReport>,
        engine: CheckEngine,
    ) -> CheckReport {
        let roles = scenario.roles();
        let scale = self.scale;
        CheckReport {
            scenario: scenario.name().unwrap_or(label).into(),
            backend: backend.into(),
            nodes: scenario.network().node_count(),
            eigenvalues: complex_vec(self.values.iter()),
            smallest_gap: self.gaps.iter().copied().fold(f64::INFINITY, f64::min),
            scale,
            gaps_below_tolerance: self.gaps.iter().filter(|&&g| g < 1e-8 * scale).count(),
            actuators: nodes(roles.actuators()),
            sensors: nodes(roles.sensors()),
            compromised: nodes(roles.compromised()),
            actuators_needed_at_compromised: actuators_needed(
                roles.compromised().len(),
                self.complex_modes,
            ),
            cutset: cutset_check(
                scenario,
                roles.actuators(),
                roles.compromised(),
                self.complex_modes,
            ),
            controllability_actuators: self.controllability,
            observability_sensors: self.observability_sensors,
            observability_compromised: self.observability_compromised,
            feasibility,
            engine,
        }
    }
}

/// The feasibility map of the `count` slowest modes (one entry per conjugate pair), by the
/// dense engine's default rules.
fn feasibility<B: Backend>(
    backend: &B,
    plant: &Plant,
    spectrum: &Spectrum,
    count: usize,
) -> Result<Vec<ModeFeasibilityReport>, PipelineError> {
    let modes: Vec<usize> = (0..count.min(spectrum.len()))
        .filter(|&i| spectrum.values[i].im >= 0.0)
        .collect();
    let reason =
        |r: &Result<f64, obsblock_assign::DesignError>| r.as_ref().err().map(|e| e.to_string());
    Ok(
        feasibility_map(backend, plant, spectrum, &modes, &DesignParams::default())?
            .into_iter()
            .map(|f| ModeFeasibilityReport {
                index: f.index + 1,
                lambda: complex(f.lambda),
                gap: f.gap,
                visibility: f.visibility,
                gain_at_compromised: f.at_compromised.as_ref().ok().copied(),
                compromised_reason: reason(&f.at_compromised),
                gain_at_cutset: f.at_cutset.as_ref().ok().copied(),
                cutset_reason: reason(&f.at_cutset),
                output_feedback_possible: f.output_feedback.is_none(),
                output_feedback_reason: f.output_feedback,
            })
            .collect(),
    )
}
