//! `obsblock paper`: the paper's Section IV computed end to end and printed beside the published
//! numbers (`data/example-11.json`, a copy of `shared/paper/example-11.json`), with the errata
//! explained. Exit code 2 when a published number is not reproduced to printed precision.

use std::fmt::Write as _;

use obsblock_assign::{InfeasibilityKind, OutputFeedbackOutcome};
use obsblock_graph::Scenario;
use obsblock_linalg::Backend;
use serde_json::{Value, json};

use super::common::{fmt_nodes, print_json};
use super::design::{Approach, DesignRun, compute};
use super::{BackendChoice, CliError, CliResult, simulate, with_backend};

/// The published example: network, node sets, printed numbers and errata.
const PUBLISHED: &str = include_str!("../../data/example-11.json");

/// Arguments of `obsblock paper`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Linear-algebra backend.
    #[arg(long, value_enum, default_value_t)]
    pub backend: BackendChoice,
    /// Print the comparison as JSON (no figures are written then).
    #[arg(long)]
    pub json: bool,
    /// Folder for the simulations' traces and figures (Figures 2 and 3, the adversary's view,
    /// eigenvalues before and after), one subfolder per loop.
    #[arg(long, default_value = "obsblock-paper-output")]
    pub out: std::path::PathBuf,
    /// Skip the simulations and figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// One published quantity against its computed value.
struct Row {
    name: String,
    published: Vec<f64>,
    computed: Vec<f64>,
    note: Option<String>,
}

impl Row {
    fn max_diff(&self) -> f64 {
        self.published
            .iter()
            .zip(&self.computed)
            .map(|(p, c)| (p - c).abs())
            .fold(0.0, f64::max)
    }
}

/// Printed precision: 4 decimals, so agreement within 5e-5 is a match (relative for large gains).
fn matches(row: &Row) -> bool {
    row.published.len() == row.computed.len()
        && row
            .published
            .iter()
            .zip(&row.computed)
            .all(|(p, c)| (p - c).abs() <= 5e-5 * p.abs().max(1.0))
}

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(numbers).collect(),
        Value::Number(x) => x.as_f64().into_iter().collect(),
        _ => Vec::new(),
    }
}

/// Run `obsblock paper`.
pub fn run(args: Args) -> CliResult {
    let published: Value = serde_json::from_str(PUBLISHED)
        .map_err(|e| CliError::new(format!("embedded example-11.json: {e}")))?;
    let backend_name = with_backend!(args.backend, B => B::NAME);
    let report = with_backend!(args.backend, B => reproduce::<B>(&published)?);
    let all_ok = report.rows.iter().all(matches) && report.corollary2;
    if args.json {
        let rows: Vec<Value> = report
            .rows
            .iter()
            .map(|r| json!({"name": r.name, "published": r.published, "computed": r.computed,
                            "max_abs_difference": r.max_diff(), "match": matches(r), "note": r.note}))
            .collect();
        print_json(&json!({"backend": backend_name, "comparisons": rows,
                           "corollary2_reproduced": report.corollary2, "all_reproduced": all_ok,
                           "errata": published["errata"]}))?;
    } else {
        print!("{}", report.text(backend_name, &published));
        if !args.no_figures {
            simulations(&args)?;
        }
    }
    if all_ok {
        Ok(())
    } else {
        Err(CliError::new(
            "some published numbers were not reproduced (see the table above)",
        ))
    }
}

/// Section IV's simulations from `x(0) = [1, 2, ..., 11]`, observers at zero: the output-feedback
/// loop, the observer-based loop (Figure 2) and the distributed loop (Figure 3), each with the
/// adversary check, traces and figures in a subfolder of `args.out`.
fn simulations(args: &Args) -> CliResult {
    for (scenario, approach, folder, title) in [
        (
            "paper",
            simulate::Approach::Output,
            "output-feedback",
            "output feedback, sensors {4, 5, 6, 7, 8}",
        ),
        (
            "paper-observer",
            simulate::Approach::Observer,
            "observer",
            "observer-based, sensors {6, 7, 8} (Figure 2)",
        ),
        (
            "paper-distributed",
            simulate::Approach::Distributed,
            "distributed",
            "distributed observers (Figure 3)",
        ),
    ] {
        println!("\n=== Simulation: {title} ===");
        simulate::run(simulate::Args {
            scenario: scenario.into(),
            approach,
            t_end: None,
            dt: None,
            x0: Some("ramp".into()),
            out: Some(args.out.join(folder)),
            json: false,
            backend: args.backend,
        })?;
    }
    let folder = std::fs::canonicalize(&args.out).unwrap_or_else(|_| args.out.clone());
    println!(
        "\nTraces and figures of Section IV are in {}",
        folder.display()
    );
    Ok(())
}

