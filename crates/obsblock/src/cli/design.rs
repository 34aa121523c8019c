//! `obsblock design`: observability-blocking controllers for a scenario, with their verification,
//! as a readable report or as JSON (`--json`; the keys are a contract, see README).

use obsblock_assign::{
    BlockingDesign, BlockingRule, DesignError, DesignParams, GainFormula, ModeChoice,
    OutputFeedbackOutcome, StateFeedbackDesign,
};
use obsblock_graph::Scenario;
use obsblock_linalg::{Backend, C64};
use obsblock_observer::{
    DistributedDesign, ObserverDesign, PlaceParams, SeparationReport, distributed_observers,
    local_sensors, observer_gain, separation_check,
};

use super::common::{load_scenario, print_json, scenario_label};
use super::design_report::{report_json, report_text};
use super::{BackendChoice, CliError, CliResult, with_backend};

/// Which designs to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Default)]
pub enum Approach {
    /// Output feedback `u = -F1 y_O` (Algorithm 1).
    Output,
    /// State feedback `u = -F2 x` alone.
    State,
    /// State feedback with a Luenberger observer, `u = -F2 xhat` (Theorem 2).
    Observer,
    /// State feedback with one local observer per actuation node (Theorem 3).
    Distributed,
    /// Output feedback, state feedback, the observer (when there are sensors) and the distributed
    /// observers (when the scenario gives local sensors).
    #[default]
    All,
}

impl Approach {
    fn output(self) -> bool {
        matches!(self, Self::Output | Self::All)
    }
    fn state(self) -> bool {
        !matches!(self, Self::Output)
    }
}

/// An observer-based design: the observer gain and the separation check.
pub struct ObserverPart {
    pub design: ObserverDesign,
    pub separation: SeparationReport,
}

/// Where to block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BlockingArg {
    /// Compromised nodes if there are enough actuators, else a minimum cutset.
    Auto,
    /// The compromised nodes.
    Compromised,
    /// A minimum vertex cutset.
    Cutset,
}

/// Which state-feedback formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Default)]
pub enum FormulaArg {
    /// `F2 = g w_p^T / (w_p^T vhat)` (rank one; rank two for a complex pair).
    #[default]
    LowRank,
    /// `B F2 = V' Lambda V'^{-1} - L` (needs every eigenvector; for cross-checks).
    Full,
}

/// Arguments of `obsblock design`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (JSON or edge list) or built-in name (paper, paper-observer, paper-distributed).
    pub scenario: String,
    /// Print JSON instead of the report.
    #[arg(long)]
    pub json: bool,
    /// Linear-algebra backend.
    #[arg(long, value_enum, default_value_t)]
    pub backend: BackendChoice,
    /// Which designs to compute.
    #[arg(long, value_enum, default_value_t)]
    pub approach: Approach,
    /// Block the eigenvalue of L nearest to this value (overrides the scenario).
    #[arg(long, conflicts_with = "mode_index", allow_negative_numbers = true)]
    pub lambda_p: Option<f64>,
    /// Block the k-th eigenvalue of L, 1-based, ascending by real part (overrides the scenario).
    #[arg(long)]
    pub mode_index: Option<usize>,
    /// Where to block (overrides the scenario).
    #[arg(long, value_enum)]
    pub blocking: Option<BlockingArg>,
    /// State-feedback formula.
    #[arg(long, value_enum, default_value_t)]
    pub formula: FormulaArg,
    /// Use these sensor nodes instead of the scenario's (1-based, comma separated).
    #[arg(long, value_delimiter = ',')]
    pub sensors: Option<Vec<usize>>,
    /// Print every column of wide gain matrices.
    #[arg(long)]
    pub full: bool,
    /// Design path: dense, sparse (large networks; state and output feedback), auto (the default: sparse from 3000 nodes).
    #[arg(long, value_enum, default_value_t)]
    pub path: design_sparse::PathChoice,
    /// Sparse path, directed networks: refuse when one LU factorization would cost more than
    /// this many operations (estimated before factoring; 1.5e11 is about a minute here).
    #[arg(long, value_name = "OPS", default_value_t = obsblock_sparse::LU_FLOP_LIMIT)]
    pub lu_flop_limit: f64,
}

#[path = "design_sparse.rs"]
mod design_sparse;

/// A computed design: the shared part and each approach asked for.
pub struct DesignRun {
    pub design: BlockingDesign,
    pub state: Option<Result<StateFeedbackDesign, DesignError>>,
    pub output: Option<Result<OutputFeedbackOutcome, DesignError>>,
    pub observer: Option<Result<ObserverPart, String>>,
    pub distributed: Option<Result<DistributedDesign, String>>,
    pub approach: Approach,
}

impl DesignRun {
    /// Whether at least one approach produced a gain.
    /// Whether at least one requested approach produced a verified design.
    pub fn any_designed(&self) -> bool {
        let state = matches!(self.state, Some(Ok(_)));
        let output = matches!(self.output, Some(Ok(OutputFeedbackOutcome::Designed(..))));
        match self.approach {
            Approach::Observer => state && matches!(self.observer, Some(Ok(_))),
            Approach::Distributed => state && matches!(self.distributed, Some(Ok(_))),
            _ => state || output,
        }
    }
}

/// Settings from the scenario, overridden by the command line.
pub fn params_for(scenario: &Scenario, args: &Args) -> Result<DesignParams, CliError> {
    let mut params = obsblock::design_params_of(scenario.design());
    if let Some(x) = args.lambda_p {
        params.mode = ModeChoice::Nearest(C64::new(x, 0.0));
    }
    if let Some(k) = args.mode_index {
        if k == 0 {
            return Err(CliError::new(
                "--mode-index is 1-based: give 1 for the smallest eigenvalue",
            ));
        }
        params.mode = ModeChoice::Index(k - 1);
    }
    if let Some(b) = args.blocking {
        params.blocking = match b {
            BlockingArg::Auto => BlockingRule::Auto,
            BlockingArg::Compromised => BlockingRule::Compromised,
            BlockingArg::Cutset => BlockingRule::Cutset,
        };
    }
    params.formula = match args.formula {
        FormulaArg::LowRank => GainFormula::LowRank,
        FormulaArg::Full => GainFormula::Full,
    };
    Ok(params)
}

