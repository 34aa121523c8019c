//! [`robustness`]: design a scenario's controller with [`design`](super::design) and
//! `--robustness`, then sample perturbed edge weights and measure how much of the blocked mode
//! the compromised nodes see, against the first-order bound. `obsblock robustness` and the
//! Python bindings call it; they only render the result.

use nalgebra::DVector;
use obsblock_assign::{MonteCarloParams, monte_carlo_leak};
use obsblock_graph::Scenario;
use obsblock_linalg::{Backend, C64};
use serde::{Deserialize, Serialize};

use super::cost::VIEW_SAMPLES;
use super::{
    Approach, BackendChoice, DesignOptions, DesignReport, Engine, PipelineError, Status, design,
};

/// Everything a robustness run can be asked; `Default` is `obsblock robustness SCENARIO`.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustnessOptions {
    /// The design's choices; its `robustness` is set, its engine is dense, its approach is
    /// `state` or `output` (default `state`).
    pub design: DesignOptions,
    /// The Monte Carlo: relative weight error, samples, seed.
    pub monte_carlo: MonteCarloParams,
}

impl Default for RobustnessOptions {
    fn default() -> Self {
        Self {
            design: DesignOptions {
                approach: Approach::State,
                ..DesignOptions::default()
            },
            monte_carlo: MonteCarloParams::default(),
        }
    }
}

/// The Monte Carlo of one designed gain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloReport {
    /// `state` or `output`: whose gain was held fixed.
    pub approach: Approach,
    /// The blocked mode (1-based index; the first of several).
    pub mode: usize,
    /// Each weight is `w_e (1 + relative_error u_e)`, `u_e` uniform in `[-1, 1]`.
    pub relative_error: f64,
    /// How many perturbed networks.
    pub samples: usize,
    /// The seed of the draws.
    pub seed: u64,
    /// `relative_error * worst_case_leak`: first order, no sample with every weight within the
    /// error leaks more (up to second-order terms).
    pub first_order_bound: f64,
    /// The largest observed leak, `max_s |(C_A v')_s| / ||v'||`.
    pub max: f64,
    /// The median observed leak.
    pub median: f64,
    /// `max / first_order_bound`: at most about 1 while first order holds.
    pub max_over_bound: f64,
    /// Samples whose leak exceeds the first-order bound.
    pub above_bound: usize,
    /// The sample (0-based) of the largest leak, and its weights in the scenario's edge order.
    pub worst_sample: usize,
    /// See `worst_sample`.
    pub worst_weights: Vec<f64>,
    /// Every sample's leak, in sample order.
    pub observed: Vec<f64>,
    /// What the adversary learns on the worst sample's network, simulated; null (with the
    /// reason among the design's warnings) when that simulation fails.
    pub worst_sample_view: Option<WorstSampleView>,
}

/// The worst sample's network with the designed gain, simulated from a unit initial difference
/// along the blocked mode (`delta`: the real direction of `vhat`, unit norm; two runs `delta`
/// apart look the same on the model): what the compromised nodes see of it, with the
/// controller and without it, over five time constants of the blocked mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorstSampleView {
    /// The horizon `T = 5 / Re(lambda_p)`.
    pub horizon: f64,
    /// Sample times on `[0, T]`.
    pub times: Vec<f64>,
    /// `|y_A(t)|_inf` with the designed gain, per sample.
    pub closed_loop: Vec<f64>,
    /// `|y_A(t)|_inf` without a controller, per sample.
    pub open_loop: Vec<f64>,
    /// `max_t |y_A(t)|_inf` with the gain: the blocked mode's amplitude the adversary sees.
    pub peak: f64,
    /// The same without a controller.
    pub open_loop_peak: f64,
    /// `sqrt(int_0^T |y_A|_2^2 dt) = sqrt(delta^T W_T delta)` with the gain (`W_T` the
    /// observability Gramian of the compromised nodes over the horizon; zero on the model).
    pub energy: f64,
    /// The same without a controller.
    pub open_loop_energy: f64,
}

/// A robustness run: the design (with its `robustness` sections) and the Monte Carlo.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustnessRun {
    /// The design report, as `obsblock design --robustness --json`.
    pub design: DesignReport,
    /// The sampled leak of the designed gain.
    pub monte_carlo: MonteCarloReport,
}

