//! `obsblock simulate`: design a scenario's controller (the same gains as `obsblock design`), close
//! the loop, simulate it exactly in error coordinates and show what the adversary sees.
//!
//! Prints a summary (error norms at a few times, when the observers converged, the adversary
//! check) or, with `--json`, `{"t", "estimation_error_norm" (one list per observer),
//! "adversary": {"max_output_difference", "operator_output_difference", ...}, ...}`; with
//! `--out DIR` writes the trace (CSV, JSON) and the figures (SVG, PNG) there.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};
use obsblock::pipeline::{
    Approach as DesignApproach, DesignOptions, DesignReport, Engine, PipelineError, Status, design,
    matrix,
};
use obsblock_graph::{Rng, Scenario};
use obsblock_linalg::{Backend, C64};
use obsblock_sim::{
    AdversaryCheck, ClosedLoop, Controller, Gain, InitialState, LocalObserver, Network, TimeGrid,
    Trace, adversary_check, figures, real_direction, simulate_exact,
};
use serde_json::{Value, json};

use super::common::{load_scenario, print_json, scenario_label};
use super::design::ChoiceArgs;
use super::{CliError, CliResult, with_backend};

/// Which closed loop to simulate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Default)]
pub enum Approach {
    /// Distributed observers when the scenario gives local sensors, else output feedback when
    /// Algorithm 1 succeeds, else the observer-based loop.
    #[default]
    Auto,
    /// Output feedback `u = -F1 y_O`.
    Output,
    /// State feedback with a Luenberger observer, `u = -F2 xhat`.
    Observer,
    /// One observer per actuation node, `u_i = -f_i^T xhat_i`.
    Distributed,
    /// No control (what the adversary sees without the controller).
    Open,
}

/// Arguments of `obsblock simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (JSON or edge list) or built-in name (paper, paper-observer, paper-distributed).
    pub scenario: String,
    /// Which closed loop.
    #[arg(long, value_enum, default_value_t)]
    pub approach: Approach,
    /// End time (default: the scenario's, else 10).
    #[arg(long, allow_negative_numbers = true)]
    pub t_end: Option<f64>,
    /// Sample step (default: the scenario's, else 0.01).
    #[arg(long, allow_negative_numbers = true)]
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

/// Largest block system propagated exactly (the matrix exponential is dense).
const MAX_EXACT_DIM: usize = 4000;

/// Everything one simulation produced.
struct Outcome {
    approach: &'static str,
    trace: Trace,
    check: AdversaryCheck,
    eigenvalues: (Vec<C64>, Vec<C64>),
    lambda_p: C64,
}

