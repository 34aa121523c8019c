//! `obsblock design`: observability-blocking controllers for a scenario, with their verification,
//! as a readable report or as JSON (`--json`; the keys are a contract, see README).

use obsblock_assign::{
    BlockingDesign, BlockingRule, DesignError, DesignParams, GainFormula, ModeChoice,
    OutputFeedbackOutcome, StateFeedbackDesign,
};
use obsblock_graph::Scenario;
use obsblock_linalg::{Backend, C64};

use super::common::{load_scenario, print_json, scenario_label};
use super::design_report::{report_json, report_text};
use super::{BackendChoice, CliError, CliResult, with_backend};

/// Which designs to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Default)]
pub enum Approach {
    /// Output feedback `u = -F1 y_O` (Algorithm 1).
    Output,
    /// State feedback `u = -F2 x` (used with an observer: `u = -F2 xhat`).
    State,
    /// Both.
    #[default]
    All,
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
}

/// A computed design: the shared part and each approach asked for.
pub struct DesignRun {
    pub design: BlockingDesign,
    pub state: Option<Result<StateFeedbackDesign, DesignError>>,
    pub output: Option<Result<OutputFeedbackOutcome, DesignError>>,
}

impl DesignRun {
    /// Whether at least one approach produced a gain.
    pub fn any_designed(&self) -> bool {
        matches!(self.state, Some(Ok(_)))
            || matches!(self.output, Some(Ok(OutputFeedbackOutcome::Designed(..))))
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
    let state = matches!(approach, Approach::State | Approach::All)
        .then(|| design.state_feedback(&backend, &params));
    let output = matches!(approach, Approach::Output | Approach::All)
        .then(|| design.output_feedback(&backend, &params));
    Ok(DesignRun {
        design,
        state,
        output,
    })
}

/// Run `obsblock design`.
pub fn run(args: Args) -> CliResult {
    let scenario = load_scenario(&args.scenario)?;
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
