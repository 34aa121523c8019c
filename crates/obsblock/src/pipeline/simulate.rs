//! [`simulate`]: design a scenario's controller with [`design`](super::design) (the same gains
//! as `obsblock design`), close the loop, propagate it, and run the adversary check: two initial
//! states a multiple of `vhat` apart give the same compromised outputs. `obsblock simulate` and
//! the Python bindings call it; they only render the result.
//!
//! Two engines, one meaning: the dense engine propagates exactly in error coordinates (every
//! loop, up to [`MAX_EXACT_DIM`] states); the sparse engine (`simulate_sparse.rs`) designs with
//! the sparse engine and integrates output or state feedback adaptively over the sparse
//! Laplacian, keeping the states of a few nodes only. Both measure the adversary's view the
//! same way, at rounding level.

use nalgebra::{DMatrix, DVector};
use obsblock_graph::{Rng, Scenario};
use obsblock_linalg::{Backend, C64};
use obsblock_sim::{
    AdversaryCheck, ClosedLoop, Controller, Gain, InitialState, LocalObserver, Network, Record,
    SimError, TimeGrid, Trace, adversary_check, figures, real_direction, simulate_exact_with,
};

use super::{
    Approach, BackendChoice, Complex, DesignOptions, DesignReport, Engine, PipelineError, Status,
    design, matrix,
};

/// Which closed loop to simulate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Loop {
    /// Distributed observers when the scenario gives local sensors, else output feedback when
    /// Algorithm 1 succeeds, else the observer-based loop when there is one (dense engine), else
    /// state feedback.
    #[default]
    Auto,
    /// Output feedback `u = -F1 y_O`.
    Output,
    /// Ideal state feedback `u = -F2 x`, every state measured (the loop the observer-based
    /// designs converge to).
    State,
    /// State feedback with a Luenberger observer, `u = -F2 xhat` (dense engine).
    Observer,
    /// One observer per actuation node, `u_i = -f_i^T xhat_i` (dense engine).
    Distributed,
    /// No control (what the adversary sees without the controller).
    Open,
}

impl Loop {
    /// Whether the loop has observers (full pole placement, and exact propagation: their gains
    /// make the loop stiff).
    pub(super) fn has_observers(self, scenario: &Scenario) -> bool {
        matches!(
            resolve(self, scenario).0,
            Self::Observer | Self::Distributed
        )
    }
}

/// The initial state `x(0)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Start {
    /// The scenario's `simulation.x0`, else [`Start::Ramp`].
    #[default]
    Scenario,
    /// `1, 2, ..., n` (the paper's choice).
    Ramp,
    /// All ones.
    Ones,
    /// Uniform in `[-1, 1]`, seeded (the same state every run).
    Random,
    /// These values, one per node.
    Given(Vec<f64>),
}

/// Everything a simulation can be asked; `Default` is `obsblock simulate SCENARIO`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimulateOptions {
    /// Which closed loop.
    pub approach: Loop,
    /// The design's choices: mode, blocking, sensors, backend, formula. Its `engine` is the
    /// simulation's ([`Engine::Auto`]: dense while the loop has observers, or exact propagation
    /// of its `n` states fits [`MAX_EXACT_DIM`] and the budget; sparse otherwise). Its
    /// `approach` and `full` are set here (the design approach from
    /// [`SimulateOptions::approach`], full gains); its `dense_flop_limit` also bounds the
    /// propagation.
    pub design: DesignOptions,
    /// End time (default: the scenario's, else 10).
    pub t_end: Option<f64>,
    /// Sample step (default: the scenario's, else 0.01).
    pub dt: Option<f64>,
    /// The initial state.
    pub start: Start,
    /// The nodes (1-based) whose states the trace keeps. `None`: every node on the dense
    /// engine; on the sparse engine the compromised, actuated and sensed nodes and
    /// [`SAMPLED_NODES`] more spread evenly over the network.
    pub nodes: Option<Vec<usize>>,
}

