//! The sparse engine of [`super::simulate`]: output or state feedback closed over the compact
//! sparse Laplacian, integrated by the adaptive Dormand–Prince method
//! ([`obsblock_sim::adversary_check_adaptive`]: each pair of adversary-check runs as one
//! system, so their difference is measured at rounding level), keeping the states of a few nodes.
//! Nothing here is `O(n^2)`: the four runs of a 10^6-node loop over `[0, 10]` cost about 2300
//! sparse products.

use obsblock_graph::Scenario;
use obsblock_linalg::C64;
use obsblock_sim::{
    AdaptiveOptions, ClosedLoop, CompactCsr, Controller, LinearOperator, Network, Record, TimeGrid,
    adversary_check_adaptive,
};

use super::PipelineError;
use super::cost::DenseCost;
use super::simulate::{Prepared, SAMPLED_NODES, Simulation, SimulationEngine, sim_error};

/// Relative tolerance of the integration, per state; the absolute one is this times the
/// largest entry of `x(0)`, so the tolerances scale with the problem.
pub const RTOL: f64 = 1e-8;

/// The largest step is this over the loop's spectral bound `rho`. Dormand–Prince 5(4) keeps
/// `|R(h lambda)| <= 1` on the disc through 0 and `-3.2` (computed from its stability polynomial),
/// which holds the spectrum of a Laplacian scaled by `h` when `h rho <= 3`. Without the cap the
/// error control runs the steps at the edge of the stability region, where the rounding errors
/// of the fast modes grow until they reach the tolerance: measured on a 1500-node
/// Watts–Strogatz loop, the adversary difference rose from 1e-12 (exact propagation) to 2e-9;
/// with the cap it is 9e-13, for 40% more steps.
const STABLE_STEP: f64 = 3.0;

/// The sparse engine's Laplacian, the nodes its trace keeps, and the checks that need no design,
/// made before the design so that a horizon, a grid or a node list it cannot afford is refused
/// at once, not after it.
pub(crate) struct Plan {
    laplacian: CompactCsr,
    /// Gershgorin's bound of `L` (the loop's for state feedback, which keeps the spectrum).
    rho: f64,
    /// The traced nodes (0-based): those asked for, or [`default_nodes`].
    nodes: Vec<usize>,
}

impl Plan {
    /// The Laplacian, its bound and the traced nodes (`sensors`: the request's, 0-based, which
    /// the loop measures); refuses what the integration of the loop without gain cannot afford
    /// (the cheapest loop: a gain only adds steps) and traces beyond memory.
    pub(crate) fn new(
        scenario: &Scenario,
        sensors: &[usize],
        grid: &TimeGrid,
        nodes: Option<&[usize]>,
        limit: f64,
    ) -> Result<Self, PipelineError> {
        let laplacian =
            CompactCsr::from_graph(&scenario.network().laplacian_csr()).map_err(sim_error)?;
        let rho = laplacian.max_abs_row_sum();
        let roles = scenario.roles();
        let nodes = nodes.map_or_else(
            || {
                default_nodes(
                    laplacian.dim(),
                    &[roles.actuators(), sensors, roles.compromised()],
                )
            },
            <[usize]>::to_vec,
        );
        let outputs = roles.actuators().len() + sensors.len() + roles.compromised().len();
        integration_cost(&laplacian, integration_steps(grid, rho), grid).within(limit)?;
        memory_needed(laplacian.dim(), nodes.len() + outputs, grid.len())?;
        Ok(Self {
            laplacian,
            rho,
            nodes,
        })
    }
}

/// Run the sparse engine on the prepared loop.
pub(crate) fn run(
    scenario: &Scenario,
    plan: Plan,
    p: Prepared,
    limit: f64,
) -> Result<Simulation, PipelineError> {
    let roles = scenario.roles();
    let stiffness = plan.rho + gain_bound(&p.controller);
    let steps = integration_steps(&p.grid, stiffness);
    integration_cost(&plan.laplacian, steps, &p.grid).within(limit)?;
    let network = Network::with_nodes(
        plan.laplacian,
        roles.actuators(),
        &p.sensors,
        roles.compromised(),
    )
    .map_err(sim_error)?;
    let cl = ClosedLoop::new(network, p.controller).map_err(sim_error)?;
    // The tolerance's scale: the larger start of each pair (x(0) may be 0).
    let shift = obsblock_sim::adversary::shift(&p.init.x, &p.direction);
    let scale = p
        .init
        .x
        .amax()
        .max((&p.init.x + &p.direction * shift).amax());
    let opts = AdaptiveOptions {
        rtol: RTOL,
        atol: RTOL * scale,
        max_step: (stiffness > 0.0).then(|| STABLE_STEP / stiffness),
        // Room for the rejected steps: the cap alone sets the count, and the budget bounds it.
        max_steps: ((4.0 * steps).min(1e15) as usize)
            .saturating_add(AdaptiveOptions::default().max_steps),
        record: Record::Nodes(plan.nodes),
        ..AdaptiveOptions::default()
    };
    let (check, stats) =
        adversary_check_adaptive(&cl, &p.init, &p.direction, &p.grid, &opts).map_err(sim_error)?;
    Ok(Simulation {
        approach: p.name,
        trace: check.closed[0].clone(),
        check,
        eigenvalues: None,
        lambda_p: C64::from(p.report.blocked_mode.lambda_p),
        report: p.report,
        engine: SimulationEngine {
            name: "sparse",
            chosen_because: p.chosen_because,
            propagation: "adaptive",
            rtol: Some(opts.rtol),
            atol: Some(opts.atol),
            max_step: opts.max_step,
            steps: Some(stats.accepted),
            rejected_steps: Some(stats.rejected),
            // Each application of a paired system is two of the loop's, one product each.
            products: Some(2 * stats.applications),
        },
    })
}

