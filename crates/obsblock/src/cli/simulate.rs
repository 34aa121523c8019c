//! `obsblock simulate`: design a scenario's controller (the same gains as `obsblock design`), close
//! the loop, simulate it (exactly in error coordinates on the dense engine, adaptively over the
//! sparse Laplacian on the sparse one) and show what the adversary sees.
//!
//! Prints a summary (error norms at a few times, when the observers converged, the adversary
//! check) or, with `--json`, `{"t", "estimation_error_norm" (one list per observer),
//! "adversary": {"max_output_difference", "operator_output_difference", ...}, "engine": {...},
//! "state_nodes", ...}`; with `--out DIR` writes the trace (CSV, JSON) and the figures (SVG,
//! PNG) there.

use std::path::{Path, PathBuf};

use obsblock::pipeline::{Engine, Loop, SimulateOptions, Simulation, Start, simulate};
use obsblock_linalg::C64;
use obsblock_sim::{AdversaryCheck, figures};
use serde_json::{Value, json};

use super::common::{finite, load_scenario, print_json};
use super::design::ChoiceArgs;
use super::{CliError, CliResult};

/// Arguments of `obsblock simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (JSON or edge list) or built-in name (paper, paper-observer, paper-distributed).
    pub scenario: String,
    /// Which closed loop: auto (distributed observers when the scenario gives local sensors,
    /// else output feedback when Algorithm 1 succeeds, else the observer-based loop when there
    /// is one, else state feedback), output, state (u = -F2 x), observer, distributed, open (no
    /// control).
    #[arg(long, value_enum, default_value_t)]
    pub approach: Loop,
    /// Engine: dense (exact propagation in error coordinates, every loop, up to 4000 states),
    /// sparse (the sparse design and adaptive integration over the sparse Laplacian, output or
    /// state feedback at any size), auto (dense while the loop has observers or exact
    /// propagation fits 4000 states and the budget, else sparse). [possible values: auto,
    /// dense, sparse]
    #[arg(long, value_enum, default_value_t, hide_possible_values = true)]
    pub engine: Engine,
    /// Nodes (1-based, comma-separated) whose states the trace keeps (default: every node on
    /// the dense engine; on the sparse engine the compromised, actuated and sensed nodes and 8
    /// more spread over the network).
    #[arg(long, value_delimiter = ',')]
    pub nodes: Option<Vec<usize>>,
    /// End time (default: the scenario's, else 10).
    #[arg(long, allow_negative_numbers = true, value_parser = finite)]
    pub t_end: Option<f64>,
    /// Sample step (default: the scenario's, else 0.01).
    #[arg(long, allow_negative_numbers = true, value_parser = finite)]
    pub dt: Option<f64>,
    /// Initial state: a JSON file with an array of n numbers, `random` (seeded, in [-1, 1]),
    /// `ones`, or `ramp` (1, 2, ..., n, the paper's choice; the default unless the scenario gives one).
    #[arg(long)]
    pub x0: Option<String>,
    /// Write trace.csv, trace.json and the figures (SVG and PNG) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print JSON instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// The design's choices, as for `obsblock design`.
    #[command(flatten)]
    pub choice: ChoiceArgs,
}

/// `--x0` as the library's initial-state choice (a file is read here).
fn start(arg: Option<&str>) -> Result<Start, CliError> {
    Ok(match arg {
        None => Start::Scenario,
        Some("ramp") => Start::Ramp,
        Some("ones") => Start::Ones,
        Some("random") => Start::Random,
        Some(file) => {
            let text = std::fs::read_to_string(file).map_err(|e| {
                CliError::new(format!("--x0 {file}: {e}"))
                    .with_hint("give a JSON file, `random`, `ones` or `ramp`")
            })?;
            let x = serde_json::from_str::<Vec<f64>>(&text).map_err(|e| {
                CliError::new(format!("--x0 {file}: not a JSON array of numbers ({e})"))
                    .with_hint("write the initial state as [x1, x2, ..., xn]")
            })?;
            Start::Given(x)
        }
    })
}