/// Run the shared part and the approaches asked for on backend `B`.
pub fn compute<B: Backend>(
    scenario: &Scenario,
    sensors: Option<&[usize]>,
    params: DesignParams,
    approach: Approach,
) -> Result<DesignRun, CliError> {
    let backend = B::default();
    let mut plant = obsblock::plant_of(scenario)?;
    if let Some(s) = sensors {
        let n = plant.node_count();
        if let Some(&bad) = s.iter().find(|&&k| k == 0 || k > n) {
            return Err(CliError::new(format!(
                "--sensors: node {bad} is out of range 1..={n}"
            )));
        }
        plant = plant.with_sensors(s.iter().map(|k| k - 1).collect())?;
    }
    let design = BlockingDesign::new(&backend, plant, &params)?;
    let state = approach
        .state()
        .then(|| design.state_feedback(&backend, &params));
    let output = approach
        .output()
        .then(|| design.output_feedback(&backend, &params));
    let spec = scenario.design();
    let poles = spec.observer_poles.as_deref();
    let f2 = match &state {
        Some(Ok(sf)) => Some(&sf.gain.f2),
        _ => None,
    };
    let plant = &design.plant;
    let place = PlaceParams::default();
    let wants_observer = approach == Approach::Observer
        || (approach == Approach::All && !plant.sensors().is_empty());
    let observer = match (wants_observer, f2) {
        (false, _) => None,
        (true, None) => Some(Err(MISSING_F2.to_string())),
        (true, Some(f2)) => Some(observer_part(&backend, plant, f2, poles, &place)),
    };
    let wants_distributed = approach == Approach::Distributed
        || (approach == Approach::All && spec.local_sensors.is_some());
    let distributed = match (wants_distributed, f2) {
        (false, _) => None,
        (true, None) => Some(Err(MISSING_F2.to_string())),
        (true, Some(f2)) => {
            // Local sensors from the scenario, the default (itself and its in-neighbours) elsewhere.
            let sets: Option<Vec<Vec<usize>>> = spec.local_sensors.as_ref().map(|given| {
                let l = plant.laplacian();
                plant
                    .actuators()
                    .iter()
                    .map(|a| {
                        given
                            .get(a)
                            .cloned()
                            .unwrap_or_else(|| local_sensors(l, *a))
                    })
                    .collect()
            });
            let result = distributed_observers(
                &backend,
                plant.laplacian(),
                plant.actuators(),
                f2,
                sets.as_deref(),
                poles,
                &place,
            );
            Some(result.map_err(|e| e.to_string()))
        }
    };
    Ok(DesignRun {
        design,
        state,
        output,
        observer,
        distributed,
        approach,
    })
}

/// Why an observer-based approach has no result when state feedback failed.
const MISSING_F2: &str = "needs the state-feedback gain F2, which could not be designed";

/// The Luenberger observer for the plant's sensors and the separation check with `F2`.
fn observer_part<B: Backend>(
    backend: &B,
    plant: &obsblock_assign::Plant,
    f2: &nalgebra::DMatrix<f64>,
    poles: Option<&[C64]>,
    place: &PlaceParams,
) -> Result<ObserverPart, String> {
    if plant.sensors().is_empty() {
        return Err("no sensors are given; an observer needs at least one".into());
    }
    let c_o = plant.sensor_matrix();
    let design =
        observer_gain(backend, plant.laplacian(), &c_o, poles, place).map_err(|e| e.to_string())?;
    let separation = separation_check(
        backend,
        plant.laplacian(),
        &plant.input_matrix(),
        f2,
        &design.k,
        &c_o,
    )
    .map_err(|e| e.to_string())?;
    Ok(ObserverPart { design, separation })
}

/// Run `obsblock design`.
pub fn run(args: Args) -> CliResult {
    let scenario = load_scenario(&args.scenario)?;
    if let Some(done) = design_sparse::run_if_sparse(&scenario, &args) {
        return done;
    }
    let params = params_for(&scenario, &args)?;
    let label = scenario_label(&scenario, &args.scenario);
    let run = with_backend!(args.backend, B => compute::<B>(&scenario, args.sensors.as_deref(), params, args.approach)?);
    let backend_name = with_backend!(args.backend, B => B::NAME);
    if args.json {
        print_json(&report_json(&label, backend_name, &scenario, &run))?;
    } else {
        print!(
            "{}",
            report_text(&label, backend_name, &scenario, &run, args.full)
        );
    }
    if run.any_designed() {
        Ok(())
    } else {
        Err(CliError::new(format!(
            "no approach could be designed: {}",
            failure_reasons(&run)
        ))
        .with_hint("see `obsblock check` for controllability, observability and the cutset"))
    }
}

/// The reasons every approach failed, in one line.
pub fn failure_reasons(run: &DesignRun) -> String {
    let mut reasons = Vec::new();
    if let Some(Err(e)) = &run.state {
        reasons.push(format!("state feedback: {e}"));
    }
    match &run.output {
        Some(Err(e)) => reasons.push(format!("output feedback: {e}")),
        Some(Ok(OutputFeedbackOutcome::Infeasible(why))) => {
            reasons.push(format!("output feedback: {}", why.explanation))
        }
        _ => {}
    }
    reasons.join("; ")
}