/// The nodes a large network's trace keeps by default: every node of `roles`, and
/// [`SAMPLED_NODES`] spread evenly from node 1 to node n (0-based, sorted, distinct).
fn default_nodes(n: usize, roles: &[&[usize]]) -> Vec<usize> {
    let spread = (0..SAMPLED_NODES).map(|k| k * (n - 1) / (SAMPLED_NODES - 1).max(1));
    let mut nodes: Vec<usize> = roles
        .iter()
        .flat_map(|r| r.iter().copied())
        .chain(spread)
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

/// What a gain adds to the bound `rho` of `L` (Gershgorin's `max_i sum_j |L_ij| = 2 max_i
/// L_ii`: each row's disc is centred at `L_ii` with radius `L_ii`, so the spectrum lies in the
/// disc through 0 and `rho`). A blocking state feedback keeps the spectrum of `L`: nothing. An
/// output feedback moves some eigenvalues; `||L + B F1 C_O||_inf <= ||L||_inf + max_i sum_j
/// |F1_ij|` (`B` and `C_O` select nodes) bounds their size, not their place in the disc: there
/// the error control still guards each run's accuracy, and only the rounding-level measure of
/// the difference rests on the bound.
fn gain_bound(controller: &Controller) -> f64 {
    match controller {
        Controller::OutputFeedback { f1 } => f1
            .row_iter()
            .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max),
        _ => 0.0,
    }
}

/// The steps of one run over the grid: capped at [`STABLE_STEP`]` / rho`, about `T rho / 3`
/// (and a few for the start, where the error control takes smaller ones).
fn integration_steps(grid: &TimeGrid, stiffness: f64) -> f64 {
    let t_end = grid.end() - grid.times()[0];
    (t_end * stiffness / STABLE_STEP).ceil() + 20.0
}

/// Four runs of `steps` steps of six applications each (a product and about 30 vector
/// operations per application and step).
fn integration_cost(laplacian: &CompactCsr, steps: f64, grid: &TimeGrid) -> DenseCost {
    let n = laplacian.dim();
    let nnz = laplacian.nnz() as f64;
    DenseCost {
        flops: 4.0 * steps * (6.0 * 2.0 * nnz + 30.0 * n as f64),
        what: format!(
            "the adaptive integration of four runs of {n} nodes over [{}, {}] (about {steps:.0} \
             steps each)",
            grid.times()[0],
            grid.end()
        ),
    }
}

/// Refuse when the five traces (four runs and the returned copy) of `per_sample` values and
/// the paired integrator's twelve vectors would not fit in memory.
fn memory_needed(n: usize, per_sample: usize, samples: usize) -> Result<(), PipelineError> {
    let bytes = 8.0 * (5.0 * ((per_sample + 1) * samples) as f64 + 24.0 * n as f64);
    match obsblock_graph::available_memory() {
        Some(available) if bytes > available as f64 => Err(PipelineError::bad_input_with_hint(
            format!(
                "{samples} samples of {per_sample} values and the integrator need about {:.1} \
                 GiB, and this machine has {:.1} GiB available",
                bytes / f64::from(1u32 << 30),
                available as f64 / f64::from(1u32 << 30)
            ),
            "a larger --dt, a shorter --t-end, or fewer --nodes",
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_nodes_keep_the_roles_and_spread_the_rest() {
        let nodes = default_nodes(1000, &[&[3, 999], &[], &[500, 3]]);
        assert_eq!(nodes, vec![0, 3, 142, 285, 428, 500, 570, 713, 856, 999]);
        assert_eq!(default_nodes(3, &[&[1]]), vec![0, 1, 2]);
    }
}