/// Write the trace and the figures; returns the files written.
fn write_outputs(dir: &Path, o: &Simulation) -> Result<Vec<String>, CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::new(format!("cannot create {}: {e}", dir.display())))?;
    o.trace.write_csv(&dir.join("trace.csv"))?;
    o.trace.write_json(&dir.join("trace.json"))?;
    let mut files = vec!["trace.csv".to_string(), "trace.json".to_string()];
    let mut figure = |fig: obsblock_sim::plot::Figure, stem: &str| -> Result<(), CliError> {
        fig.write(dir, stem)?;
        files.push(format!("{stem}.svg"));
        files.push(format!("{stem}.png"));
        Ok(())
    };
    figure(figures::state_figure(&o.trace)?, "states")?;
    if o.trace.observers() > 0 {
        if o.trace.estimates(0).is_some() {
            figure(
                figures::estimation_error_figure(&o.trace)?,
                "estimation-errors",
            )?;
        }
        figure(
            figures::error_norm_figure(&o.trace)?,
            "estimation-error-norms",
        )?;
    }
    figure(figures::adversary_figure(&o.check), "adversary")?;
    if let Some((open, closed)) = &o.eigenvalues {
        let blocked = C64::new(-o.lambda_p.re, -o.lambda_p.im);
        figure(
            figures::eigenvalue_figure(open, closed, Some(blocked)),
            "eigenvalues",
        )?;
    }
    Ok(files)
}

fn adversary_json(c: &AdversaryCheck) -> Value {
    json!({
        "max_output_difference": c.adversary_difference,
        "operator_output_difference": c.operator_difference,
        "state_difference": c.state_difference,
        "open_loop_output_difference": c.open_loop_difference,
        "shift": c.shift,
    })
}

fn summary_text(
    label: &str,
    backend: &str,
    o: &Simulation,
    files: &[String],
    dir: Option<&Path>,
) -> String {
    let t = &o.trace;
    let e = &o.engine;
    let how = match (e.steps, e.products, e.rtol) {
        (Some(steps), Some(products), Some(rtol)) => format!(
            "sparse engine; adaptive Dormand-Prince, rtol {rtol:.0e}: {steps} steps, {products} \
             sparse products over the four runs"
        ),
        _ => format!("backend {backend}; exact propagation in error coordinates"),
    };
    let mut s = format!(
        "obsblock simulate: {label}, {} loop, {} nodes, t in [0, {}] with {} samples ({how})\n  engine {} ({})\n",
        o.approach,
        t.nodes,
        t.t[t.t.len() - 1],
        t.samples(),
        e.name,
        e.chosen_because,
    );
    if !t.has_all_states() && !t.state_nodes.is_empty() {
        let ids: Vec<String> = t.state_nodes.iter().map(|k| (k + 1).to_string()).collect();
        s.push_str(&format!(
            "  the trace keeps the states of nodes {}\n",
            ids.join(", ")
        ));
    }
    if t.observers() > 0 {
        s.push_str("\nestimation error ||e_i(t)||:\n");
        let picks: Vec<usize> = [0.0, 0.1, 0.25, 0.5, 1.0]
            .iter()
            .map(|f| ((t.samples() - 1) as f64 * f).round() as usize)
            .collect();
        for (i, e) in t.error_norms.iter().enumerate() {
            let cells: Vec<String> = picks
                .iter()
                .map(|&k| format!("t={:.3}: {:.3e}", t.t[k], e[k]))
                .collect();
            s.push_str(&format!("  observer {}: {}\n", i + 1, cells.join("  ")));
        }
        match o.convergence_time() {
            Some(tc) => s.push_str(&format!(
                "  every observer below 1e-3 of its initial error from t = {tc:.3}\n"
            )),
            None => s.push_str(
                "  the observers have not converged to 1e-3 of their initial error by the end\n",
            ),
        }
    }
    let c = &o.check;
    s.push_str(&format!(
        "\nadversary check (two initial states {:.4} vhat apart, observers shifted alike):\n  compromised outputs y_A differ by {:.2e} (relative){}\n  operator's outputs y_O differ by {:.2e}; the states by {:.2e}\n  open loop: y_A differ by {:.2e}{}\n",
        c.shift,
        c.adversary_difference,
        if c.adversary_difference < 1e-10 { ": indistinguishable (rounding level)" } else { "" },
        c.operator_difference,
        c.state_difference,
        c.open_loop_difference,
        if c.open_loop_difference > 1e-5 { ": the adversary tells them apart without the controller" } else { "" },
    ));
    if let Some(d) = dir {
        s.push_str(&format!(
            "\nwrote {} files to {}: {}\n",
            files.len(),
            d.display(),
            files.join(", ")
        ));
    }
    s
}