fn initial_state(
    arg: Option<&str>,
    scenario: &Scenario,
    n: usize,
) -> Result<DVector<f64>, CliError> {
    let x = match arg {
        None => match scenario.simulation().and_then(|s| s.x0.clone()) {
            Some(x) => x,
            None => (1..=n).map(|k| k as f64).collect(),
        },
        Some("ramp") => (1..=n).map(|k| k as f64).collect(),
        Some("ones") => vec![1.0; n],
        Some("random") => {
            let mut rng = Rng::seed_from_u64(1);
            (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect()
        }
        Some(file) => {
            let text = std::fs::read_to_string(file).map_err(|e| {
                CliError::new(format!("--x0 {file}: {e}"))
                    .with_hint("give a JSON file, `random`, `ones` or `ramp`")
            })?;
            serde_json::from_str::<Vec<f64>>(&text).map_err(|e| {
                CliError::new(format!("--x0 {file}: not a JSON array of numbers ({e})"))
                    .with_hint(format!("write the initial state as [x1, x2, ..., x{n}]"))
            })?
        }
    };
    if x.len() != n {
        return Err(CliError::new(format!(
            "the initial state has {} entries but the network has {n} nodes",
            x.len()
        ))
        .with_hint("give one value per node"));
    }
    Ok(DVector::from_vec(x))
}

/// The approach to run and the design approach that provides its gains.
fn resolve(approach: Approach, scenario: &Scenario) -> (Approach, DesignApproach) {
    match approach {
        Approach::Auto if scenario.design().local_sensors.is_some() => {
            (Approach::Distributed, DesignApproach::Distributed)
        }
        Approach::Auto => (Approach::Auto, DesignApproach::All),
        Approach::Output => (Approach::Output, DesignApproach::Output),
        Approach::Observer => (Approach::Observer, DesignApproach::Observer),
        Approach::Distributed => (Approach::Distributed, DesignApproach::Distributed),
        Approach::Open => (Approach::Open, DesignApproach::State),
    }
}

/// The rank-one (or two) factors of `F2` as the simulator's gain.
fn f2_gain(report: &DesignReport) -> Result<Gain, CliError> {
    match &report.state_feedback {
        Some(s) => match (&s.factors, s.status) {
            (Some(f), Status::Ok) => Ok(Gain::LowRank {
                g: matrix(&f.left),
                w: matrix(&f.right).transpose(),
            }),
            _ => Err(CliError::new(format!(
                "state feedback could not be designed: {}",
                s.reason.as_deref().unwrap_or("")
            ))),
        },
        None => Err(CliError::new("state feedback was not designed")),
    }
}

/// The report's reason for a section that is not `ok`.
fn why(status: Option<(Status, Option<&String>)>) -> String {
    match status {
        Some((_, Some(r))) => r.clone(),
        _ => "it was not designed".into(),
    }
}

/// 1-based ids to 0-based indices.
fn zero_based(ids: &[usize]) -> Vec<usize> {
    ids.iter().map(|k| k - 1).collect()
}

/// Close the loop the approach asks for with the designed gains.
fn controller(
    approach: Approach,
    report: &DesignReport,
) -> Result<(&'static str, Controller, Vec<usize>), CliError> {
    let sensors = zero_based(&report.sensors);
    let output = report
        .output_feedback
        .as_ref()
        .filter(|o| o.status == Status::Ok)
        .and_then(|o| o.f1.as_ref());
    match approach {
        Approach::Open => Ok(("open", Controller::Open, sensors)),
        Approach::Output | Approach::Auto if output.is_some() => {
            let f1 = output.map_or_else(|| DMatrix::zeros(0, 0), matrix);
            Ok(("output", Controller::OutputFeedback { f1 }, sensors))
        }
        Approach::Output => Err(CliError::new(format!(
            "output feedback is not available: {}",
            why(report
                .output_feedback
                .as_ref()
                .map(|o| (o.status, o.reason.as_ref())))
        ))
        .with_hint("simulate the observer-based loop instead: --approach observer")),
        Approach::Observer | Approach::Auto => {
            match &report.observer {
                Some(o) if o.status == Status::Ok => {
                    let k = o.k.as_ref().map_or_else(|| DMatrix::zeros(0, 0), matrix);
                    let ctrl = Controller::ObserverBased {
                        f2: f2_gain(report)?,
                        k,
                    };
                    Ok(("observer", ctrl, sensors))
                }
                Some(o) => Err(CliError::new(format!(
                    "the observer could not be designed: {}",
                    why(Some((o.status, o.reason.as_ref())))
                ))),
                None => Err(CliError::new("no observer was designed")
                    .with_hint("give sensors in the scenario")),
            }
        }
        Approach::Distributed => match &report.distributed {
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
                Ok((
                    "distributed",
                    Controller::Distributed {
                        f2: f2_gain(report)?,
                        observers,
                    },
                    sensors,
                ))
            }
            Some(d) => Err(CliError::new(format!(
                "the distributed observers could not be designed: {}",
                why(Some((d.status, d.reason.as_ref())))
            ))),
            None => Err(CliError::new("no distributed observers were designed")),
        },
    }
}

/// The pipeline's report for the loop to simulate. The open loop needs no feasible design:
/// a report whose approaches all failed still names the mode and its open-loop eigenvector.
fn report_for(
    scenario: &Scenario,
    args: &Args,
    design_approach: DesignApproach,
) -> Result<DesignReport, CliError> {
    let options = DesignOptions {
        approach: design_approach,
        engine: Engine::Dense,
        full: true,
        ..args.choice.options(&args.scenario)
    };
    match design(scenario, &options) {
        Ok(report) => Ok(report),
        Err(PipelineError::NothingDesigned { report, .. }) if args.approach == Approach::Open => {
            Ok(*report)
        }
        Err(e) => Err(CliError::pipeline(&e)),
    }
}

fn simulate<B: Backend>(scenario: &Scenario, args: &Args) -> Result<Outcome, CliError> {
    let backend = B::default();
    let (approach, design_approach) = resolve(args.approach, scenario);
    let report = report_for(scenario, args, design_approach)?;
    let (name, ctrl, sensors) = controller(approach, &report)?;
    let plant = obsblock::plant_of(scenario)?;
    let n = plant.node_count();
    let network = Network::with_nodes(
        plant.laplacian().clone(),
        plant.actuators(),
        &sensors,
        plant.compromised(),
    )?;
    let cl = ClosedLoop::new(network, ctrl)?;
    if cl.state_dim() > MAX_EXACT_DIM {
        return Err(CliError::new(format!(
            "the closed loop has {} states; exact propagation handles up to {MAX_EXACT_DIM}",
            cl.state_dim()
        ))
        .with_hint("for large networks use the obsblock-sim library's adaptive integrator (simulate_adaptive)"));
    }
    let spec = scenario.simulation();
    let t_end = args.t_end.or(spec.and_then(|s| s.t_end)).unwrap_or(10.0);
    let dt = args.dt.or(spec.and_then(|s| s.dt)).unwrap_or(0.01);
    let grid = TimeGrid::uniform(0.0, t_end, dt)?;
    let init = InitialState::new(initial_state(args.x0.as_deref(), scenario, n)?);
    let trace = simulate_exact(&backend, &cl, &init, &grid)?;
    // The direction the adversary must not see: vhat in closed loop, v_p in the open loop.
    let blocked = &report.blocked_mode;
    let direction = match (&report.state_feedback, approach) {
        (Some(s), a) if a != Approach::Open && s.status == Status::Ok => s.v_hat.as_ref(),
        _ => blocked.v_p.as_ref(),
    };
    let direction = direction
        .ok_or_else(|| CliError::new("the report holds no eigenvector of the blocked mode"))?;
    let check = adversary_check(
        &backend,
        &cl,
        &init,
        &real_direction(&DVector::from_iterator(
            direction.len(),
            direction.iter().map(|&z| C64::from(z)),
        )),
        &grid,
    )?;
    let eigenvalues = figures::loop_eigenvalues(&backend, &cl)?;
    Ok(Outcome {
        approach: name,
        trace,
        check,
        eigenvalues,
        lambda_p: C64::from(blocked.lambda_p),
    })
}

