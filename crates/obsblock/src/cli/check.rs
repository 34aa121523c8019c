//! `obsblock check`: what a scenario allows before designing anything, rendered from the
//! library's [`CheckReport`] (`obsblock::pipeline::check`; `--json` prints its serialization).

use std::fmt::Write as _;

use obsblock::pipeline::{CheckOptions, CheckReport, Engine, PbhCheck, SparseSolver, check_with};
use obsblock::sim::figures::{ModeFeasibilityPoint, feasibility_figure};

use super::common::{finite, fmt_c, fmt_ids, load_scenario, print_json};
use super::{BackendChoice, CliError, CliResult};

/// Arguments of `obsblock check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (JSON or edge list) or built-in name.
    pub scenario: String,
    /// Print JSON instead of the report.
    #[arg(long)]
    pub json: bool,
    /// Linear-algebra backend.
    #[arg(long, value_enum, default_value_t)]
    pub backend: BackendChoice,
    /// The dense check's operation budget (2e12 is about a minute here: a 6000-node undirected
    /// or 4000-node directed network): above it `--engine auto` takes the sparse engine and
    /// `--engine dense` refuses before starting.
    #[arg(long, value_name = "OPS", default_value_t = obsblock::pipeline::DENSE_FLOP_LIMIT, value_parser = finite)]
    pub dense_flop_limit: f64,
    /// The feasibility map covers the K slowest eigenvalues, a conjugate pair in one row
    /// (default: every mode up to 200 nodes, none above; each row costs two bordered n^3
    /// solves, counted in the budget).
    #[arg(long, value_name = "K")]
    pub modes: Option<usize>,
    /// Engine: dense (the whole spectrum, up to 8000 nodes), sparse (the --slowest K slowest
    /// modes, at any size the sparse design reaches), auto (dense while its estimated cost is
    /// within --dense-flop-limit, else sparse). [possible values: auto, dense, sparse]
    #[arg(long, value_enum, default_value_t, hide_possible_values = true)]
    pub engine: Engine,
    /// Sparse engine: how many of the slowest modes to compute (their gaps and PBH margins are
    /// what the report covers).
    #[arg(long, value_name = "K", default_value_t = obsblock::pipeline::SPARSE_CHECK_MODES)]
    pub slowest: usize,
    /// Sparse engine, directed networks: shift-invert Arnoldi on a sparse LU while one
    /// factorization is estimated within this many operations (1.5e11 is about a minute
    /// here) and within the work of 1000 Arnoldi steps by products; beyond, Arnoldi by
    /// products with L alone, nothing factored (0: always).
    #[arg(long, value_name = "OPS", default_value_t = obsblock_sparse::LU_FLOP_LIMIT, value_parser = finite)]
    pub lu_flop_limit: f64,
    /// Sparse engine: how to compute the modes. Same answer, other speed.
    #[arg(long, value_enum, default_value_t)]
    pub solver: SparseSolver,
    /// Write the feasibility map's figure (feasibility.svg and feasibility.png: the gain of
    /// blocking each mode alone, and how visible each mode is today) into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
}

/// Run `obsblock check`.
pub fn run(args: Args) -> CliResult {
    let scenario = load_scenario(&args.scenario).map_err(|e| e.print_json_if(args.json))?;
    let options = CheckOptions {
        backend: args.backend,
        dense_flop_limit: args.dense_flop_limit,
        modes: args.modes,
        engine: args.engine,
        slowest: args.slowest,
        lu_flop_limit: args.lu_flop_limit,
        solver: args.solver,
    };
    let report = check_with(&scenario, &options, &args.scenario)
        .map_err(|e| CliError::pipeline(&e).print_json_if(args.json))?;
    if let Some(dir) = &args.out {
        write_figure(&report, dir).map_err(|e| e.print_json_if(args.json))?;
    }
    if args.json {
        return print_json(&report);
    }
    print!("{}", text(&report, scenario.network().edge_count()));
    if let Some(dir) = &args.out {
        println!(
            "\nThe feasibility figure is {}",
            dir.join("feasibility.svg").display()
        );
    }
    Ok(())
}

