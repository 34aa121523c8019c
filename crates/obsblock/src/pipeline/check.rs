//! [`check`]: what a scenario allows before designing anything, as a [`CheckReport`] (the
//! `obsblock check --json` output): the spectrum and its gaps, controllability of `(-L, B)` and
//! observability of `(C_O, -L)` and `(C_A, -L)` by PBH tests with margins, the actuators needed at
//! the compromised nodes, and the minimum vertex cutset.

use obsblock_assign::{Modes, Spectrum, actuators_needed};
use obsblock_graph::{Scenario, minimum_vertex_cutset};
use obsblock_linalg::Backend;
use obsblock_observer::pbh::{
    DEFAULT_PBH_THRESHOLD, PbhReport, controllability_margins, modal_margins, observability_margins,
};
use serde::{Deserialize, Serialize};

use super::convert::{complex, complex_vec, nodes};
use super::{BackendChoice, Complex, PipelineError};

/// Above this size the PBH margins come from the eigenvectors (one eigendecomposition) instead
/// of one SVD per mode (`O(n^4)`); both are exact PBH tests at simple eigenvalues.
pub const SVD_PBH_LIMIT: usize = 200;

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
    /// Eigenvalues of `L`, ascending by real part.
    pub eigenvalues: Vec<Complex>,
    /// The smallest distance between two eigenvalues.
    pub smallest_gap: f64,
    /// `max(||L||_1, ||L||_inf)`, the unit of the relative tolerances.
    pub scale: f64,
    /// How many gaps are below `1e-8 * scale` (eigenvalues that count as repeated).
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
}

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
    fn of(report: &PbhReport, method: &str) -> Self {
        Self {
            passed: report.passed,
            worst_mode_lambda: complex(-report.worst.mode),
            margin: report.worst.margin,
            threshold: report.threshold,
            method: method.into(),
        }
    }
}

/// Check `scenario` on `backend` (dense: up to `obsblock_sparse::DENSE_LIMIT` nodes). The report
/// names the scenario by its `name`, else by `label` (the argument it was loaded from), as
/// [`design`](super::design) does.
pub fn check(
    scenario: &Scenario,
    backend: BackendChoice,
    label: &str,
) -> Result<CheckReport, PipelineError> {
    match backend {
        BackendChoice::Nalgebra => check_on(&obsblock_linalg::Nalgebra, scenario, label),
        BackendChoice::Faer => check_on(&obsblock_linalg::Faer, scenario, label),
    }
}

fn check_on<B: Backend>(
    backend: &B,
    scenario: &Scenario,
    label: &str,
) -> Result<CheckReport, PipelineError> {
    let plant = crate::plant_of(scenario)?;
    let spectrum = Spectrum::compute(backend, &plant)?;
    let n = plant.node_count();
    let threshold = DEFAULT_PBH_THRESHOLD;
    let fail = |e: obsblock_observer::PlaceError| PipelineError::bad_input(e.to_string());
    let (control, sensors, adversary) = if n <= SVD_PBH_LIMIT {
        let a = -plant.laplacian();
        let svd = |r: PbhReport| PbhCheck::of(&r, "svd");
        let sensors = if plant.sensors().is_empty() {
            None
        } else {
            Some(svd(observability_margins(
                backend,
                &a,
                &plant.sensor_matrix(),
            )
            .map_err(fail)?))
        };
        (
            svd(controllability_margins(backend, &a, &plant.input_matrix()).map_err(fail)?),
            sensors,
            svd(observability_margins(backend, &a, &plant.adversary_matrix()).map_err(fail)?),
        )
    } else {
        let modal = |vectors, nodes: &[usize]| {
            PbhCheck::of(
                &modal_margins(&spectrum.values, vectors, nodes, threshold),
                "modal",
            )
        };
        (
            modal(&spectrum.left, plant.actuators()),
            (!plant.sensors().is_empty()).then(|| modal(&spectrum.right, plant.sensors())),
            modal(&spectrum.right, plant.compromised()),
        )
    };
    let gaps: Vec<f64> = (0..spectrum.len()).map(|i| spectrum.gap(i)).collect();
    let scale = plant.scale();
    let complex_modes = spectrum.values.iter().any(|z| z.im != 0.0);
    let cutset =
        match minimum_vertex_cutset(scenario.network(), plant.actuators(), plant.compromised()) {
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
        };
    Ok(CheckReport {
        scenario: scenario.name().unwrap_or(label).into(),
        backend: B::NAME.into(),
        nodes: n,
        eigenvalues: complex_vec(spectrum.values.iter()),
        smallest_gap: gaps.iter().copied().fold(f64::INFINITY, f64::min),
        scale,
        gaps_below_tolerance: gaps.iter().filter(|&&g| g < 1e-8 * scale).count(),
        actuators: nodes(plant.actuators()),
        sensors: nodes(plant.sensors()),
        compromised: nodes(plant.compromised()),
        actuators_needed_at_compromised: actuators_needed(plant.compromised().len(), complex_modes),
        cutset,
        controllability_actuators: control,
        observability_sensors: sensors,
        observability_compromised: adversary,
    })
}
