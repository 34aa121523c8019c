//! `obsblock check`: what a scenario allows before designing anything: the spectrum and its
//! gaps, controllability of `(-L, B)`, observability of `(C_O, -L)` and `(C_A, -L)` by PBH tests
//! with margins (not Kalman rank tests, which are numerically meaningless here), and the minimum
//! vertex cutset between the actuators and the compromised nodes.

use obsblock_assign::Modes;
use std::fmt::Write as _;

use nalgebra::DMatrix;
use obsblock_assign::{Spectrum, actuators_needed};
use obsblock_graph::{Cutset, minimum_vertex_cutset};
use obsblock_linalg::{Backend, C64};
use obsblock_observer::pbh::{PbhReport, controllability_margins, observability_margins};
use serde_json::{Value, json};

use super::common::{
    c_json, cs_json, fmt_c, fmt_nodes, load_scenario, nodes_json, print_json, scenario_label,
};
use super::{BackendChoice, CliResult, with_backend};

/// Above this size the PBH margins come from the eigenvectors (`||B^T w_i||`, `||C v_i||`, one
/// eigendecomposition) instead of one SVD per mode (`O(n^4)`); both are exact PBH tests at simple
/// eigenvalues.
const SVD_PBH_LIMIT: usize = 200;

/// A margin below this counts as failing (relative; see `obsblock_observer::pbh`).
const MARGIN_THRESHOLD: f64 = 1e-8;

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
}

/// One PBH test, summarised.
struct Test {
    name: &'static str,
    passed: bool,
    worst: C64,
    margin: f64,
    method: &'static str,
}

impl Test {
    fn from_report(name: &'static str, r: &PbhReport) -> Self {
        Self {
            name,
            passed: r.passed,
            worst: -r.worst.mode,
            margin: r.worst.margin,
            method: "svd",
        }
    }

    fn json(&self) -> Value {
        json!({"passed": self.passed, "worst_mode_lambda": c_json(self.worst), "margin": self.margin,
               "threshold": MARGIN_THRESHOLD, "method": self.method})
    }
}

/// Modal PBH margins: min over modes of `||S x_i||` for unit eigenvectors `x_i` (columns).
fn modal_test(name: &'static str, values: &[C64], vectors: &DMatrix<C64>, nodes: &[usize]) -> Test {
    let mut worst = (f64::INFINITY, C64::new(0.0, 0.0));
    for (i, &z) in values.iter().enumerate() {
        let m = nodes
            .iter()
            .map(|&k| vectors[(k, i)].norm_sqr())
            .sum::<f64>()
            .sqrt();
        if m < worst.0 {
            worst = (m, z);
        }
    }
    Test {
        name,
        passed: worst.0 >= MARGIN_THRESHOLD,
        worst: worst.1,
        margin: worst.0,
        method: "modal",
    }
}