/// Largest block system propagated exactly (the matrix exponential is dense).
pub const MAX_EXACT_DIM: usize = 4000;

/// Observers count as converged below this fraction of their initial error.
pub const CONVERGED: f64 = 1e-3;

/// The sparse engine's trace keeps, by default, this many nodes besides the roles' (node 1, node
/// n, and evenly spaced ones between).
pub const SAMPLED_NODES: usize = 8;

/// What one simulation produced.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The loop that ran: `open`, `output`, `state`, `observer` or `distributed`.
    pub approach: &'static str,
    /// The samples: inputs and outputs, the recorded nodes' states, estimation errors.
    pub trace: Trace,
    /// The adversary check along `vhat` (closed loop) and `v_p` (open loop).
    pub check: AdversaryCheck,
    /// Open- and closed-loop eigenvalues of the simulated system (for the eigenvalue figure);
    /// `None` on the sparse engine (a full spectrum is what it avoids).
    pub eigenvalues: Option<(Vec<C64>, Vec<C64>)>,
    /// The blocked eigenvalue of `L`.
    pub lambda_p: C64,
    /// The design whose gains were simulated.
    pub report: DesignReport,
    /// Which engine propagated the loop, why, and its work.
    pub engine: SimulationEngine,
}

/// The engine of a simulation (the `engine` object of `obsblock simulate --json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SimulationEngine {
    /// `dense` or `sparse`.
    pub name: &'static str,
    /// Why this engine (`asked for`, or the automatic rule and its numbers).
    pub chosen_because: String,
    /// `exact` (matrix exponential) or `adaptive` (Dormand–Prince 5(4) with the sparse
    /// Laplacian; each pair of adversary-check runs integrated as one system).
    pub propagation: &'static str,
    /// Adaptive: the relative tolerance per state.
    pub rtol: Option<f64>,
    /// Adaptive: the absolute tolerance.
    pub atol: Option<f64>,
    /// Adaptive: the largest step, `3 / rho` for the loop's spectral bound `rho`, which keeps
    /// every mode inside the method's stability region (so rounding errors do not grow).
    pub max_step: Option<f64>,
    /// Adaptive: accepted steps over the four runs (two pairs).
    pub steps: Option<usize>,
    /// Adaptive: rejected steps.
    pub rejected_steps: Option<usize>,
    /// Adaptive: products with the Laplacian over the four runs.
    pub products: Option<usize>,
}

impl Simulation {
    /// The first time from which every observer's error stays below [`CONVERGED`] of its
    /// initial value.
    pub fn convergence_time(&self) -> Option<f64> {
        self.trace.convergence_time(CONVERGED)
    }
}

/// The validated request and the designed loop, for either engine.
pub(crate) struct Prepared {
    pub init: InitialState,
    pub grid: TimeGrid,
    /// 0-based; `None` for every node.
    pub nodes: Option<Vec<usize>>,
    pub name: &'static str,
    pub controller: Controller,
    /// 0-based sensor nodes of the loop.
    pub sensors: Vec<usize>,
    /// The direction the adversary must not see.
    pub direction: DVector<f64>,
    pub report: DesignReport,
    pub chosen_because: String,
}