struct Report {
    rows: Vec<Row>,
    corollary2: bool,
    diagnosis: String,
    output_case: DesignRun,
    observer_case: DesignRun,
    distributed_case: DesignRun,
}

fn scenario(name: &str) -> Result<Scenario, CliError> {
    Scenario::builtin(name)
        .ok_or_else(|| CliError::new(format!("built-in scenario `{name}` is missing")))
}

fn reproduce<B: Backend>(published: &Value) -> Result<Report, CliError> {
    let p = &published["published"];
    let output_scenario = scenario("paper")?;
    let params = obsblock::design_params_of(output_scenario.design());
    let output_case = compute::<B>(&output_scenario, None, params, Approach::All)?;
    let observer_scenario = scenario("paper-observer")?;
    let params = obsblock::design_params_of(observer_scenario.design());
    let observer_case = compute::<B>(&observer_scenario, None, params, Approach::All)?;
    let distributed_scenario = scenario("paper-distributed")?;
    let params = obsblock::design_params_of(distributed_scenario.design());
    let distributed_case =
        compute::<B>(&distributed_scenario, None, params, Approach::Distributed)?;

    let mut rows = Vec::new();
    let lambda_p = output_case.design.mode.lambda.re;
    rows.push(Row {
        name: "lambda_p".into(),
        published: numbers(&p["lambda_p"]),
        computed: vec![lambda_p],
        note: None,
    });
    let vhat: Vec<f64> = output_case
        .design
        .mode
        .step
        .vhat
        .iter()
        .map(|z| z.re)
        .collect();
    rows.push(Row {
        name: "v_hat".into(),
        published: numbers(&p["v_hat"]),
        computed: vhat,
        note: None,
    });
    match &output_case.output {
        Some(Ok(OutputFeedbackOutcome::Designed(of, _))) => {
            rows.push(Row {
                name: "Lambda_D".into(),
                published: numbers(&p["Lambda_D"]),
                computed: of.lambda_d.iter().map(|z| z.re).collect(),
                note: None,
            });
            let f1: Vec<f64> = of
                .f1
                .row_iter()
                .flat_map(|r| r.iter().copied().collect::<Vec<_>>())
                .collect();
            rows.push(Row {
                name: "F1 (rows nodes 1, 2; columns sensors 4..8)".into(),
                published: numbers(&p["F1_rows_for_nodes_1_2_columns_for_sensors_4_5_6_7_8"]),
                computed: f1,
                note: None,
            });
        }
        _ => rows.push(Row {
            name: "F1".into(),
            published: vec![0.0],
            computed: vec![],
            note: Some("not designed".into()),
        }),
    }
    match &observer_case.state {
        Some(Ok(sf)) => {
            let computed: Vec<f64> = sf
                .gain
                .f2
                .row_iter()
                .flat_map(|r| r.iter().copied().collect::<Vec<_>>())
                .collect();
            let mut printed = numbers(&p["F2_rows_for_nodes_1_2"]);
            let as_printed = printed[0];
            // Erratum: F2(1,1) is printed 0.8873; the consistent value is 0.8773.
            printed[0] = 0.8773;
            rows.push(Row {
                name: "F2 (rows nodes 1, 2)".into(),
                published: printed,
                computed,
                note: Some(format!(
                    "F2(1,1) printed {as_printed} in the paper; erratum: F2 has rank one (row 2 / row 1 = -0.8345 in every \
                     column) and F2(1,1) = -F2(2,2) here, so the consistent value 0.8773 is compared"
                )),
            });
        }
        Some(Err(e)) => {
            return Err(CliError::new(format!(
                "state feedback failed on the paper's example: {e}"
            )));
        }
        None => {}
    }
    let (corollary2, diagnosis) = match &observer_case.output {
        Some(Ok(OutputFeedbackOutcome::Infeasible(why))) => (
            matches!(
                why.kind,
                InfeasibilityKind::SensorsMissBlockedEigenvector { .. }
            ),
            why.explanation.clone(),
        ),
        _ => (
            false,
            "Algorithm 1 unexpectedly succeeded with sensors {6, 7, 8}".into(),
        ),
    };
    Ok(Report {
        rows,
        corollary2,
        diagnosis,
        output_case,
        observer_case,
        distributed_case,
    })
}