/// Observers count as converged below this fraction of their initial error.
const CONVERGED: f64 = 1e-3;

/// Write the trace and the figures; returns the files written.
fn write_outputs(dir: &Path, o: &Outcome) -> Result<Vec<String>, CliError> {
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
        figure(
            figures::estimation_error_figure(&o.trace)?,
            "estimation-errors",
        )?;
        figure(
            figures::error_norm_figure(&o.trace)?,
            "estimation-error-norms",
        )?;
    }
    figure(figures::adversary_figure(&o.check), "adversary")?;
    let blocked = C64::new(-o.lambda_p.re, -o.lambda_p.im);
    figure(
        figures::eigenvalue_figure(&o.eigenvalues.0, &o.eigenvalues.1, Some(blocked)),
        "eigenvalues",
    )?;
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
    o: &Outcome,
    files: &[String],
    dir: Option<&Path>,
) -> String {
    let t = &o.trace;
    let mut s = format!(
        "obsblock simulate: {label}, {} loop, {} nodes, t in [0, {}] with {} samples (backend {backend}; exact propagation in error coordinates)\n",
        o.approach,
        t.nodes,
        t.t[t.t.len() - 1],
        t.samples()
    );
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
        match t.convergence_time(CONVERGED) {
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
    let scenario = load_scenario(&args.scenario)?;
    let label = scenario_label(&scenario, &args.scenario);
    let outcome = with_backend!(args.choice.backend, B => simulate::<B>(&scenario, &args)?);
    let backend_name = args.choice.backend.name();
    let files = match &args.out {
        Some(dir) => write_outputs(dir, &outcome)?,
        None => Vec::new(),
    };
    if args.json {
        print_json(&json!({
            "scenario": label,
            "approach": outcome.approach,
            "backend": backend_name,
            "t": outcome.trace.t,
            "estimation_error_norm": outcome.trace.error_norms,
            "adversary": adversary_json(&outcome.check),
            "convergence_time": outcome.trace.convergence_time(CONVERGED),
            "files": files,
        }))?;
    } else {
        print!(
            "{}",
            summary_text(&label, backend_name, &outcome, &files, args.out.as_deref())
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
            approach: Approach::Auto,
            t_end: Some(2.0),
            dt: Some(0.05),
            x0: None,
            out: None,
            json: true,
            choice: ChoiceArgs {
                lambda_p: None,
                mode_index: None,
                blocking: None,
                sensors: None,
                backend: obsblock::pipeline::BackendChoice::Nalgebra,
            },
        }
    }

    #[test]
    fn every_paper_loop_blocks_the_mode_and_writes_its_files() {
        for (scenario, approach, want) in [
            ("paper", Approach::Auto, "output"),
            ("paper", Approach::Open, "open"),
            ("paper-observer", Approach::Auto, "observer"),
            ("paper-distributed", Approach::Auto, "distributed"),
        ] {
            let a = Args {
                approach,
                ..args(scenario)
            };
            let o = simulate::<obsblock_linalg::Nalgebra>(&load_scenario(scenario).unwrap(), &a)
                .unwrap();
            assert_eq!(o.approach, want);
            if want != "open" {
                assert!(
                    o.check.adversary_difference < 1e-10,
                    "{scenario}: {}",
                    o.check.adversary_difference
                );
            }
            assert!(o.check.open_loop_difference > 1e-4);
        }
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
                t_end: Some(-1.0),
                ..args("paper")
            },
            Args {
                x0: Some("/nonexistent/x0.json".into()),
                ..args("paper")
            },
            Args {
                approach: Approach::Output,
                ..args("paper-observer")
            },
            args("no-such-scenario"),
        ];
        for a in bad {
            assert!(run(a).is_err());
        }
    }
}