/// The feasibility map as a figure in `dir` (SVG and PNG).
fn write_figure(report: &CheckReport, dir: &std::path::Path) -> Result<(), CliError> {
    if report.feasibility.is_empty() {
        return Err(CliError::new(match report.engine.name.as_str() {
            "sparse" => {
                "the sparse check has no feasibility map (it is the dense engine's: \
                         --engine dense --modes K), so there is no figure to write"
            }
            _ => {
                "the feasibility map is empty (above 200 nodes give --modes K), so there is no \
                  figure to write"
            }
        }));
    }
    let points: Vec<ModeFeasibilityPoint> = report
        .feasibility
        .iter()
        .map(|m| ModeFeasibilityPoint {
            index: m.index,
            visibility: m.visibility,
            at_compromised: m.gain_at_compromised,
            at_cutset: m.gain_at_cutset,
        })
        .collect();
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::new(format!("cannot create {}: {e}", dir.display())))?;
    feasibility_figure(&points)
        .write(dir, "feasibility")
        .map_err(|e| CliError::new(format!("cannot write the feasibility figure: {e}")))
}

fn test_line(out: &mut String, name: &str, t: &PbhCheck, controllability: bool) {
    let verdict = match (t.passed, controllability) {
        (true, true) => "controllable",
        (true, false) => "observable",
        (false, true) => "NOT controllable",
        (false, false) => "NOT observable",
    };
    let _ = writeln!(
        out,
        "  {name:<30} {verdict:<16} worst mode lambda = {} with margin {:.3e} ({})",
        fmt_c(t.worst_mode_lambda.into()),
        t.margin,
        t.method
    );
}

fn text(r: &CheckReport, edges: usize) -> String {
    let mut out = String::new();
    let n = r.nodes;
    let _ = writeln!(
        out,
        "obsblock check: {} ({n} nodes, {edges} edges), backend {}",
        r.scenario, r.backend
    );
    let _ = writeln!(
        out,
        "  actuators {}  sensors {}  compromised {}",
        fmt_ids(&r.actuators),
        fmt_ids(&r.sensors),
        fmt_ids(&r.compromised)
    );
    let e = &r.engine;
    if e.whole_spectrum {
        let _ = writeln!(out, "  engine {} ({})", e.name, e.chosen_because);
    } else {
        let _ = writeln!(
            out,
            "  engine {} ({}): the {} slowest modes by {} ({} products or solves, largest \
             residual {:.1e}); the gaps and PBH tests below cover those modes only",
            e.name,
            e.chosen_because,
            e.modes_computed,
            e.solver,
            e.work.unwrap_or(0),
            e.max_mode_residual.unwrap_or(f64::NAN)
        );
        if e.proven_slowest < e.modes_computed {
            let _ = writeln!(
                out,
                "  (only the first {} are proven to be the slowest of the whole spectrum: a mode of \
                 small real part and large imaginary part may lie outside the window)",
                e.proven_slowest
            );
        }
    }
    if r.eigenvalues.len() <= 30 {
        let which = match e.whole_spectrum {
            true => "Eigenvalues",
            false => "Slowest eigenvalues",
        };
        let values: Vec<String> = r.eigenvalues.iter().map(|&z| fmt_c(z.into())).collect();
        let _ = writeln!(out, "\n{which} of L: {}", values.join("  "));
    }
    let relative = if r.scale > 0.0 {
        format!(
            "{:.1e} relative to ||L|| ~ {:.3}",
            r.smallest_gap / r.scale,
            r.scale
        )
    } else {
        "L = 0: the network has no edges".into()
    };
    if r.smallest_gap.is_finite() {
        let _ = writeln!(
            out,
            "Smallest eigenvalue gap {:.3e} ({relative}); {} gap(s) below 1e-8 ||L||",
            r.smallest_gap, r.gaps_below_tolerance
        );
    } else {
        let _ = writeln!(out, "One eigenvalue, so no gap ({relative})");
    }
    let _ = writeln!(
        out,
        "\nPBH tests (margin = relative distance to losing the mode; pass at >= {:.0e}):",
        r.controllability_actuators.threshold
    );
    test_line(
        &mut out,
        "controllability of (-L, B)",
        &r.controllability_actuators,
        true,
    );
    if let Some(t) = &r.observability_sensors {
        test_line(&mut out, "observability of (C_O, -L)", t, false);
    }
    test_line(
        &mut out,
        "observability of (C_A, -L)",
        &r.observability_compromised,
        false,
    );
    let _ = writeln!(
        out,
        "  (Kalman rank tests are not used: the powers of L span too many orders of magnitude.)"
    );
    let _ = writeln!(
        out,
        "\nBlocking at the compromised nodes needs q >= {} actuators (have {}).",
        r.actuators_needed_at_compromised,
        r.actuators.len()
    );
    let c = &r.cutset;
    match (&c.cut, &c.v1, &c.v2, c.actuators_needed) {
        (Some(cut), Some(v1), Some(v2), Some(need)) => {
            let _ = writeln!(
                out,
                "Minimum vertex cutset V_cut = {} between V_1 = {} and V_2 = {}: blocking there needs q >= {need}.",
                fmt_ids(cut),
                fmt_ids(v1),
                fmt_ids(v2)
            );
        }
        _ => {
            let _ = writeln!(
                out,
                "No vertex cutset: {}",
                c.reason.as_deref().unwrap_or("")
            );
        }
    }
    feasibility_text(&mut out, r);
    out
}