/// Simulate the closed loop `options` ask for on `scenario`, and the adversary's view of it.
///
/// # Errors
/// [`PipelineError::BadInput`] for a bad time grid, initial state or node list, a loop the
/// design or the engine cannot provide (output feedback where Algorithm 1 fails, observers
/// without sensors or on the sparse engine) or a system too large to propagate exactly;
/// [`PipelineError::TooCostly`] above the budget; the design's own errors as [`design`] returns
/// them.
pub fn simulate(
    scenario: &Scenario,
    options: &SimulateOptions,
) -> Result<Simulation, PipelineError> {
    let n = scenario.network().node_count();
    let init = InitialState::new(initial_state(&options.start, scenario, n)?);
    let spec = scenario.simulation();
    let t_end = options.t_end.or(spec.and_then(|s| s.t_end)).unwrap_or(10.0);
    let dt = options.dt.or(spec.and_then(|s| s.dt)).unwrap_or(0.01);
    let grid = TimeGrid::uniform(0.0, t_end, dt).map_err(sim_error)?;
    let nodes = options
        .nodes
        .as_deref()
        .map(|ids| zero_based_nodes(ids, n))
        .transpose()?;
    let request = options.design.validate(scenario)?;
    let (engine, chosen_because) =
        super::rules::simulate_engine(options, &request, scenario, grid.len())?;
    // The sparse engine's checks that need no design come before it (a 10^6-node design takes
    // tens of seconds).
    let plan = match engine {
        Engine::Sparse => Some(super::simulate_sparse::Plan::new(
            scenario,
            &request.sensors,
            &grid,
            nodes.as_deref(),
            options.design.dense_flop_limit,
        )?),
        _ => None,
    };
    let (approach, design_approach) = resolve(options.approach, scenario);
    let report = report_for(scenario, options, design_approach, engine)?;
    let (name, controller, sensors) = controller(approach, &report)?;
    let direction = blocked_direction(name, &report)?;
    let prepared = Prepared {
        init,
        grid,
        nodes,
        name,
        controller,
        sensors,
        direction,
        report,
        chosen_because,
    };
    let limit = options.design.dense_flop_limit;
    match (plan, options.design.backend) {
        (Some(plan), _) => super::simulate_sparse::run(scenario, plan, prepared, limit),
        (_, BackendChoice::Nalgebra) => run(&obsblock_linalg::Nalgebra, scenario, prepared, limit),
        (_, BackendChoice::Faer) => run(&obsblock_linalg::Faer, scenario, prepared, limit),
    }
}

pub(crate) fn sim_error(e: SimError) -> PipelineError {
    PipelineError::bad_input(e.to_string())
}

/// The dense engine: exact propagation in error coordinates.
fn run<B: Backend>(
    backend: &B,
    scenario: &Scenario,
    p: Prepared,
    limit: f64,
) -> Result<Simulation, PipelineError> {
    let plant = crate::plant_of(scenario)?;
    let network = Network::with_nodes(
        plant.laplacian().clone(),
        plant.actuators(),
        &p.sensors,
        plant.compromised(),
    )
    .map_err(sim_error)?;
    let cl = ClosedLoop::new(network, p.controller).map_err(sim_error)?;
    if cl.state_dim() > MAX_EXACT_DIM {
        return Err(PipelineError::bad_input_with_hint(
            format!(
                "the closed loop has {} states; exact propagation handles up to {MAX_EXACT_DIM}",
                cl.state_dim()
            ),
            "the sparse engine (--engine sparse) simulates output or state feedback at any size",
        ));
    }
    let grid = &p.grid;
    super::cost::propagation_cost(cl.state_dim(), grid.len()).within(limit)?;
    // The trace and the adversary check's two runs keep every state at every sample.
    let bytes = 3.0 * 8.0 * cl.state_dim() as f64 * grid.len() as f64;
    if let Some(available) = obsblock_graph::available_memory()
        && bytes > available as f64
    {
        return Err(PipelineError::bad_input_with_hint(
            format!(
                "{} samples of {} states need about {:.1} GiB, and this machine has {:.1} GiB \
                 available",
                grid.len(),
                cl.state_dim(),
                bytes / f64::from(1u32 << 30),
                available as f64 / f64::from(1u32 << 30)
            ),
            "a larger --dt or a shorter --t-end",
        ));
    }
    let record = p.nodes.map_or(Record::Full, Record::Nodes);
    let trace = simulate_exact_with(backend, &cl, &p.init, grid, record).map_err(sim_error)?;
    let check = adversary_check(backend, &cl, &p.init, &p.direction, grid).map_err(sim_error)?;
    let eigenvalues = figures::loop_eigenvalues(backend, &cl).map_err(sim_error)?;
    Ok(Simulation {
        approach: p.name,
        trace,
        check,
        eigenvalues: Some(eigenvalues),
        lambda_p: C64::from(p.report.blocked_mode.lambda_p),
        report: p.report,
        engine: SimulationEngine {
            name: "dense",
            chosen_because: p.chosen_because,
            propagation: "exact",
            rtol: None,
            atol: None,
            max_step: None,
            steps: None,
            rejected_steps: None,
            products: None,
        },
    })
}