/// Run `obsblock check`.
pub fn run(args: Args) -> CliResult {
    let scenario = load_scenario(&args.scenario)?;
    let label = scenario_label(&scenario, &args.scenario);
    let plant = obsblock::plant_of(&scenario)?;
    let (spectrum, tests, backend_name) = with_backend!(args.backend, B => {
        let backend = B::default();
        let spectrum = Spectrum::compute(&backend, &plant)?;
        let n = plant.node_count();
        let tests = if n <= SVD_PBH_LIMIT {
            let a = -plant.laplacian();
            let mut tests = vec![Test::from_report("controllability of (-L, B)", &controllability_margins(&backend, &a, &plant.input_matrix())?)];
            if !plant.sensors().is_empty() {
                tests.push(Test::from_report("observability of (C_O, -L)", &observability_margins(&backend, &a, &plant.sensor_matrix())?));
            }
            tests.push(Test::from_report("observability of (C_A, -L)", &observability_margins(&backend, &a, &plant.adversary_matrix())?));
            tests
        } else {
            let mut tests = vec![modal_test("controllability of (-L, B)", &spectrum.values, &spectrum.left, plant.actuators())];
            if !plant.sensors().is_empty() {
                tests.push(modal_test("observability of (C_O, -L)", &spectrum.values, &spectrum.right, plant.sensors()));
            }
            tests.push(modal_test("observability of (C_A, -L)", &spectrum.values, &spectrum.right, plant.compromised()));
            tests
        };
        (spectrum, tests, B::NAME)
    });
    let cutset = minimum_vertex_cutset(scenario.network(), plant.actuators(), plant.compromised());
    let gaps: Vec<f64> = (0..spectrum.len()).map(|i| spectrum.gap(i)).collect();
    let smallest_gap = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    let scale = plant.scale();
    let complex = spectrum.values.iter().any(|z| z.im != 0.0);
    let need_compromised = actuators_needed(plant.compromised().len(), complex);
    if args.json {
        let cut = match &cutset {
            Ok(c) => cutset_json(c, complex),
            Err(e) => json!({"exists": false, "reason": e.to_string()}),
        };
        let mut value = json!({
            "scenario": label, "backend": backend_name, "nodes": plant.node_count(),
            "eigenvalues": cs_json(spectrum.values.iter()),
            "smallest_gap": smallest_gap, "scale": scale,
            "gaps_below_1e-8_scale": gaps.iter().filter(|&&g| g < 1e-8 * scale).count(),
            "actuators": nodes_json(plant.actuators()), "sensors": nodes_json(plant.sensors()),
            "compromised": nodes_json(plant.compromised()),
            "actuators_needed_at_compromised": need_compromised,
            "cutset": cut,
        });
        for t in &tests {
            let key = t.name.split(' ').next().unwrap_or("test").to_string();
            let who = if t.name.contains("C_O") {
                "sensors"
            } else if t.name.contains("C_A") {
                "compromised"
            } else {
                "actuators"
            };
            value[format!("{key}_{who}")] = t.json();
        }
        return print_json(&value);
    }
    let mut out = String::new();
    let n = plant.node_count();
    let _ = writeln!(
        out,
        "obsblock check: {label} ({n} nodes, {} edges), backend {backend_name}",
        scenario.network().edge_count()
    );
    let _ = writeln!(
        out,
        "  actuators {}  sensors {}  compromised {}",
        fmt_nodes(plant.actuators()),
        fmt_nodes(plant.sensors()),
        fmt_nodes(plant.compromised())
    );
    if n <= 30 {
        let values: Vec<String> = spectrum.values.iter().map(|&z| fmt_c(z)).collect();
        let _ = writeln!(out, "\nEigenvalues of L: {}", values.join("  "));
    }
    let _ = writeln!(
        out,
        "Smallest eigenvalue gap {smallest_gap:.3e} ({:.1e} relative to ||L|| ~ {scale:.3}); {} gap(s) below 1e-8 ||L||",
        smallest_gap / scale,
        gaps.iter().filter(|&&g| g < 1e-8 * scale).count()
    );
    let _ = writeln!(
        out,
        "\nPBH tests (margin = relative distance to losing the mode; pass at >= {MARGIN_THRESHOLD:.0e}):"
    );
    for t in &tests {
        let _ = writeln!(
            out,
            "  {:<30} {:<16} worst mode lambda = {} with margin {:.3e} ({})",
            t.name,
            if t.passed {
                if t.name.starts_with("contr") {
                    "controllable"
                } else {
                    "observable"
                }
            } else if t.name.starts_with("contr") {
                "NOT controllable"
            } else {
                "NOT observable"
            },
            fmt_c(t.worst),
            t.margin,
            t.method
        );
    }
    let _ = writeln!(
        out,
        "  (Kalman rank tests are not used: the powers of L span too many orders of magnitude.)"
    );
    let _ = writeln!(
        out,
        "\nBlocking at the compromised nodes needs q >= {need_compromised} actuators (have {}).",
        plant.actuators().len()
    );
    match &cutset {
        Ok(c) => {
            let _ = writeln!(
                out,
                "Minimum vertex cutset V_cut = {} between V_1 = {} and V_2 = {}: blocking there needs q >= {}.",
                fmt_nodes(&c.cut),
                fmt_nodes(&c.actuator_side),
                fmt_nodes(&c.compromised_side),
                actuators_needed(c.size(), complex)
            );
        }
        Err(e) => {
            let _ = writeln!(out, "No vertex cutset: {e}");
        }
    }
    print!("{out}");
    Ok(())
}

fn cutset_json(c: &Cutset, complex: bool) -> Value {
    json!({"exists": true, "cut": nodes_json(&c.cut), "v1": nodes_json(&c.actuator_side),
           "v2": nodes_json(&c.compromised_side), "actuators_needed": actuators_needed(c.size(), complex)})
}
