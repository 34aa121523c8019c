//! `obsblock robustness`: design a scenario's gain with its leak Jacobian (as `obsblock design
//! --robustness`), then perturb every edge weight by up to a relative error, many times, and show
//! how much of the blocked mode the compromised nodes see against the first-order bound.
//!
//! Prints a summary or, with `--json`, `{"design": <design report>, "monte_carlo": {...}}`; with
//! `--out DIR` writes the figure there.

use std::io::Write as _;
use std::path::Path;
use std::time::Instant;

use obsblock::graph::Scenario;
use obsblock::pipeline::{
    Approach, RobustnessOptions, RobustnessReport, RobustnessRun, robustness,
};
use obsblock::sim::figures::{LeakFigureData, robustness_figure};
use obsblock_assign::MonteCarloParams;

use super::common::{finite, load_scenario, print_json};
use super::design::ChoiceArgs;
use super::{CliError, CliResult};

/// Whose gain is held fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Held {
    /// State feedback `u = -F2 x`.
    #[default]
    State,
    /// Output feedback `u = -F1 y_O`.
    Output,
}

/// Arguments of `obsblock robustness`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (JSON or edge list) or built-in name (paper, paper-observer, paper-distributed).
    pub scenario: String,
    /// Whose gain is held fixed while the weights move.
    #[arg(long, value_enum, default_value_t)]
    pub approach: Held,
    /// Each weight becomes w (1 + eps u), u uniform in [-1, 1]; eps in (0, 1).
    #[arg(long, value_name = "EPS", default_value_t = 0.01, value_parser = finite)]
    pub relative_error: f64,
    /// How many perturbed networks (one dense eigendecomposition each, in parallel).
    #[arg(long, default_value_t = 200)]
    pub samples: usize,
    /// Seed of the draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print JSON instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write the figure (robustness.svg and .png: the leak per edge, the Monte Carlo under the
    /// first-order bound, the worst sample's simulated adversary view) into this folder.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// The design's choices, as for `obsblock design`.
    #[command(flatten)]
    pub choice: ChoiceArgs,
}

/// Run `obsblock robustness`.
pub fn run(args: Args) -> CliResult {
    let scenario = load_scenario(&args.scenario).map_err(|e| e.print_json_if(args.json))?;
    let options = RobustnessOptions {
        design: obsblock::pipeline::DesignOptions {
            approach: match args.approach {
                Held::State => Approach::State,
                Held::Output => Approach::Output,
            },
            ..args.choice.options(&args.scenario)
        },
        monte_carlo: MonteCarloParams {
            relative_error: args.relative_error,
            samples: args.samples,
            seed: args.seed,
        },
    };
    let start = Instant::now();
    let total = args.samples;
    let progress = move |done: usize| {
        if start.elapsed().as_secs_f64() > 1.0
            && (done.is_multiple_of((total / 100).max(1)) || done == total)
        {
            eprint!("\r  sampled {done}/{total} perturbed networks");
            if done == total {
                eprintln!();
            }
            let _ = std::io::stderr().flush();
        }
    };
    let run = robustness(&scenario, &options, &progress)
        .map_err(|e| CliError::from(e).print_json_if(args.json))?;
    if let Some(dir) = &args.out {
        write_figure(&run, &scenario, dir).map_err(|e| e.print_json_if(args.json))?;
    }
    if args.json {
        print_json(&run)?;
    } else {
        print!("{}", summary(&run));
        if let Some(dir) = &args.out {
            println!("  wrote {}", dir.join("robustness.svg").display());
        }
    }
    Ok(())
}

/// The section of the gain the Monte Carlo held fixed.
fn held(run: &RobustnessRun) -> Option<&RobustnessReport> {
    let r = &run.design;
    match run.monte_carlo.approach {
        Approach::Output => r.output_feedback.as_ref()?.robustness.as_ref(),
        _ => r.state_feedback.as_ref()?.robustness.as_ref(),
    }
}