/// Run `obsblock simulate`.
pub fn run(args: Args) -> CliResult {
    let fail = |e: obsblock::pipeline::PipelineError| CliError::pipeline(&e);
    let scenario = load_scenario(&args.scenario)?;
    let options = SimulateOptions {
        approach: args.approach,
        design: obsblock::pipeline::DesignOptions {
            engine: args.engine,
            ..args.choice.options(&args.scenario)
        },
        t_end: args.t_end,
        dt: args.dt,
        start: start(args.x0.as_deref())?,
        nodes: args.nodes,
    };
    let outcome = simulate(&scenario, &options).map_err(fail)?;
    let backend_name = args.choice.backend.name();
    let files = match &args.out {
        Some(dir) => write_outputs(dir, &outcome)?,
        None => Vec::new(),
    };
    if args.json {
        print_json(&json!({
            "scenario": outcome.report.scenario,
            "approach": outcome.approach,
            "backend": backend_name,
            "t": outcome.trace.t,
            "estimation_error_norm": outcome.trace.error_norms,
            "adversary": adversary_json(&outcome.check),
            "engine": outcome.engine,
            "state_nodes": outcome.trace.state_nodes.iter().map(|k| k + 1).collect::<Vec<_>>(),
            "convergence_time": outcome.convergence_time(),
            "files": files,
        }))?;
    } else {
        print!(
            "{}",
            summary_text(
                &outcome.report.scenario,
                backend_name,
                &outcome,
                &files,
                args.out.as_deref()
            )
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(scenario: &str) -> Args {
        Args {
            scenario: scenario.into(),
            approach: Loop::Auto,
            engine: Engine::Auto,
            nodes: None,
            t_end: Some(2.0),
            dt: Some(0.05),
            x0: None,
            out: None,
            json: true,
            choice: ChoiceArgs {
                lambda_p: None,
                mode_index: None,
                block_count: None,
                block_among: None,
                blocking: None,
                sensors: None,
                direction: Default::default(),
                backend: obsblock::pipeline::BackendChoice::Nalgebra,
                dense_flop_limit: obsblock::pipeline::DENSE_FLOP_LIMIT,
            },
        }
    }

    #[test]
    fn writes_the_trace_and_every_figure() {
        let dir = std::env::temp_dir().join("obsblock-simulate-cli-test");
        let a = Args {
            out: Some(dir.clone()),
            ..args("paper-distributed")
        };
        run(a).unwrap();
        for f in [
            "trace.csv",
            "trace.json",
            "estimation-errors.png",
            "adversary.svg",
            "eigenvalues.png",
        ] {
            assert!(dir.join(f).exists(), "{f}");
        }
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let bad = [
            Args {
                dt: Some(0.0),
                ..args("paper")
            },
            Args {
                x0: Some("/nonexistent/x0.json".into()),
                ..args("paper")
            },
            args("no-such-scenario"),
        ];
        for a in bad {
            assert!(run(a).is_err());
        }
    }
}
