//! `obsblock design`: parse the flags into [`DesignOptions`], run the library's pipeline, and
//! print its report as text or as JSON (`--json`: the report's serialization, see
//! `docs/design-report.md`). No mathematics here.

use obsblock::pipeline::{
    Approach, BackendChoice, DesignOptions, DirectionChoice, Engine, Formula, ModeRequest,
    PipelineError, SparseSolver, design,
};
use obsblock_graph::Blocking;
use obsblock_linalg::C64;

use super::common::{finite, load_scenario, print_json};
use super::design_report::report_text;
use super::{CliError, CliResult};

/// The automatic choices, as `obsblock design --help` prints them (the same rules on both
/// engines; README.md, "How a design is chosen").
pub const RULES: &str = "\
Automatic choices (the same rule on both engines):
  blocked mode   the slowest simple eigenvalue of L other than the consensus mode 0
                 (of a conjugate pair, the member with positive imaginary part)
  --lambda-p X   the eigenvalue nearest X, with a warning when farther than 1e-4 * ||L||
  h              vhat closest (least squares) to the open-loop eigenvector v_p
  Lambda_D       the best-conditioned C_O V_h among the max(p + 2, h) + 3 slowest modes,
                 skipping sets whose closed loop repeats lambda_p
  blocking set   the compromised nodes with enough actuators (Theorem 1), else a minimum
                 vertex cutset (Corollaries 1 and 3)
  engine         sparse from 500 nodes when it serves the whole request, else dense
A design whose own certificate fails its tolerance is an error (exit 2), never a result.
JSON schema: docs/design-report.md.";

/// Where to block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BlockingArg {
    /// Compromised nodes if there are enough actuators (Theorem 1), else a minimum cutset.
    Auto,
    /// The compromised nodes.
    Compromised,
    /// A minimum vertex cutset (Corollaries 1 and 3; dense engine).
    Cutset,
}

/// The flags that choose a design, shared by `design` and `simulate`.
#[derive(Debug, Clone, clap::Args)]
pub struct ChoiceArgs {
    /// Block the eigenvalue of L nearest to this value (overrides the scenario). A value farther
    /// than 1e-4 * ||L|| from every eigenvalue is snapped to the nearest with a warning. Several,
    /// comma separated, are blocked at once by one state feedback.
    #[arg(
        long,
        conflicts_with = "mode_index",
        allow_negative_numbers = true,
        value_parser = finite,
        value_delimiter = ','
    )]
    pub lambda_p: Option<Vec<f64>>,
    /// Block the k-th eigenvalue of L, 1-based, ascending by real part (overrides the
    /// scenario); several, comma separated (2,5), are blocked at once by one state feedback.
    /// Default: the slowest simple eigenvalue other than the consensus mode 0.
    #[arg(long, value_delimiter = ',')]
    pub mode_index: Option<Vec<usize>>,
    /// Block this many modes, chosen for the least joint ||F2||_F among the slowest
    /// --block-among simple nonzero modes (every set when there are at most 20000, else
    /// greedily); the report ranks the best sets. Dense engine.
    #[arg(long, value_name = "K", conflicts_with_all = ["mode_index", "lambda_p"])]
    pub block_count: Option<usize>,
    /// The candidates of --block-count: the slowest M simple nonzero modes, a conjugate pair
    /// counted once (default: twice --block-count).
    #[arg(long, value_name = "M", requires = "block_count")]
    pub block_among: Option<usize>,
    /// Where to block (overrides the scenario).
    #[arg(long, value_enum)]
    pub blocking: Option<BlockingArg>,
    /// Use these sensor nodes instead of the scenario's (1-based, comma separated).
    #[arg(long, value_delimiter = ',')]
    pub sensors: Option<Vec<usize>>,
    /// How to choose the blocked eigenvector vhat when dim null(N4) > 1 (more actuators than the
    /// blocking set needs): closest to the open-loop eigenvector, or least ||F2||_F.
    #[arg(long, value_enum, default_value_t)]
    pub direction: DirectionChoice,
    /// Linear-algebra backend of the dense steps.
    #[arg(long, value_enum, default_value_t)]
    pub backend: BackendChoice,
    /// Dense steps: refuse one estimated to cost more than this many operations (estimated from
    /// the sizes before anything runs; 2e12 is about a minute here).
    #[arg(long, value_name = "OPS", default_value_t = obsblock::pipeline::DENSE_FLOP_LIMIT, value_parser = finite)]
    pub dense_flop_limit: f64,
}