/// The figure in `dir` (SVG and PNG).
fn write_figure(run: &RobustnessRun, scenario: &Scenario, dir: &Path) -> Result<(), CliError> {
    let rb = held(run).ok_or_else(|| CliError::new("the design has no robustness section"))?;
    let weights = scenario.network().weights();
    let sensitivity = rb
        .edge_sensitivities(&weights)
        .unwrap_or_else(|| vec![0.0; weights.len()]);
    let mc = &run.monte_carlo;
    let data = LeakFigureData {
        edge_sensitivity: sensitivity
            .into_iter()
            .enumerate()
            .map(|(e, s)| (e + 1, s))
            .collect(),
        observed: mc.observed.clone(),
        first_order_bound: mc.first_order_bound,
        relative_error: mc.relative_error,
        worst_view: match &mc.worst_sample_view {
            Some(v) => [&v.closed_loop, &v.open_loop]
                .map(|y| v.times.iter().copied().zip(y.iter().copied()).collect()),
            None => [Vec::new(), Vec::new()],
        },
    };
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::new(format!("cannot create {}: {e}", dir.display())))?;
    robustness_figure(&data)
        .write(dir, "robustness")
        .map_err(|e| CliError::new(format!("cannot write the robustness figure: {e}")))
}

/// The text summary.
fn summary(run: &RobustnessRun) -> String {
    let mc = &run.monte_carlo;
    let r = &run.design;
    let section = match mc.approach {
        Approach::Output => r
            .output_feedback
            .as_ref()
            .and_then(|o| o.robustness.as_ref()),
        _ => r
            .state_feedback
            .as_ref()
            .and_then(|s| s.robustness.as_ref()),
    };
    let mut out = format!(
        "obsblock robustness: {} ({} nodes), {} feedback held fixed, blocked mode {}\n",
        r.scenario,
        r.nodes,
        match mc.approach {
            Approach::Output => "output",
            _ => "state",
        },
        mc.mode
    );
    if let Some(rb) = section {
        out.push_str(&format!(
            "  first order: worst-case leak {:.4e} at node {} (per unit relative weight error)\n",
            rb.worst_case_leak, rb.worst_node
        ));
        let edges: Vec<String> = rb
            .critical_edges
            .iter()
            .take(5)
            .map(|e| format!("{}-{} ({:.3e})", e.from, e.to, e.sensitivity))
            .collect();
        out.push_str(&format!("  critical edges: {}\n", edges.join(", ")));
    }
    out.push_str(&format!(
        "  Monte Carlo: {} networks, every weight within {:.1e} relative (seed {})\n",
        mc.samples, mc.relative_error, mc.seed
    ));
    out.push_str(&format!(
        "    observed leak max_s |(C_A v)_s| / ||v||: max {:.4e}, median {:.4e}; first-order bound {:.4e}\n",
        mc.max, mc.median, mc.first_order_bound
    ));
    out.push_str(&format!(
        "    max / bound = {:.4}: {} of {} samples above the bound{}\n",
        mc.max_over_bound,
        mc.above_bound,
        mc.samples,
        if mc.above_bound > 0 {
            " (second-order terms: the error is large for a first-order view)"
        } else {
            ""
        }
    ));
    let Some(view) = &mc.worst_sample_view else {
        out.push_str("  worst sample: not simulated (see the design's warnings)\n");
        return out;
    };
    out.push_str(&format!(
        "  worst sample, simulated over T = {:.3} (5 time constants) from a unit difference along vhat:\n\
         \x20   the compromised nodes see at most {:.4e} with the controller, {:.4e} without it (ratio {:.3e});\n\
         \x20   output energy sqrt(delta^T W_T delta): {:.4e} with the controller, {:.4e} without it\n",
        view.horizon,
        view.peak,
        view.open_loop_peak,
        view.peak / view.open_loop_peak.max(f64::MIN_POSITIVE),
        view.energy,
        view.open_loop_energy
    ));
    out
}