/// The direction the adversary must not see: the vhat of the gain that closed the loop (F1's
/// for output feedback, F2's for the state-feedback loops), v_p in the open loop; with several
/// blocked modes, a combination of every vhat_i (weights 1, 1/2, 1/3, ...).
fn blocked_direction(name: &str, report: &DesignReport) -> Result<DVector<f64>, PipelineError> {
    let several: Vec<&Vec<Complex>> = report
        .blocked_modes
        .iter()
        .filter_map(|m| m.v_hat.as_ref())
        .collect();
    let directions: Vec<&Vec<Complex>> = match name {
        "output" => report
            .output_feedback
            .as_ref()
            .and_then(|o| o.v_hat.as_ref())
            .into_iter()
            .collect(),
        "open" => report.blocked_mode.v_p.as_ref().into_iter().collect(),
        _ if several.len() > 1 => several,
        _ => report
            .state_feedback
            .as_ref()
            .and_then(|s| s.v_hat.as_ref())
            .into_iter()
            .collect(),
    };
    if directions.is_empty() {
        return Err(PipelineError::bad_input(
            "the report holds no eigenvector of the mode",
        ));
    }
    let mut direction = DVector::<f64>::zeros(directions[0].len());
    for (i, v) in directions.iter().enumerate() {
        let v = real_direction(&DVector::from_iterator(
            v.len(),
            v.iter().map(|&z| C64::from(z)),
        ));
        direction += v.unscale(v.norm() * (i + 1) as f64);
    }
    Ok(direction)
}

/// 1-based node ids to sorted, distinct 0-based indices, each checked against `n`.
fn zero_based_nodes(ids: &[usize], n: usize) -> Result<Vec<usize>, PipelineError> {
    if ids.is_empty() {
        return Err(PipelineError::bad_input_with_hint(
            "the list of nodes to record is empty",
            "name at least one node (1-based), or leave the option out for the default",
        ));
    }
    if let Some(&bad) = ids.iter().find(|&&k| k == 0 || k > n) {
        return Err(PipelineError::bad_input(format!(
            "node {bad} to record is not a node of the network (1..={n})"
        )));
    }
    let mut nodes: Vec<usize> = ids.iter().map(|k| k - 1).collect();
    nodes.sort_unstable();
    nodes.dedup();
    Ok(nodes)
}