impl ChoiceArgs {
    /// These flags as pipeline options (the rest at their defaults).
    pub fn options(&self, label: &str) -> DesignOptions {
        let modes: Option<Vec<ModeRequest>> = match (&self.mode_index, &self.lambda_p) {
            (Some(k), _) => Some(k.iter().map(|&k| ModeRequest::Index(k)).collect()),
            (None, Some(x)) => Some(
                x.iter()
                    .map(|&x| ModeRequest::Value(C64::new(x, 0.0)))
                    .collect(),
            ),
            (None, None) => None,
        };
        let (mode, block) = match modes {
            Some(list) if list.len() == 1 => (Some(list[0]), None),
            several => (None, several),
        };
        DesignOptions {
            backend: self.backend,
            mode,
            block,
            block_count: self.block_count,
            block_among: self.block_among,
            blocking: self.blocking.map(|b| match b {
                BlockingArg::Auto => Blocking::Auto,
                BlockingArg::Compromised => Blocking::Compromised,
                BlockingArg::Cutset => Blocking::Cutset,
            }),
            sensors: self.sensors.clone(),
            direction: self.direction,
            dense_flop_limit: self.dense_flop_limit,
            label: Some(label.to_string()),
            ..Default::default()
        }
    }
}

/// Arguments of `obsblock design`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (JSON or edge list) or built-in name (paper, paper-observer, paper-distributed).
    pub scenario: String,
    /// Print JSON instead of the report (errors too: `{"error": {"kind", "message", "hint"}}`).
    #[arg(long)]
    pub json: bool,
    /// Which designs to compute.
    #[arg(long, value_enum, default_value_t)]
    pub approach: Approach,
    #[command(flatten)]
    pub choice: ChoiceArgs,
    /// State-feedback formula.
    #[arg(long, value_enum, default_value_t)]
    pub formula: Formula,
    /// Give every entry of gains and vectors at every size (JSON: above 10000 nodes F2 and vhat
    /// are otherwise null and the low-rank factors carry the gain; text: all columns).
    #[arg(long)]
    pub full: bool,
    /// Add how fast each gain's blocking leaks when the true edge weights differ from the model's:
    /// the leak Jacobian, its worst case and the critical edges (first order).
    #[arg(long)]
    pub robustness: bool,
    /// Engine: dense (full eigendecomposition), sparse (Krylov; state and output feedback at any
    /// size), auto (sparse from 500 nodes when it serves the whole request). Same answer, other speed.
    #[arg(long, visible_alias = "engine", value_enum, default_value_t)]
    pub path: Engine,
    /// Sparse engine, directed networks: shift-invert Arnoldi and a bordered sparse LU while one
    /// factorization is estimated within this many operations (1.5e11 is about a minute here)
    /// and within the work of 1000 Arnoldi steps by products; beyond, Arnoldi and
    /// Gauss–Seidel-preconditioned GMRES with products alone, nothing factored (0: always). A mode by
    /// value needs the LU and is refused beyond the limit.
    #[arg(long, value_name = "OPS", default_value_t = obsblock_sparse::LU_FLOP_LIMIT, value_parser = finite)]
    pub lu_flop_limit: f64,
    /// Sparse engine: how to solve. Same answer, other speed.
    #[arg(long, value_enum, default_value_t)]
    pub solver: SparseSolver,
}

/// Run `obsblock design`.
pub fn run(args: Args) -> CliResult {
    let scenario = load_scenario(&args.scenario).map_err(|e| e.print_json_if(args.json))?;
    let options = DesignOptions {
        approach: args.approach,
        engine: args.path,
        formula: args.formula,
        full: args.full,
        robustness: args.robustness,
        lu_flop_limit: args.lu_flop_limit,
        solver: args.solver,
        ..args.choice.options(&args.scenario)
    };
    match design(&scenario, &options) {
        Ok(report) => {
            if args.json {
                print_json(&report)?;
            } else {
                print!("{}", report_text(&report, &scenario, args.full));
            }
            Ok(())
        }
        Err(e) => {
            if let PipelineError::NothingDesigned { report, .. } = &e {
                // The report says why each approach failed; print it whole.
                if args.json {
                    print_json(report)?;
                } else {
                    print!("{}", report_text(report, &scenario, args.full));
                }
                return Err(CliError::pipeline(&e));
            }
            Err(CliError::pipeline(&e).print_json_if(args.json))
        }
    }
}
