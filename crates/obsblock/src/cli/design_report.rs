//! The `obsblock design` report, for people (text) and for machines (JSON).
//!
//! JSON contract (keys are extended, never renamed): `eigenvalues`, `blocked_mode {lambda_p,
//! blocking_set, ...}`, `output_feedback {status, reason, lambda_d, F1, v_hat,
//! closed_loop_eigenvalues}`, `state_feedback {status, F2, v_hat, closed_loop_eigenvalues}`,
//! `verification {state_feedback, output_feedback}`; complex numbers are `[re, im]`, node ids 1-based.

use std::fmt::Write as _;

use obsblock_assign::{BlockingKind, OutputFeedbackOutcome, Verification};
use obsblock_graph::Scenario;
use serde_json::{Value, json};

use super::common::{
    c_json, cs_json, cvec_json, fmt_c, fmt_nodes, gain_table, mat_json, node_labels, nodes_json,
    opt_json,
};
use super::design::DesignRun;

/// Beyond this many nodes, vectors and spectra are summarised in the text report.
const LIST_LIMIT: usize = 30;

/// The machine-readable report.
pub fn report_json(label: &str, backend: &str, scenario: &Scenario, run: &DesignRun) -> Value {
    let d = &run.design;
    let plant = &d.plant;
    let mode = &d.mode;
    let step = &mode.step;
    let mut blocked = json!({
        "lambda_p": c_json(mode.lambda),
        "index": mode.index + 1,
        "gap": mode.gap,
        "blocking_set": nodes_json(&mode.blocking.nodes),
        "blocking": match mode.blocking.kind { BlockingKind::Compromised => "compromised", BlockingKind::Cutset { .. } => "cutset" },
        "reason": mode.blocking.reason,
        "freedom": step.freedom(),
        "null_space_method": format!("{:?}", step.method).to_lowercase(),
        "null_space_residual": step.residual,
        "blocking_residual": step.blocking_residual,
        "g": cvec_json(&step.g),
    });
    if let BlockingKind::Cutset {
        cut,
        actuator_side,
        compromised_side,
        spectral_distance,
    } = &mode.blocking.kind
    {
        blocked["cutset"] = json!({
            "cut": nodes_json(cut), "v1": nodes_json(actuator_side), "v2": nodes_json(compromised_side),
            "distance_to_spectrum_of_l_v2": spectral_distance,
        });
    }
    let mut verification = serde_json::Map::new();
    let state = match &run.state {
        None => Value::Null,
        Some(Ok(sf)) => {
            verification.insert("state_feedback".into(), verification_json(&sf.verification));
            json!({
                "status": "ok",
                "F2": mat_json(&sf.gain.f2),
                "v_hat": cvec_json(&step.vhat),
                "closed_loop_eigenvalues": sf.verification.closed_loop_eigenvalues.as_ref().map_or(Value::Null, |v| cs_json(v.iter())),
                "formula": format!("{:?}", sf.gain.formula).to_lowercase(),
                "rank": sf.gain.rank(),
                "factors": {"left": mat_json(&sf.gain.left), "right": mat_json(&sf.gain.right)},
                "gain_norm": sf.gain.gain_norm(),
            })
        }
        Some(Err(e)) => json!({"status": "error", "reason": e.to_string()}),
    };
    let output = match &run.output {
        None => Value::Null,
        Some(Ok(OutputFeedbackOutcome::Designed(of, v))) => {
            verification.insert("output_feedback".into(), verification_json(v));
            json!({
                "status": "ok",
                "reason": Value::Null,
                "lambda_d": cs_json(of.lambda_d.iter()),
                "F1": mat_json(&of.f1),
                "v_hat": cvec_json(&step.vhat),
                "closed_loop_eigenvalues": v.closed_loop_eigenvalues.as_ref().map_or(Value::Null, |e| cs_json(e.iter())),
                "condition_co_vh": of.condition,
                "lambda_d_choice": of.choice.to_string(),
                "stable": v.stability.map(|s| s.stable),
            })
        }
        Some(Ok(OutputFeedbackOutcome::Infeasible(why))) => json!({
            "status": "infeasible",
            "reason": why.explanation,
            "kind": format!("{:?}", why.kind),
        }),
        Some(Err(e)) => json!({"status": "error", "reason": e.to_string()}),
    };
    let observer = match &run.observer {
        None => Value::Null,
        Some(Ok(part)) => {
            let d = &part.design;
            json!({
                "status": "ok",
                "K": mat_json(&d.k),
                "poles": cs_json(d.poles.iter()),
                "achieved_poles": cs_json(d.achieved_poles.iter()),
                "method": d.method_name(),
                "max_rel_error": d.max_rel_error,
                "eigenvector_condition": d.eigenvector_condition,
                "gain_norm": d.gain_norm,
                "warnings": d.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
                "separation_max_rel_error": part.separation.max_rel_error,
            })
        }
        Some(Err(e)) => json!({"status": "error", "reason": e}),
    };
    let distributed = match &run.distributed {
        None => Value::Null,
        Some(Ok(d)) => json!({
            "status": "ok",
            "observers": d.observers.iter().map(|o| json!({
                "node": o.node + 1,
                "sensors": nodes_json(&o.sensors),
                "K": mat_json(&o.design.k),
                "poles": cs_json(o.design.poles.iter()),
                "achieved_poles": cs_json(o.design.achieved_poles.iter()),
                "max_rel_error": o.design.max_rel_error,
                "gain_norm": o.design.gain_norm,
                "observability_margin": o.observability.worst.margin,
                "feedback": o.feedback.iter().copied().collect::<Vec<_>>(),
                "warnings": o.design.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "max_gain_norm": d.max_gain_norm,
            "separation_max_rel_error": d.separation.max_rel_error,
        }),
        Some(Err(e)) => json!({"status": "error", "reason": e}),
    };
    json!({
        "scenario": label,
        "backend": backend,
        "nodes": plant.node_count(),
        "directed": scenario.network().is_directed(),
        "actuators": nodes_json(plant.actuators()),
        "sensors": nodes_json(plant.sensors()),
        "compromised": nodes_json(plant.compromised()),
        "eigenvalues": cs_json(d.spectrum.values.iter()),
        "blocked_mode": blocked,
        "output_feedback": output,
        "state_feedback": state,
        "observer": observer,
        "distributed": distributed,
        "verification": Value::Object(verification),
    })
}

fn verification_json(v: &Verification) -> Value {
    json!({
        "max_kept_residual": v.max_kept_residual,
        "max_eigenvalue_error": opt_json(v.max_eigenvalue_error),
        "kept": v.kept.iter().map(|k| json!({"lambda": c_json(k.lambda), "residual": k.residual, "eigenvalue_error": opt_json(k.eigenvalue_error)})).collect::<Vec<_>>(),
        "blocked_residual": v.blocked_residual,
        "adversary_residual": v.adversary_residual,
        "open_loop_adversary_margin": v.open_loop_adversary_margin,
        "pbh_certificate": v.pbh_certificate,
        "pbh_blocked": opt_json(v.pbh_blocked),
        "pbh_other_modes_min": v.pbh_other_modes.map_or(Value::Null, |(m, z)| json!({"margin": m, "lambda": c_json(z)})),
        "stable": v.stability.map(|s| s.stable),
        "max_mode_real_part": opt_json(v.stability.map(|s| s.max_mode_real_part)),
        "gain_norm": v.gain_norm,
    })
}

/// The readable report.
pub fn report_text(
    label: &str,
    backend: &str,
    scenario: &Scenario,
    run: &DesignRun,
    full: bool,
) -> String {
    let d = &run.design;
    let plant = &d.plant;
    let n = plant.node_count();
    let mode = &d.mode;
    let step = &mode.step;
    let mut out = String::new();
    let net = scenario.network();
    let _ = writeln!(
        out,
        "obsblock design: {label} ({n} nodes, {} edges, {}), backend {backend}",
        net.edge_count(),
        if net.is_directed() {
            "directed"
        } else {
            "undirected"
        }
    );
    let _ = writeln!(
        out,
        "  actuators {}  sensors {}  compromised {}\n",
        fmt_nodes(plant.actuators()),
        fmt_nodes(plant.sensors()),
        fmt_nodes(plant.compromised())
    );
    if n <= LIST_LIMIT {
        let values: Vec<String> = d.spectrum.values.iter().map(|&z| fmt_c(z)).collect();
        let _ = writeln!(
            out,
            "Open-loop eigenvalues of L (modes are their negatives):\n  {}\n",
            values.join("  ")
        );
    }
    let _ = writeln!(
        out,
        "Blocked mode: lambda_p = {} (eigenvalue {} of {n}, gap {:.3e})",
        fmt_c(mode.lambda),
        mode.index + 1,
        mode.gap
    );
    let _ = writeln!(out, "  {}", mode.blocking.reason);
    let _ = writeln!(
        out,
        "  null-space step ({:?}): residual {:.1e}, vhat on the blocking set {:.1e}, freedom dim null(N4) = {}",
        step.method,
        step.residual,
        step.blocking_residual,
        step.freedom()
    );
    if n <= LIST_LIMIT || full {
        let entries: Vec<String> = step.vhat.iter().map(|&z| fmt_c(z)).collect();
        let _ = writeln!(out, "  vhat = [{}]", entries.join(", "));
    }
    let cols = node_labels(&(0..n).collect::<Vec<_>>());
    let rows = node_labels(plant.actuators());
    let max_cols = if full { usize::MAX } else { 12 };
    if let Some(state) = &run.state {
        out.push_str("\nState feedback u = -F2 x (with an observer: u = -F2 xhat)\n");
        match state {
            Ok(sf) => {
                let _ = writeln!(
                    out,
                    "  F2 ({:?} formula, rank {}, ||F2|| = {:.4}):",
                    sf.gain.formula,
                    sf.gain.rank(),
                    sf.gain.gain_norm()
                );
                for line in gain_table(&sf.gain.f2, &rows, &cols, max_cols).lines() {
                    let _ = writeln!(out, "    {line}");
                }
                verification_text(&mut out, &sf.verification, "every other eigenpair");
            }
            Err(e) => {
                let _ = writeln!(out, "  not possible: {e}");
            }
        }
    }
    if let Some(observer) = &run.observer {
        out.push_str(
            "\nObserver xhat' = -L xhat + B u + K (y_O - C_O xhat), u = -F2 xhat (Theorem 2)\n",
        );
        match observer {
            Ok(part) => {
                let d = &part.design;
                let poles: Vec<String> = d.achieved_poles.iter().map(|&z| fmt_c(z)).collect();
                let _ = writeln!(
                    out,
                    "  K ({} x {}, {}, ||K|| = {:.4e}); poles of -(L + K C_O) achieved: {}",
                    d.k.nrows(),
                    d.k.ncols(),
                    d.method_name(),
                    d.gain_norm,
                    poles.join("  ")
                );
                let _ = writeln!(
                    out,
                    "  largest relative pole error {:.1e}; separation check (spectrum of [x; e] = union): {:.1e}",
                    d.max_rel_error, part.separation.max_rel_error
                );
                if n <= LIST_LIMIT || full {
                    let k_rows = node_labels(&(0..n).collect::<Vec<_>>());
                    for line in
                        gain_table(&d.k, &k_rows, &node_labels(plant.sensors()), max_cols).lines()
                    {
                        let _ = writeln!(out, "    {line}");
                    }
                }
                for w in &d.warnings {
                    let _ = writeln!(out, "  WARNING: {w}");
                }
            }
            Err(e) => {
                let _ = writeln!(out, "  not possible: {e}");
            }
        }
    }
    if let Some(distributed) = &run.distributed {
        out.push_str("\nDistributed observers (Theorem 3): one observer per actuation node, u_i = -f_i^T xhat_i\n");
        match distributed {
            Ok(d) => {
                for o in &d.observers {
                    let _ = writeln!(
                        out,
                        "  node {}: sensors {}, (C_Oi, -L) observable with margin {:.3e}; ||K_i|| = {:.4e}, pole error {:.1e}",
                        o.node + 1,
                        fmt_nodes(&o.sensors),
                        o.observability.worst.margin,
                        o.design.gain_norm,
                        o.design.max_rel_error
                    );
                    for w in &o.design.warnings {
                        let _ = writeln!(out, "    WARNING: {w}");
                    }
                }
                let _ = writeln!(
                    out,
                    "  separation check of [x; e_1; ...; e_q]: {:.1e}; the feedback rows are F2's",
                    d.separation.max_rel_error
                );
            }
            Err(e) => {
                let _ = writeln!(out, "  not possible: {e}");
            }
        }
    }
    if let Some(output) = &run.output {
        out.push_str("\nOutput feedback u = -F1 y_O (Algorithm 1)\n");
        match output {
            Ok(OutputFeedbackOutcome::Designed(of, v)) => {
                let lambda_d: Vec<String> = of.lambda_d.iter().map(|&z| fmt_c(z)).collect();
                let _ = writeln!(
                    out,
                    "  Lambda_D = {{{}}} ({}), cond(C_O V_h) = {:.3e}",
                    lambda_d.join(", "),
                    of.choice,
                    of.condition
                );
                let _ = writeln!(
                    out,
                    "  F1 (rows actuators, columns sensors, ||F1|| = {:.4}):",
                    of.f1.norm()
                );
                for line in
                    gain_table(&of.f1, &rows, &node_labels(plant.sensors()), max_cols).lines()
                {
                    let _ = writeln!(out, "    {line}");
                }
                verification_text(&mut out, v, "the other members of Lambda_D");
                if let Some(s) = v.stability
                    && !s.stable
                {
                    let _ = writeln!(
                        out,
                        "  WARNING: THE OUTPUT-FEEDBACK CLOSED LOOP IS UNSTABLE (a mode has real part {:.4e}).\n  \
                         Only Lambda_D is preserved; the other {} eigenvalues moved. Use the observer-based design.",
                        s.max_mode_real_part,
                        n - of.lambda_d.len()
                    );
                }
            }
            Ok(OutputFeedbackOutcome::Infeasible(why)) => {
                let _ = writeln!(out, "  infeasible: {}", why.explanation);
            }
            Err(e) => {
                let _ = writeln!(out, "  not possible: {e}");
            }
        }
    }
    out
}

fn verification_text(out: &mut String, v: &Verification, kept_what: &str) {
    let _ = writeln!(out, "  verification:");
    let _ = writeln!(
        out,
        "    kept {kept_what}: max residual {:.1e}",
        v.max_kept_residual
    );
    if let Some(e) = v.max_eigenvalue_error {
        let _ = writeln!(
            out,
            "    kept eigenvalues found in the closed-loop spectrum: max error {e:.1e}"
        );
    }
    let _ = writeln!(
        out,
        "    blocked pair residual {:.1e}; ||C_A vhat|| = {:.1e} (open loop ||C_A v_p|| = {:.3e})",
        v.blocked_residual, v.adversary_residual, v.open_loop_adversary_margin
    );
    match v.pbh_blocked {
        Some(m) => {
            let _ = writeln!(
                out,
                "    PBH [lambda_p I - A_cl; C_A]: relative sigma_min {m:.1e} (mode unobservable)"
            );
        }
        None => {
            let _ = writeln!(
                out,
                "    PBH certificate ||[lambda_p I - A_cl; C_A] vhat|| = {:.1e}",
                v.pbh_certificate
            );
        }
    }
    if let Some((m, z)) = v.pbh_other_modes {
        let _ = writeln!(
            out,
            "    PBH at every other closed-loop mode: smallest relative sigma_min {m:.3e} (at {}): still observable",
            fmt_c(z)
        );
    }
    if let Some(s) = v.stability {
        let _ = writeln!(
            out,
            "    closed loop {} (largest mode real part {:.3e})",
            if s.stable { "stable" } else { "UNSTABLE" },
            s.max_mode_real_part
        );
    }
}