/// The feasibility map as a table: one row per mode (a conjugate pair once), the gain of
/// blocking it alone where it can be blocked, and a footnote per reason it cannot.
fn feasibility_text(out: &mut String, r: &CheckReport) {
    if r.feasibility.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "\nBlocking each mode alone (||F2||_F of the state feedback; visible = ||C_A v|| / ||v|| today):"
    );
    let _ = writeln!(
        out,
        "  {:>5}  {:>20}  {:>10}  {:>14}  {:>14}  output feedback",
        "mode", "lambda", "visible", "at compromised", "at cutset"
    );
    let mut notes: Vec<String> = Vec::new();
    let mut cell = |gain: Option<f64>, why: &Option<String>| match (gain, why) {
        (Some(g), _) => format!("{g:.4}"),
        (None, Some(why)) => {
            let k = notes.iter().position(|n| n == why).unwrap_or_else(|| {
                notes.push(why.clone());
                notes.len() - 1
            });
            format!("no [{}]", k + 1)
        }
        (None, None) => "no".into(),
    };
    for f in &r.feasibility {
        let compromised = cell(f.gain_at_compromised, &f.compromised_reason);
        let cutset = cell(f.gain_at_cutset, &f.cutset_reason);
        let output = match f.output_feedback_possible {
            true => "may (needs Lambda_D)".to_string(),
            false => cell(None, &f.output_feedback_reason),
        };
        let _ = writeln!(
            out,
            "  {:>5}  {:>20}  {:>10.3e}  {:>14}  {:>14}  {output}",
            f.index,
            fmt_c(f.lambda.into()),
            f.visibility,
            compromised,
            cutset
        );
    }
    for (k, why) in notes.iter().enumerate() {
        let _ = writeln!(out, "  [{}] {why}", k + 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_feasibility_figure_is_written_or_refused_when_empty() {
        let paper = obsblock::graph::Scenario::builtin("paper").expect("built-in");
        let options = CheckOptions::default();
        let mut report = check_with(&paper, &options, "paper").expect("check");
        let dir = std::env::temp_dir().join("obsblock-check-figure-test");
        write_figure(&report, &dir).expect("figure");
        let png = std::fs::read(dir.join("feasibility.png")).expect("png");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg = std::fs::read_to_string(dir.join("feasibility.svg")).expect("svg");
        assert!(svg.contains("at a minimum cutset") && svg.trim_end().ends_with("</svg>"));
        report.feasibility.clear();
        let err = write_figure(&report, &dir).expect_err("empty map");
        assert!(err.to_string().contains("--modes K"), "{err}");
    }
}