impl Report {
    fn text(&self, backend: &str, published: &Value) -> String {
        let mut out = String::new();
        let d = &self.output_case.design;
        let _ = writeln!(
            out,
            "obsblock paper: Section IV of the paper, reproduced (backend {backend})\n"
        );
        let _ = writeln!(
            out,
            "Network: {} nodes, {} undirected unit-weight edges; actuators {}, compromised {}.",
            d.plant.node_count(),
            published["edges"].as_array().map_or(0, Vec::len),
            fmt_nodes(d.plant.actuators()),
            fmt_nodes(d.plant.compromised())
        );
        let _ = writeln!(out, "{}\n", d.mode.blocking.reason);
        let _ = writeln!(
            out,
            "{:<44} {:>14}  reproduced to printed precision?",
            "published quantity", "max |diff|"
        );
        for row in &self.rows {
            let _ = writeln!(
                out,
                "{:<44} {:>14.2e}  {}",
                row.name,
                row.max_diff(),
                if matches(row) { "yes" } else { "NO" }
            );
            if let Some(note) = &row.note {
                let _ = writeln!(out, "    note: {note}");
            }
        }
        let _ = writeln!(
            out,
            "\nCase 1, sensors {{4, 5, 6, 7, 8}}: Algorithm 1 succeeds."
        );
        if let Some(Ok(OutputFeedbackOutcome::Designed(_, v))) = &self.output_case.output {
            let _ = writeln!(
                out,
                "  Lambda_D kept to {:.1e}; ||C_A vhat|| = {:.1e}; the other six eigenvalues moved; closed loop {}.",
                v.max_eigenvalue_error.unwrap_or(f64::NAN),
                v.adversary_residual,
                v.stability.map_or("not checked", |s| if s.stable {
                    "stable"
                } else {
                    "UNSTABLE"
                })
            );
        }
        let _ = writeln!(
            out,
            "\nCase 2, sensors {{6, 7, 8}}: Algorithm 1 {}.",
            if self.corollary2 {
                "fails, as published"
            } else {
                "DID NOT FAIL"
            }
        );
        let _ = writeln!(out, "  diagnosis: {}", self.diagnosis);
        let _ = writeln!(
            out,
            "  erratum: the paper cites Corollary 2, whose hypothesis (every cutset node compromised) does not hold here \
             (node 6 is not compromised); the conclusion holds because any closed-loop eigenvector vanishing at \
             {{7, 9, 10, 11}} also vanishes at 8 and 6, so C_O V_h is singular for every admissible Lambda_D."
        );
        if let Some(Ok(sf)) = &self.observer_case.state {
            let v = &sf.verification;
            let _ = writeln!(
                out,
                "  State feedback F2 keeps all {} eigenvalues (max error {:.1e}) and every eigenvector but v_p \
                 (max residual {:.1e}); ||C_A vhat|| = {:.1e}.",
                self.observer_case.design.plant.node_count(),
                v.max_eigenvalue_error.unwrap_or(f64::NAN),
                v.max_kept_residual,
                v.adversary_residual
            );
        }
        match &self.observer_case.observer {
            Some(Ok(part)) => {
                let _ = writeln!(
                    out,
                    "  Observer K ({}): poles -1, ..., -11 placed with largest relative error {:.1e}, ||K|| = {:.3e}; \
                     the augmented [x; e] spectrum is the union of the two (mismatch {:.1e}).",
                    part.design.method_name(),
                    part.design.max_rel_error,
                    part.design.gain_norm,
                    part.separation.max_rel_error
                );
            }
            Some(Err(e)) => {
                let _ = writeln!(out, "  Observer: FAILED: {e}");
            }
            None => {}
        }
        let _ = writeln!(
            out,
            "\nCase 3, distributed observers (Theorem 3), C_O1 = [e_1 e_4]^T, C_O2 = [e_2 e_3]^T:"
        );
        match &self.distributed_case.distributed {
            Some(Ok(d)) => {
                for o in &d.observers {
                    let _ = writeln!(
                        out,
                        "  node {}: sensors {} observable (PBH margin {:.3e}); K_{} placed to {:.1e}, ||K_{}|| = {:.3e}",
                        o.node + 1,
                        fmt_nodes(&o.sensors),
                        o.observability.worst.margin,
                        o.node + 1,
                        o.design.max_rel_error,
                        o.node + 1,
                        o.design.gain_norm
                    );
                }
                let same = match (&self.distributed_case.state, &self.observer_case.state) {
                    (Some(Ok(a)), Some(Ok(b))) => (&a.gain.f2 - &b.gain.f2).norm(),
                    _ => f64::NAN,
                };
                let _ = writeln!(
                    out,
                    "  controller gains identical to the observer-based F2 (difference {same:.1e}), as the paper remarks; \
                     gains of order 1e6 are the price of two sensors per node and poles -1..-11 (the paper gives none)."
                );
            }
            Some(Err(e)) => {
                let _ = writeln!(out, "  FAILED: {e}");
            }
            None => {}
        }
        let ok = self.rows.iter().filter(|r| matches(r)).count();
        let _ = writeln!(
            out,
            "\n{ok} of {} published quantities reproduced to printed precision; Corollary 2 case {}.",
            self.rows.len(),
            if self.corollary2 {
                "reproduced"
            } else {
                "NOT reproduced"
            }
        );
        out
    }
}