/// Design, then sample. `progress` is called with the number of samples done.
///
/// # Errors
/// As [`design`]; bad input for an approach other than `state` or `output`, or Monte Carlo
/// settings outside their range; too costly when the samples' eigendecompositions exceed the
/// dense budget; the design's own failure when the gain could not be designed.
pub fn robustness(
    scenario: &Scenario,
    options: &RobustnessOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<RobustnessRun, PipelineError> {
    let approach = options.design.approach;
    if !matches!(approach, Approach::State | Approach::Output) {
        return Err(PipelineError::bad_input(
            "the robustness run holds one gain fixed: approach state or output",
        ));
    }
    options
        .monte_carlo
        .validate()
        .map_err(|e| PipelineError::bad_input(e.to_string()))?;
    let n = scenario.network().node_count();
    super::cost::monte_carlo_cost(n, options.monte_carlo.samples)
        .within(options.design.dense_flop_limit)?;
    let mut report = design(
        scenario,
        &DesignOptions {
            engine: Engine::Dense,
            robustness: true,
            full: true,
            ..options.design.clone()
        },
    )?;
    let monte_carlo = match options.design.backend {
        BackendChoice::Faer => sample(
            &obsblock_linalg::Faer,
            scenario,
            &mut report,
            options,
            progress,
        ),
        BackendChoice::Nalgebra => sample(
            &obsblock_linalg::Nalgebra,
            scenario,
            &mut report,
            options,
            progress,
        ),
    }?;
    Ok(RobustnessRun {
        design: report,
        monte_carlo,
    })
}

/// The Monte Carlo of the report's gain (state feedback `F2`, or output feedback `F1 C_O`).
fn sample<B: Backend>(
    backend: &B,
    scenario: &Scenario,
    report: &mut DesignReport,
    options: &RobustnessOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<MonteCarloReport, PipelineError> {
    let approach = options.design.approach;
    let name = match approach {
        Approach::Output => "output-feedback",
        _ => "state-feedback",
    };
    let sensors = report.sensors.iter().map(|k| k - 1).collect();
    let plant = crate::plant_of(scenario)?.with_sensors(sensors)?;
    let failed = |why: &Option<String>| {
        PipelineError::bad_input(format!(
            "the {name} gain was not designed, so there is nothing to perturb: {}",
            why.as_deref().unwrap_or("no reason given")
        ))
    };
    let (gain, robustness) = match approach {
        Approach::Output => {
            let section = report.output_feedback.as_ref();
            let o = section.filter(|o| o.status == Status::Ok && o.f1.is_some());
            let o = o.ok_or_else(|| failed(&section.and_then(|o| o.reason.clone())))?;
            let f1 = o.f1.as_ref().map(super::matrix).unwrap_or_default();
            (f1 * plant.sensor_matrix(), o.robustness.as_ref())
        }
        _ => {
            let section = report.state_feedback.as_ref();
            let s = section.filter(|s| s.status == Status::Ok && s.f2.is_some());
            let s = s.ok_or_else(|| failed(&section.and_then(|s| s.reason.clone())))?;
            let f2 = s.f2.as_ref().map(super::matrix).unwrap_or_default();
            (f2, s.robustness.as_ref())
        }
    };
    let robustness = robustness.ok_or_else(|| {
        PipelineError::bad_input(format!(
            "the leak Jacobian of the {name} gain could not be computed: {}",
            report.warnings.join("; ")
        ))
    })?;
    let mode = &report.blocked_mode;
    let vhat: DVector<C64> = DVector::from_iterator(
        report.nodes,
        mode.v_hat.iter().flatten().map(|&z| C64::from(z)),
    );
    let lambda = C64::from(mode.lambda_p);
    let params = &options.monte_carlo;
    let mc = monte_carlo_leak(
        backend,
        scenario.network(),
        &plant,
        &gain,
        (lambda, &vhat),
        robustness.worst_case_leak,
        params,
        progress,
    )?;
    let bound = mc.first_order_bound;
    let worst_sample_view = worst_view(backend, scenario, &plant, &gain, (lambda, &vhat), &mc)
        .map_err(|e| {
            report
                .warnings
                .push(format!("the worst sample is not simulated: {e}"))
        })
        .ok();
    Ok(MonteCarloReport {
        approach,
        mode: mode.index,
        relative_error: params.relative_error,
        samples: params.samples,
        seed: params.seed,
        first_order_bound: bound,
        max: mc.max(),
        median: mc.median(),
        max_over_bound: mc.max() / bound.max(f64::MIN_POSITIVE),
        above_bound: mc.observed.iter().filter(|&&x| x > bound).count(),
        worst_sample: mc.worst_sample,
        worst_weights: mc.worst_weights,
        observed: mc.observed,
        worst_sample_view,
    })
}

/// [`WorstSampleView`] of the Monte Carlo's worst sample (exact propagation of the perturbed
/// loop and of the perturbed open loop, [`VIEW_SAMPLES`] samples).
fn worst_view<B: Backend>(
    backend: &B,
    scenario: &Scenario,
    plant: &obsblock_assign::Plant,
    gain: &nalgebra::DMatrix<f64>,
    (lambda, vhat): (C64, &DVector<C64>),
    mc: &obsblock_assign::MonteCarloLeak,
) -> Result<WorstSampleView, PipelineError> {
    use obsblock_sim::{ClosedLoop, Controller, Gain, Network, TimeGrid, difference_view};
    let failed = |e: obsblock_sim::SimError| PipelineError::bad_input(e.to_string());
    let perturbed = scenario
        .network()
        .with_weights(&mc.worst_weights)
        .map_err(|e| PipelineError::bad_input(e.to_string()))?;
    let network = Network::with_nodes(
        perturbed.laplacian(),
        plant.actuators(),
        plant.sensors(),
        plant.compromised(),
    )
    .map_err(failed)?;
    let f2 = Gain::Dense(gain.clone());
    let cl = ClosedLoop::new(network, Controller::StateFeedback { f2 }).map_err(failed)?;
    let rate = lambda.re.max(1e-6 * plant.scale().max(f64::MIN_POSITIVE));
    let horizon = 5.0 / rate;
    let grid = TimeGrid::uniform(0.0, horizon, horizon / VIEW_SAMPLES as f64).map_err(failed)?;
    let delta = obsblock_sim::real_direction(vhat);
    let delta = delta.unscale(delta.norm());
    let view = difference_view(backend, &cl, &delta, &grid).map_err(failed)?;
    let peak = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    Ok(WorstSampleView {
        horizon,
        peak: peak(&view.closed),
        open_loop_peak: peak(&view.open),
        energy: view.closed_energy,
        open_loop_energy: view.open_energy,
        times: view.t,
        closed_loop: view.closed,
        open_loop: view.open,
    })
}
