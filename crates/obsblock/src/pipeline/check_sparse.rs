//! The sparse engine's [`CheckReport`]: the slowest modes of `L` by the sparse design's own
//! eigensolvers ([`obsblock_sparse::SparseModes::slowest`]: Lanczos with products only for a
//! symmetric `L`; for a directed one shift-invert Arnoldi within the LU limits, Arnoldi on `L`
//! and `L^T` by products beyond them), their gaps, the modal
//! PBH margins of those modes at the actuators, sensors and compromised nodes, and the minimum
//! vertex cutset (`O(c (n + arcs))`). Nothing `n x n` is formed, so it runs wherever a sparse
//! design does.

use nalgebra::DMatrix;
use obsblock_assign::Modes;
use obsblock_graph::Scenario;
use obsblock_linalg::{Backend, C64};
use obsblock_observer::output_matrix;
use obsblock_observer::pbh::{CLUSTER_REL, DEFAULT_PBH_THRESHOLD, modal_margins_clustered};
use obsblock_sparse::{EigenMethod, SparseModes, SparseParams, SparsePlant};

use super::PipelineError;
use super::check::{CheckEngine, CheckOptions, CheckReport, Findings, PbhCheck};

/// Check `scenario` on the sparse engine (`options.modes` and `slowest = 0` are refused by the
/// caller).
pub(super) fn run<B: Backend>(
    backend: &B,
    scenario: &Scenario,
    label: &str,
    options: &CheckOptions,
) -> Result<CheckReport, PipelineError> {
    let roles = scenario.roles();
    let plant = SparsePlant::from_network(
        scenario.network(),
        roles.actuators(),
        roles.sensors(),
        roles.compromised(),
    )?;
    let n = plant.node_count();
    zero_is_simple(scenario)?;
    let params = SparseParams {
        lu_flop_limit: options.lu_flop_limit,
        path: options.solver.path(),
        ..SparseParams::default()
    };
    let scale = plant.scale();
    // Clusters of equal eigenvalues as the dense check forms them (relative to ||L||, a bound on
    // the spectral radius the dense check uses).
    let cluster = CLUSTER_REL * scale;
    // One mode more than asked: the last one's gap, and where the window may end.
    let mut modes =
        SparseModes::slowest(&plant, options.slowest.saturating_add(1).min(n), &params)?;
    let gaps: Vec<f64> = (0..modes.len()).map(|i| modes.gap(i)).collect();
    let k = window_end(&modes.values, options.slowest.min(n), cluster);
    modes.truncate(k);
    let threshold = DEFAULT_PBH_THRESHOLD;
    // The modes of A = -L, as the dense check reports them (`worst_mode_lambda` is of L).
    let a_modes: Vec<C64> = modes.values.iter().map(|z| -z).collect();
    let margins = |vectors: &DMatrix<C64>, outputs: &DMatrix<f64>| {
        PbhCheck::of(modal_margins_clustered(
            backend, &a_modes, vectors, outputs, threshold, scale,
        ))
    };
    let controllability = margins(&modes.left, &output_matrix(n, plant.actuators()))?;
    let observability_sensors = match plant.sensors().is_empty() {
        true => None,
        false => Some(margins(&modes.right, &output_matrix(n, plant.sensors()))?),
    };
    let adversary = margins(&modes.right, &output_matrix(n, plant.compromised()))?;
    let gaps = &gaps[..k];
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
            EigenMethod::Arnoldi => "thick-restart Arnoldi by products",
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
        gaps,
        scale,
        complex_modes,
        controllability,
        observability_sensors,
        observability_compromised: adversary,
    };
    Ok(found.report(scenario, label, B::NAME, Vec::new(), engine))
}

/// Where a window of computed modes ends: after `k` modes, or earlier so that it never splits a
/// cluster of eigenvalues within `cluster` of each other or a conjugate pair (the modes at `k`
/// and above would belong with the last ones kept; their margins need the whole cluster).
fn window_end(values: &[C64], k: usize, cluster: f64) -> usize {
    let together = |a: C64, b: C64| (b - a).norm() <= cluster || (a.im > 0.0 && b == a.conj());
    let mut end = k.min(values.len());
    while end > 1 && end < values.len() && together(values[end - 1], values[end]) {
        end -= 1;
    }
    end
}

/// The sparse check refuses a network whose eigenvalue 0 may be repeated: a Krylov method
/// started from one vector sees one copy of a repeated eigenvalue, so the gaps and margins of
/// the others would be missing. For an undirected network 0 is simple exactly when it is
/// connected; for a directed one strong connectivity makes it simple (a test that refuses some
/// networks whose 0 is simple too).
fn zero_is_simple(scenario: &Scenario) -> Result<(), PipelineError> {
    let net = scenario.network();
    let simple = match net.is_directed() {
        true => net.is_strongly_connected(),
        false => net.is_weakly_connected(),
    };
    if simple {
        return Ok(());
    }
    let what = match net.is_directed() {
        true => "not strongly connected",
        false => "not connected",
    };
    Err(PipelineError::bad_input_with_hint(
        format!(
            "the network is {what}, so the eigenvalue 0 of L may be repeated, and the sparse \
             check's Krylov method would see one copy of it"
        ),
        "check it on the dense engine (--engine dense, up to 8000 nodes), or each component apart",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_window_never_ends_inside_a_cluster_or_a_pair() {
        let c = |re: f64, im: f64| C64::new(re, im);
        let real = [
            c(0.0, 0.0),
            c(1.0, 0.0),
            c(2.0, 0.0),
            c(2.0, 0.0),
            c(3.0, 0.0),
        ];
        assert_eq!(window_end(&real, 2, 1e-9), 2);
        assert_eq!(window_end(&real, 3, 1e-9), 2);
        assert_eq!(window_end(&real, 4, 1e-9), 4);
        assert_eq!(window_end(&real, 5, 1e-9), 5);
        let pair = [c(0.0, 0.0), c(1.0, 0.5), c(1.0, -0.5), c(2.0, 0.0)];
        assert_eq!(window_end(&pair, 2, 1e-9), 1);
        assert_eq!(window_end(&pair, 3, 1e-9), 3);
    }
}
