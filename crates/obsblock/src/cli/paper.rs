//! `obsblock paper`: the paper's Section IV computed end to end and printed beside the published
//! numbers (`data/example-11.json`, a copy of `shared/paper/example-11.json`), with the errata
//! explained. Exit code 2 when a published number is not reproduced to printed precision.

use std::fmt::Write as _;

use obsblock::pipeline::{Approach, DesignOptions, DesignReport, Rows, Status, design};
use obsblock_graph::Scenario;
use serde_json::{Value, json};

use super::common::{fmt_ids, print_json};
use super::{BackendChoice, CliError, CliResult, simulate};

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
    /// `computed - published`, entry by entry.
    fn differences(&self) -> Vec<f64> {
        self.published
            .iter()
            .zip(&self.computed)
            .map(|(p, c)| c - p)
            .collect()
    }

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
    let backend_name = args.backend.name();
    let report = reproduce(&published, args.backend)?;
    let all_ok = report.rows.iter().all(matches) && report.corollary2;
    if args.json {
        let rows: Vec<Value> = report
            .rows
            .iter()
            .map(|r| {
                json!({"name": r.name, "published": r.published, "computed": r.computed,
                            "difference": r.differences(), "max_abs_difference": r.max_diff(),
                            "match": matches(r), "note": r.note})
            })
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
            obsblock::pipeline::Loop::Output,
            "output-feedback",
            "output feedback, sensors {4, 5, 6, 7, 8}",
        ),
        (
            "paper-observer",
            obsblock::pipeline::Loop::Observer,
            "observer",
            "observer-based, sensors {6, 7, 8} (Figure 2)",
        ),
        (
            "paper-distributed",
            obsblock::pipeline::Loop::Distributed,
            "distributed",
            "distributed observers (Figure 3)",
        ),
    ] {
        println!("\n=== Simulation: {title} ===");
        simulate::run(simulate::Args {
            scenario: scenario.into(),
            approach,
            engine: obsblock::pipeline::Engine::Auto,
            nodes: None,
            t_end: None,
            dt: None,
            x0: Some("ramp".into()),
            out: Some(args.out.join(folder)),
            json: false,
            choice: super::design::ChoiceArgs {
                lambda_p: None,
                mode_index: None,
                block_count: None,
                block_among: None,
                blocking: None,
                sensors: None,
                direction: Default::default(),
                backend: args.backend,
                dense_flop_limit: obsblock::pipeline::DENSE_FLOP_LIMIT,
            },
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
    output_case: DesignReport,
    observer_case: DesignReport,
    distributed_case: DesignReport,
}

/// The pipeline's report of a built-in scenario, as `obsblock design NAME --approach A` gives it.
fn case(name: &str, approach: Approach, backend: BackendChoice) -> Result<DesignReport, CliError> {
    let scenario = Scenario::builtin(name)
        .ok_or_else(|| CliError::new(format!("built-in scenario `{name}` is missing")))?;
    let options = DesignOptions {
        approach,
        backend,
        ..Default::default()
    };
    design(&scenario, &options).map_err(|e| CliError::pipeline(&e))
}

fn flat(m: &Rows) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn reproduce(published: &Value, backend: BackendChoice) -> Result<Report, CliError> {
    let p = &published["published"];
    let output_case = case("paper", Approach::All, backend)?;
    let observer_case = case("paper-observer", Approach::All, backend)?;
    let distributed_case = case("paper-distributed", Approach::Distributed, backend)?;

    let mut rows = vec![Row {
        name: "lambda_p".into(),
        published: numbers(&p["lambda_p"]),
        computed: vec![output_case.blocked_mode.lambda_p.0],
        note: None,
    }];
    let vhat = output_case
        .state_feedback
        .as_ref()
        .and_then(|s| s.v_hat.as_ref())
        .map_or_else(Vec::new, |v| v.iter().map(|z| z.0).collect());
    rows.push(Row {
        name: "v_hat".into(),
        published: numbers(&p["v_hat"]),
        computed: vhat,
        note: None,
    });
    match &output_case.output_feedback {
        Some(of) if of.status == Status::Ok => {
            rows.push(Row {
                name: "Lambda_D".into(),
                published: numbers(&p["Lambda_D"]),
                computed: of.lambda_d.iter().flatten().map(|z| z.0).collect(),
                note: None,
            });
            rows.push(Row {
                name: "F1 (rows nodes 1, 2; columns sensors 4..8)".into(),
                published: numbers(&p["F1_rows_for_nodes_1_2_columns_for_sensors_4_5_6_7_8"]),
                computed: of.f1.as_ref().map_or_else(Vec::new, flat),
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
    let state = observer_case.state_feedback.as_ref();
    match state.and_then(|s| s.f2.as_ref()) {
        Some(f2) => {
            let mut printed = numbers(&p["F2_rows_for_nodes_1_2"]);
            let as_printed = printed[0];
            // Erratum: F2(1,1) is printed 0.8873; the consistent value is 0.8773.
            printed[0] = 0.8773;
            rows.push(Row {
                name: "F2 (rows nodes 1, 2)".into(),
                published: printed,
                computed: flat(f2),
                note: Some(format!(
                    "F2(1,1) printed {as_printed} in the paper; erratum: F2 has rank one (row 2 / row 1 = -0.8345 in every \
                     column) and F2(1,1) = -F2(2,2) here, so the consistent value 0.8773 is compared"
                )),
            });
        }
        None => {
            return Err(CliError::new(format!(
                "state feedback failed on the paper's example: {}",
                state.and_then(|s| s.reason.clone()).unwrap_or_default()
            )));
        }
    }
    let (corollary2, diagnosis) = match &observer_case.output_feedback {
        Some(of) if of.status == Status::Infeasible => (
            of.kind.as_deref() == Some("sensors_miss_blocked_eigenvector"),
            of.reason.clone().unwrap_or_default(),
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

fn values(xs: &[f64]) -> String {
    // Rounding noise such as -1e-16 prints as 0.0000, not -0.0000.
    let items: Vec<String> = xs
        .iter()
        .map(|&x| format!("{:.4}", if x.abs() < 5e-5 { 0.0 } else { x }))
        .collect();
    items.join(" ")
}

impl Report {
    fn text(&self, backend: &str, published: &Value) -> String {
        let mut out = String::new();
        let d = &self.output_case;
        let _ = writeln!(
            out,
            "obsblock paper: Section IV of the paper, reproduced (backend {backend})\n"
        );
        let _ = writeln!(
            out,
            "Network: {} nodes, {} undirected unit-weight edges; actuators {}, compromised {}.",
            d.nodes,
            published["edges"].as_array().map_or(0, Vec::len),
            fmt_ids(&d.actuators),
            fmt_ids(&d.compromised)
        );
        let _ = writeln!(out, "{}\n", d.blocked_mode.reason);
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
            let _ = writeln!(out, "    published   {}", values(&row.published));
            let _ = writeln!(out, "    computed    {}", values(&row.computed));
            let diffs: Vec<String> = row
                .differences()
                .iter()
                .map(|x| format!("{x:.1e}"))
                .collect();
            let _ = writeln!(out, "    difference  {}", diffs.join(" "));
            if let Some(note) = &row.note {
                let _ = writeln!(out, "    note: {note}");
            }
        }
        let _ = writeln!(
            out,
            "\nCase 1, sensors {{4, 5, 6, 7, 8}}: Algorithm 1 succeeds."
        );
        if let Some(v) = &self.output_case.verification.output_feedback {
            let _ = writeln!(
                out,
                "  Lambda_D kept to {}; ||C_A vhat|| = {:.1e}; the other six eigenvalues moved; closed loop {}.",
                v.max_eigenvalue_error
                    .map_or("(not checked)".into(), |e| format!("{e:.1e}")),
                v.adversary_residual,
                v.stability.as_deref().unwrap_or("not checked")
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
        if let Some(v) = &self.observer_case.verification.state_feedback {
            let _ = writeln!(
                out,
                "  State feedback F2 keeps all {} eigenvalues (max error {}) and every eigenvector but v_p \
                 (max residual {:.1e}); ||C_A vhat|| = {:.1e}.",
                self.observer_case.nodes,
                v.max_eigenvalue_error
                    .map_or("(not checked)".into(), |e| format!("{e:.1e}")),
                v.max_kept_residual,
                v.adversary_residual
            );
        }
        match &self.observer_case.observer {
            Some(o) if o.status == Status::Ok => {
                let _ = writeln!(
                    out,
                    "  Observer K ({}): poles -1, ..., -11 placed with largest relative error {:.1e}, ||K||_F = {:.3e}; \
                     the augmented [x; e] spectrum is the union of the two (mismatch {:.1e}).",
                    o.method.as_deref().unwrap_or(""),
                    o.max_rel_error.unwrap_or(0.0),
                    o.gain_norm.unwrap_or(0.0),
                    o.separation_max_rel_error.unwrap_or(0.0)
                );
            }
            Some(o) => {
                let _ = writeln!(
                    out,
                    "  Observer: FAILED: {}",
                    o.reason.as_deref().unwrap_or("")
                );
            }
            None => {}
        }
        let _ = writeln!(
            out,
            "\nCase 3, distributed observers (Theorem 3), C_O1 = [e_1 e_4]^T, C_O2 = [e_2 e_3]^T:"
        );
        match &self.distributed_case.distributed {
            Some(d) if d.status == Status::Ok => {
                for o in &d.observers {
                    let _ = writeln!(
                        out,
                        "  node {}: sensors {} observable (PBH margin {:.3e}); K_{} placed to {:.1e}, ||K_{}||_F = {:.3e}",
                        o.node,
                        fmt_ids(&o.sensors),
                        o.observability_margin,
                        o.node,
                        o.max_rel_error,
                        o.node,
                        o.gain_norm
                    );
                }
                let f2 = |r: &DesignReport| r.state_feedback.as_ref().and_then(|s| s.f2.clone());
                let verdict = match (f2(&self.distributed_case), f2(&self.observer_case)) {
                    (Some(a), Some(b)) if a == b => "identical to",
                    _ => "NOT identical to",
                };
                let _ = writeln!(
                    out,
                    "  controller gains {verdict} the observer-based F2, as the paper remarks; \
                     gains of order 1e6 are the price of two sensors per node and poles -1..-11 (the paper gives none)."
                );
            }
            Some(d) => {
                let _ = writeln!(out, "  FAILED: {}", d.reason.as_deref().unwrap_or(""));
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