fn initial_state(
    start: &Start,
    scenario: &Scenario,
    n: usize,
) -> Result<DVector<f64>, PipelineError> {
    let ramp = || (1..=n).map(|k| k as f64).collect::<Vec<_>>();
    let x = match start {
        Start::Scenario => scenario
            .simulation()
            .and_then(|s| s.x0.clone())
            .unwrap_or_else(ramp),
        Start::Ramp => ramp(),
        Start::Ones => vec![1.0; n],
        Start::Random => {
            let mut rng = Rng::seed_from_u64(1);
            (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect()
        }
        Start::Given(x) => x.clone(),
    };
    if x.len() != n {
        return Err(PipelineError::bad_input_with_hint(
            format!(
                "the initial state has {} entries but the network has {n} nodes",
                x.len()
            ),
            "give one value per node",
        ));
    }
    if let Some(k) = x.iter().position(|v| !v.is_finite()) {
        return Err(PipelineError::bad_input(format!(
            "the initial state's entry {} (node {}) is not a finite number",
            k + 1,
            k + 1
        )));
    }
    Ok(DVector::from_vec(x))
}

/// The loop to run and the design approach that provides its gains.
fn resolve(approach: Loop, scenario: &Scenario) -> (Loop, Approach) {
    match approach {
        Loop::Auto if scenario.design().local_sensors.is_some() => {
            (Loop::Distributed, Approach::Distributed)
        }
        Loop::Auto => (Loop::Auto, Approach::All),
        Loop::Output => (Loop::Output, Approach::Output),
        Loop::State => (Loop::State, Approach::State),
        Loop::Observer => (Loop::Observer, Approach::Observer),
        Loop::Distributed => (Loop::Distributed, Approach::Distributed),
        Loop::Open => (Loop::Open, Approach::State),
    }
}

/// The pipeline's report for the loop to simulate, from the simulation's engine. The open loop
/// needs no feasible design: a report whose approaches all failed still names the mode and its
/// open-loop eigenvector.
fn report_for(
    scenario: &Scenario,
    options: &SimulateOptions,
    approach: Approach,
    engine: Engine,
) -> Result<DesignReport, PipelineError> {
    let options_for_design = DesignOptions {
        approach,
        engine,
        full: true,
        ..options.design.clone()
    };
    match design(scenario, &options_for_design) {
        Ok(report) => Ok(report),
        Err(PipelineError::NothingDesigned { report, .. }) if options.approach == Loop::Open => {
            Ok(*report)
        }
        Err(e) => Err(e),
    }
}

/// The low-rank factors of `F2` as the simulator's gain.
fn f2_gain(report: &DesignReport) -> Result<Gain, PipelineError> {
    match &report.state_feedback {
        Some(s) => match (&s.factors, s.status) {
            (Some(f), Status::Ok) => Ok(Gain::LowRank {
                g: matrix(&f.left),
                w: matrix(&f.right).transpose(),
            }),
            _ => Err(PipelineError::bad_input(format!(
                "state feedback could not be designed: {}",
                s.reason.as_deref().unwrap_or("")
            ))),
        },
        None => Err(PipelineError::bad_input("state feedback was not designed")),
    }
}

/// The report's reason for a section that is not `ok`.
fn why(reason: Option<&String>) -> &str {
    reason.map_or("it was not designed", String::as_str)
}

/// 1-based ids to 0-based indices.
fn zero_based(ids: &[usize]) -> Vec<usize> {
    ids.iter().map(|k| k - 1).collect()
}

/// State feedback `u = -F2 x`, when it was designed.
fn state_loop(report: &DesignReport) -> Result<Controller, PipelineError> {
    Ok(Controller::StateFeedback {
        f2: f2_gain(report)?,
    })
}

/// Close the loop the approach asks for with the designed gains.
fn controller(
    approach: Loop,
    report: &DesignReport,
) -> Result<(&'static str, Controller, Vec<usize>), PipelineError> {
    let sensors = zero_based(&report.sensors);
    let output = report
        .output_feedback
        .as_ref()
        .filter(|o| o.status == Status::Ok)
        .and_then(|o| o.f1.as_ref());
    match approach {
        Loop::Open => Ok(("open", Controller::Open, sensors)),
        Loop::Output | Loop::Auto if output.is_some() => {
            let f1 = output.map_or_else(|| DMatrix::zeros(0, 0), matrix);
            Ok(("output", Controller::OutputFeedback { f1 }, sensors))
        }
        Loop::Output => Err(PipelineError::bad_input_with_hint(
            format!(
                "output feedback is not available: {}",
                why(report
                    .output_feedback
                    .as_ref()
                    .and_then(|o| o.reason.as_ref()))
            ),
            "simulate the observer-based loop instead (approach observer)",
        )),
        Loop::State => Ok(("state", state_loop(report)?, sensors)),
        Loop::Auto
            if !report
                .observer
                .as_ref()
                .is_some_and(|o| o.status == Status::Ok) =>
        {
            Ok(("state", state_loop(report)?, sensors))
        }
        Loop::Observer | Loop::Auto => match &report.observer {
            Some(o) if o.status == Status::Ok => {
                let k = o.k.as_ref().map_or_else(|| DMatrix::zeros(0, 0), matrix);
                let f2 = f2_gain(report)?;
                Ok(("observer", Controller::ObserverBased { f2, k }, sensors))
            }
            Some(o) => Err(PipelineError::bad_input(format!(
                "the observer could not be designed: {}",
                why(o.reason.as_ref())
            ))),
            None => Err(PipelineError::bad_input_with_hint(
                "no observer was designed",
                "give sensors in the scenario",
            )),
        },
        Loop::Distributed => match &report.distributed {
            Some(d) if d.status == Status::Ok => {
                let n = report.nodes;
                let observers: Vec<LocalObserver> = d
                    .observers
                    .iter()
                    .map(|o| LocalObserver {
                        c_o: obsblock_observer::output_matrix(n, &zero_based(&o.sensors)),
                        k: matrix(&o.k),
                    })
                    .collect();
                let mut sensors: Vec<usize> = d
                    .observers
                    .iter()
                    .flat_map(|o| zero_based(&o.sensors))
                    .collect();
                sensors.sort_unstable();
                sensors.dedup();
                let f2 = f2_gain(report)?;
                Ok((
                    "distributed",
                    Controller::Distributed { f2, observers },
                    sensors,
                ))
            }
            Some(d) => Err(PipelineError::bad_input(format!(
                "the distributed observers could not be designed: {}",
                why(d.reason.as_ref())
            ))),
            None => Err(PipelineError::bad_input(
                "no distributed observers were designed",
            )),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn short(approach: Loop) -> SimulateOptions {
        SimulateOptions {
            approach,
            t_end: Some(2.0),
            dt: Some(0.05),
            design: DesignOptions {
                backend: BackendChoice::Nalgebra,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    #[test]
    fn every_paper_loop_blocks_the_mode() {
        for (name, approach, want) in [
            ("paper", Loop::Auto, "output"),
            ("paper", Loop::Output, "output"),
            ("paper", Loop::Observer, "observer"),
            ("paper", Loop::Open, "open"),
            ("paper-observer", Loop::Auto, "observer"),
            ("paper-distributed", Loop::Auto, "distributed"),
        ] {
            let scenario = Scenario::builtin(name).unwrap();
            let s = simulate(&scenario, &short(approach)).unwrap();
            assert_eq!(s.approach, want);
            if want != "open" {
                assert!(
                    s.check.adversary_difference < 1e-10,
                    "{name}: {}",
                    s.check.adversary_difference
                );
            }
            assert!(s.check.open_loop_difference > 1e-4, "{name}");
        }
    }

    #[test]
    fn bad_requests_are_errors() {
        let paper = Scenario::builtin("paper").unwrap();
        let observer = Scenario::builtin("paper-observer").unwrap();
        let cases = [
            (
                &paper,
                SimulateOptions {
                    dt: Some(0.0),
                    ..short(Loop::Auto)
                },
            ),
            (
                &paper,
                SimulateOptions {
                    t_end: Some(-1.0),
                    ..short(Loop::Auto)
                },
            ),
            (
                &paper,
                SimulateOptions {
                    start: Start::Given(vec![1.0; 3]),
                    ..short(Loop::Auto)
                },
            ),
            (
                &paper,
                SimulateOptions {
                    start: Start::Given(vec![f64::NAN; 11]),
                    ..short(Loop::Auto)
                },
            ),
        ];
        for (scenario, options) in cases {
            let e = simulate(scenario, &options).unwrap_err();
            assert_eq!(e.kind(), "bad_input", "{e}");
        }
        // Output feedback cannot block the paper-observer mode (Corollary 2): the design says so.
        let e = simulate(&observer, &short(Loop::Output)).unwrap_err();
        assert_eq!(e.kind(), "infeasible", "{e}");
    }
}
