//! The sparse engine of [`super::simulate`]: output or state feedback closed over the compact
//! sparse Laplacian, integrated by the adaptive Dormand–Prince method
//! ([`obsblock_sim::adversary_check_adaptive`]: each pair of adversary-check runs as one
//! system, so their difference is measured at rounding level), keeping the states of a few nodes.
//! Nothing here is `O(n^2)`: the four runs of a 10^6-node loop over `[0, 10]` cost about 2300
//! sparse products.

use obsblock_graph::Scenario;
use obsblock_linalg::C64;
use obsblock_sim::{
    AdaptiveOptions, ClosedLoop, CompactCsr, Controller, Network, Record, adversary_check_adaptive,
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

/// Run the sparse engine on the prepared loop.
pub(crate) fn run(
    scenario: &Scenario,
    p: Prepared,
    limit: f64,
) -> Result<Simulation, PipelineError> {
    let net = scenario.network();
    let roles = scenario.roles();
    let laplacian = CompactCsr::from_graph(&net.laplacian_csr()).map_err(sim_error)?;
    let nodes = p.nodes.clone().unwrap_or_else(|| {
        default_nodes(
            net.node_count(),
            &[roles.actuators(), &p.sensors, roles.compromised()],
        )
    });
    let stiffness = spectral_bound(&laplacian, &p.controller);
    let network = Network::with_nodes(
        laplacian,
        roles.actuators(),
        &p.sensors,
        roles.compromised(),
    )
    .map_err(sim_error)?;
    let cl = ClosedLoop::new(network, p.controller).map_err(sim_error)?;
    let t_end = p.grid.end() - p.grid.times()[0];
    let steps = integration_steps(t_end, stiffness);
    integration_cost(&cl, steps, t_end).within(limit)?;
    memory_needed(&cl, nodes.len(), p.grid.len())?;
    let opts = AdaptiveOptions {
        rtol: RTOL,
        atol: RTOL * p.init.x.amax(),
        max_step: (stiffness > 0.0).then(|| STABLE_STEP / stiffness),
        // Room for the rejected steps: the cap alone sets the count, and the budget bounds it.
        max_steps: (4.0 * steps) as usize + AdaptiveOptions::default().max_steps,
        record: Record::Nodes(nodes),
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

/// `rho` with the loop's spectrum in the disc through 0 and `-rho`. For `L`, Gershgorin's
/// `max_i sum_j |L_ij| = 2 max_i L_ii` (each row's disc is centred at `L_ii` with radius
/// `L_ii`). A blocking state feedback keeps the spectrum of `L`. An output feedback moves some
/// eigenvalues; `||L + B F1 C_O||_inf <= ||L||_inf + max_i sum_j |F1_ij|` (`B` and `C_O` select
/// nodes) bounds their size, not their place in the disc: there the error control still
/// guards each run's accuracy, and only the rounding-level measure of the difference rests on
/// the bound.
fn spectral_bound(l: &CompactCsr, controller: &Controller) -> f64 {
    let laplacian = l.max_abs_row_sum();
    match controller {
        Controller::OutputFeedback { f1 } => {
            let rows = f1
                .row_iter()
                .map(|r| r.iter().map(|v| v.abs()).sum::<f64>());
            laplacian + rows.fold(0.0, f64::max)
        }
        _ => laplacian,
    }
}

/// The steps of one run over `[0, T]`: capped at [`STABLE_STEP`]` / rho`, about `T rho / 3`
/// (and a few for the start, where the error control takes smaller ones).
fn integration_steps(t_end: f64, stiffness: f64) -> f64 {
    (t_end * stiffness / STABLE_STEP).ceil() + 20.0
}

/// Four runs of `steps` steps of six applications each (a product and about 30 vector
/// operations per application and step).
fn integration_cost(cl: &ClosedLoop<CompactCsr>, steps: f64, t_end: f64) -> DenseCost {
    let n = cl.nodes() as f64;
    let nnz = cl.network().laplacian().nnz() as f64;
    DenseCost {
        flops: 4.0 * steps * (6.0 * 2.0 * nnz + 30.0 * n),
        what: format!(
            "the adaptive integration of four runs of {} nodes over [0, {t_end}] (about {steps:.0} \
             steps each)",
            cl.nodes()
        ),
    }
}

/// Refuse when the four traces and the paired integrator's vectors would not fit in memory.
fn memory_needed(
    cl: &ClosedLoop<CompactCsr>,
    nodes: usize,
    samples: usize,
) -> Result<(), PipelineError> {
    let net = cl.network();
    let per_sample = nodes + net.inputs() + net.c_o().nrows() + net.c_a().nrows() + 1;
    // Five traces (four runs and the returned copy), and twelve vectors of the paired system.
    let bytes = 8.0 * (5.0 * (per_sample * samples) as f64 + 24.0 * cl.nodes() as f64);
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
