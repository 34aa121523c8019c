//! The sparse engine's [`CheckReport`]: the slowest modes of `L` by the sparse design's own
//! eigensolvers ([`obsblock_sparse::SparseModes::slowest`]: Lanczos with products only for a
//! symmetric `L`, shift-invert Arnoldi within the LU limits otherwise), their gaps, the modal
//! PBH margins of those modes at the actuators, sensors and compromised nodes, and the minimum
//! vertex cutset (`O(c (n + arcs))`). Nothing `n x n` is formed, so it runs wherever a sparse
//! design does.

use nalgebra::DMatrix;
use obsblock_assign::Modes;
use obsblock_graph::Scenario;
use obsblock_linalg::{Backend, C64};
use obsblock_observer::output_matrix;
use obsblock_observer::pbh::{DEFAULT_PBH_THRESHOLD, PbhReport, modal_margins};
use obsblock_sparse::{EigenMethod, SparseModes, SparseParams, SparsePlant};

use super::PipelineError;
use super::check::{CheckEngine, CheckOptions, CheckReport, Findings, PbhCheck};

/// Check `scenario` on the sparse engine (`options.modes` is refused by the caller).
pub(super) fn run<B: Backend>(
    backend: &B,
    scenario: &Scenario,
    label: &str,
    options: &CheckOptions,
) -> Result<CheckReport, PipelineError> {
    if options.slowest == 0 {
        return Err(PipelineError::bad_input(
            "the sparse check needs at least one mode (--slowest 1 or more)",
        ));
    }
    let roles = scenario.roles();
    let plant = SparsePlant::from_network(
        scenario.network(),
        roles.actuators(),
        roles.sensors(),
        roles.compromised(),
    )?;
    let n = plant.node_count();
    let params = SparseParams {
        lu_flop_limit: options.lu_flop_limit,
        ..SparseParams::default()
    };
    let modes = SparseModes::slowest(&plant, options.slowest.min(n), &params)?;
    let k = modes.len();
    let threshold = DEFAULT_PBH_THRESHOLD;
    // The modes of A = -L, as the dense check reports them (`worst_mode_lambda` is of L).
    let a_modes: Vec<C64> = modes.values.iter().map(|z| -z).collect();
    let fail = |e: obsblock_observer::PlaceError| PipelineError::bad_input(e.to_string());
    let margins = |vectors: &DMatrix<C64>, outputs: &DMatrix<f64>| -> Result<PbhCheck, _> {
        let report: PbhReport =
            modal_margins(backend, &a_modes, vectors, outputs, threshold).map_err(fail)?;
        Ok::<_, PipelineError>(PbhCheck::of(&report))
    };
    let b_t = output_matrix(n, plant.actuators());
    let controllability = margins(&modes.left, &b_t)?;
    let observability_sensors = match plant.sensors().is_empty() {
        true => None,
        false => Some(margins(&modes.right, &output_matrix(n, plant.sensors()))?),
    };
    let adversary = margins(&modes.right, &output_matrix(n, plant.compromised()))?;
    let gaps: Vec<f64> = (0..k).map(|i| modes.gap(i)).collect();
    // Whether some mode is complex (one more actuator to block it): known from the window for
    // a symmetric `L` (never) or a whole spectrum; otherwise assumed, as a mode above the window
    // may be complex.
    let complex_modes = match plant.is_symmetric() {
        true => false,
        false => k < n || modes.values.iter().any(|z| z.im != 0.0),
    };
    let residual = modes
        .residuals
        .iter()
        .chain(&modes.left_residuals)
        .copied()
        .fold(0.0, f64::max);
    let engine = CheckEngine {
        name: "sparse".into(),
        chosen_because: String::new(),
        solver: match modes.method {
            EigenMethod::Lanczos => "thick-restart Lanczos",
            _ => "shift-invert Arnoldi",
        }
        .into(),
        whole_spectrum: k == n,
        modes_computed: k,
        proven_slowest: modes.ordered,
        max_mode_residual: Some(residual),
        work: Some(modes.work),
    };
    let found = Findings {
        values: &modes.values,
        gaps: &gaps,
        scale: plant.scale(),
        complex_modes,
        controllability,
        observability_sensors,
        observability_compromised: adversary,
    };
    Ok(found.report(scenario, label, B::NAME, Vec::new(), engine))
}
