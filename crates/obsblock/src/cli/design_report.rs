//! The readable `obsblock design` report, rendered from the pipeline's [`DesignReport`] (the
//! JSON form is the report's own serialization). Every verdict printed here follows from the
//! number printed beside it and the report's one tolerance.

use std::fmt::Write as _;

use obsblock::pipeline::{
    Complex, DesignReport, OutputFeedbackReport, RobustnessReport, Rows, Status,
    VerificationReport, matrix,
};
use obsblock_graph::Scenario;
use obsblock_linalg::C64;

use super::common::{fmt_c, fmt_ids, gain_table};

/// Beyond this many nodes, vectors and spectra are summarised in the text report.
const LIST_LIMIT: usize = 30;

fn c(z: Complex) -> C64 {
    C64::from(z)
}

fn labels(nodes: &[usize]) -> Vec<String> {
    nodes.iter().map(|k| format!("node {k}")).collect()
}

fn table(out: &mut String, m: &Rows, rows: &[String], cols: &[String], max_cols: usize) {
    for line in gain_table(&matrix(m), rows, cols, max_cols).lines() {
        let _ = writeln!(out, "    {line}");
    }
}

fn status_line(out: &mut String, status: Status, reason: Option<&String>) {
    let what = match status {
        Status::Infeasible => "infeasible",
        Status::Skipped => "skipped",
        _ => "not possible",
    };
    let _ = writeln!(out, "  {what}: {}", reason.map_or("", String::as_str));
}

/// The readable report.
pub fn report_text(r: &DesignReport, scenario: &Scenario, full: bool) -> String {
    let n = r.nodes;
    let mut out = String::new();
    let net = scenario.network();
    let _ = writeln!(
        out,
        "obsblock design: {} ({n} nodes, {} edges, {}), {} engine ({}), backend {}",
        r.scenario,
        net.edge_count(),
        if r.directed { "directed" } else { "undirected" },
        r.engine.name,
        r.engine.solver,
        r.backend
    );
    let _ = writeln!(
        out,
        "  actuators {}  sensors {}  compromised {}\n",
        fmt_ids(&r.actuators),
        fmt_ids(&r.sensors),
        fmt_ids(&r.compromised)
    );
    for w in &r.warnings {
        let _ = writeln!(out, "WARNING: {w}\n");
    }
    if n <= LIST_LIMIT {
        let values: Vec<String> = r.eigenvalues.iter().map(|&z| fmt_c(c(z))).collect();
        let _ = writeln!(
            out,
            "Open-loop eigenvalues of L (modes are their negatives):\n  {}\n",
            values.join("  ")
        );
    } else if r.eigenvalues.len() < n {
        let _ = writeln!(
            out,
            "Computed the {} slowest eigenvalues of L ({} to full accuracy)\n",
            r.eigenvalues.len(),
            r.engine.accurate_modes.unwrap_or(r.eigenvalues.len())
        );
    }
    if let Some(sel) = &r.mode_selection {
        let _ = writeln!(
            out,
            "Modes chosen for the least joint ||F2||_F: {} of candidates {} ({} search, {} sets)",
            sel.count,
            fmt_ids(&sel.candidates),
            sel.method,
            sel.sets_evaluated
        );
        for (rank, set) in sel.ranked.iter().enumerate() {
            let _ = writeln!(
                out,
                "  {:>2}. modes {:<20} ||F2||_F = {:<10.4} coupling condition {:.3e}{}",
                rank + 1,
                fmt_ids(&set.modes),
                set.gain,
                set.coupling_condition,
                if rank == 0 { "  (designed)" } else { "" }
            );
        }
        for e in &sel.excluded {
            let _ = writeln!(out, "  left out: mode {}: {}", e.index, e.reason);
        }
    }
    let b = &r.blocked_mode;
    let _ = writeln!(
        out,
        "Blocked mode: lambda_p = {} (eigenvalue {} of {n}, gap {:.3e})",
        fmt_c(c(b.lambda_p)),
        b.index,
        b.gap
    );
    let _ = writeln!(out, "  {}", b.reason);
    let _ = writeln!(
        out,
        "  null-space step ({}): residual {:.1e}, vhat on the blocking set {:.1e}, freedom dim null(N4) = {}",
        b.null_space_method, b.null_space_residual, b.blocking_residual, b.freedom
    );
    for m in &r.blocked_modes {
        if let Some(g) = &m.gain_by_direction {
            let _ = writeln!(
                out,
                "  h for mode {} by {} (--direction): ||F2||_F alone {:.4} closest to v_p, {:.4} least gain",
                m.index, m.direction, g.closest_to_v_p, g.least_gain
            );
        }
    }
    let vhat = r
        .state_feedback
        .as_ref()
        .and_then(|s| s.v_hat.as_ref())
        .or_else(|| r.output_feedback.as_ref().and_then(|o| o.v_hat.as_ref()));
    if let Some(v) = vhat.filter(|_| n <= LIST_LIMIT || full) {
        let entries: Vec<String> = v.iter().map(|&z| fmt_c(c(z))).collect();
        let _ = writeln!(out, "  vhat = [{}]", entries.join(", "));
    }
    for m in r.blocked_modes.iter().skip(1) {
        let _ = writeln!(
            out,
            "Also blocked: lambda = {} (eigenvalue {} of {n}, gap {:.3e}), at {} ({}); null-space residual {:.1e}, freedom {}",
            fmt_c(c(m.lambda_p)),
            m.index,
            m.gap,
            fmt_ids(&m.blocking_set),
            m.blocking,
            m.null_space_residual,
            m.freedom
        );
    }
    let all: Vec<usize> = (1..=n).collect();
    let cols = labels(&all);
    let rows = labels(&r.actuators);
    let max_cols = if full { usize::MAX } else { 12 };
    if let Some(s) = &r.state_feedback {
        out.push_str("\nState feedback u = -F2 x (with an observer: u = -F2 xhat)\n");
        if s.status == Status::Ok {
            let _ = writeln!(
                out,
                "  F2 ({} formula, rank {}, ||F2||_F = {:.4}):",
                s.formula.as_deref().unwrap_or(""),
                s.rank.unwrap_or(0),
                s.gain_norm.unwrap_or(0.0)
            );
            match &s.f2 {
                Some(f2) => table(&mut out, f2, &rows, &cols, max_cols),
                None => {
                    let _ = writeln!(
                        out,
                        "    (F2 = left * right, {} x {n}; the factors are in --json; --full prints F2)",
                        r.actuators.len()
                    );
                }
            }
            if let Some(k) = s.coupling_condition {
                let _ = writeln!(
                    out,
                    "  one gain for the {} listed modes (a complex one with its conjugate): F2 = G (W^T Vhat)^-1 W^T, coupling condition {k:.3e}",
                    r.blocked_modes.len()
                );
            }
            let per_mode = &r.verification.state_feedback_per_mode;
            if per_mode.is_empty()
                && let Some(v) = &r.verification.state_feedback
            {
                verification_text(&mut out, v, "every other eigenpair", n);
            }
            for (v, m) in per_mode.iter().zip(&r.blocked_modes) {
                let _ = writeln!(out, "  at lambda = {}:", fmt_c(c(m.lambda_p)));
                verification_text(&mut out, v, "every eigenpair not blocked", n);
            }
            if let Some(rb) = &s.robustness {
                robustness_text(&mut out, rb);
            }
        } else {
            status_line(&mut out, s.status, s.reason.as_ref());
        }
    }
    if let Some(o) = &r.observer {
        out.push_str(
            "\nObserver xhat' = -L xhat + B u + K (y_O - C_O xhat), u = -F2 xhat (Theorem 2)\n",
        );
        if o.status == Status::Ok {
            let poles: Vec<String> = o
                .achieved_poles
                .iter()
                .flatten()
                .map(|&z| fmt_c(c(z)))
                .collect();
            let _ = writeln!(
                out,
                "  K ({} x {}, {}, ||K||_F = {:.4e}); poles of -(L + K C_O) achieved: {}",
                n,
                r.sensors.len(),
                o.method.as_deref().unwrap_or(""),
                o.gain_norm.unwrap_or(0.0),
                poles.join("  ")
            );
            let _ = writeln!(
                out,
                "  largest relative pole error {:.1e}; separation check (spectrum of [x; e] = union): {:.1e}",
                o.max_rel_error.unwrap_or(0.0),
                o.separation_max_rel_error.unwrap_or(0.0)
            );
            if let Some(k) = o.k.as_ref().filter(|_| n <= LIST_LIMIT || full) {
                table(&mut out, k, &cols, &labels(&r.sensors), max_cols);
            }
            for w in &o.warnings {
                let _ = writeln!(out, "  WARNING: {w}");
            }
        } else {
            status_line(&mut out, o.status, o.reason.as_ref());
        }
    }
    if let Some(d) = &r.distributed {
        out.push_str("\nDistributed observers (Theorem 3): one observer per actuation node, u_i = -f_i^T xhat_i\n");
        if d.status == Status::Ok {
            for o in &d.observers {
                let _ = writeln!(
                    out,
                    "  node {}: sensors {}, (C_Oi, -L) observable with margin {:.3e}; ||K_i||_F = {:.4e}, pole error {:.1e}",
                    o.node,
                    fmt_ids(&o.sensors),
                    o.observability_margin,
                    o.gain_norm,
                    o.max_rel_error
                );
                for w in &o.warnings {
                    let _ = writeln!(out, "    WARNING: {w}");
                }
            }
            match d.separation_max_rel_error {
                Some(e) => {
                    let _ = writeln!(
                        out,
                        "  separation check of [x; e_1; ...; e_q]: {e:.1e}; the feedback rows are F2's"
                    );
                }
                None => {
                    let _ = writeln!(
                        out,
                        "  separation check of [x; e_1; ...; e_q] skipped: {} states is above its \
                         limit of {}; the feedback rows are F2's",
                        r.nodes * (d.observers.len() + 1),
                        obsblock_observer::SEPARATION_CHECK_LIMIT
                    );
                }
            }
        } else {
            status_line(&mut out, d.status, d.reason.as_ref());
        }
    }
    if let Some(o) = &r.output_feedback {
        out.push_str("\nOutput feedback u = -F1 y_O (Algorithm 1)\n");
        output_text(&mut out, r, o, &rows, max_cols);
    }
    out
}

fn output_text(
    out: &mut String,
    r: &DesignReport,
    o: &OutputFeedbackReport,
    rows: &[String],
    max_cols: usize,
) {
    if o.status != Status::Ok {
        status_line(out, o.status, o.reason.as_ref());
        return;
    }
    let lambda_d: Vec<String> = o.lambda_d.iter().flatten().map(|&z| fmt_c(c(z))).collect();
    let _ = writeln!(
        out,
        "  Lambda_D = {{{}}} ({}), cond(C_O V_h) = {:.3e}",
        lambda_d.join(", "),
        o.lambda_d_choice.as_deref().unwrap_or(""),
        o.condition_co_vh.unwrap_or(0.0)
    );
    if let Some(f1) = &o.f1 {
        let norm = r
            .verification
            .output_feedback
            .as_ref()
            .map_or(0.0, |v| v.gain_norm);
        let _ = writeln!(
            out,
            "  F1 (rows actuators, columns sensors, ||F1||_F = {norm:.4}):"
        );
        table(out, f1, rows, &labels(&r.sensors), max_cols);
    }
    let per_mode = &r.verification.output_feedback_per_mode;
    if per_mode.is_empty()
        && let Some(v) = &r.verification.output_feedback
    {
        verification_text(out, v, "the other members of Lambda_D", r.nodes);
    }
    for (v, m) in per_mode.iter().zip(&r.blocked_modes) {
        let _ = writeln!(out, "  at lambda = {}:", fmt_c(c(m.lambda_p)));
        verification_text(out, v, "the members of Lambda_D not blocked", r.nodes);
    }
    if let Some(rb) = &o.robustness {
        robustness_text(out, rb);
    }
    if let Some(v) = &r.verification.output_feedback
        && v.stable == Some(false)
    {
        let _ = writeln!(
            out,
            "  WARNING: THE OUTPUT-FEEDBACK CLOSED LOOP IS UNSTABLE (a mode has real part {:.4e}).\n  \
             Only Lambda_D is preserved; the other {} eigenvalues moved. Use the observer-based design.",
            v.max_mode_real_part.unwrap_or(0.0),
            r.nodes - lambda_d.len()
        );
    }
}

/// The leak under edge-weight error, mode by mode, with the most critical edges.
fn robustness_text(out: &mut String, rb: &RobustnessReport) {
    for m in std::iter::once(rb).chain(&rb.also) {
        let _ = writeln!(
            out,
            "  robustness at lambda = {} (controller fixed, first order; adjoint backward error {:.1e}): \
             worst-case leak {:.4e} at node {}: weights known to 1% let the compromised nodes see up to {:.2e} \
             of the blocked mode's amplitude",
            fmt_c(c(m.lambda)),
            m.solve_residual,
            m.worst_case_leak,
            m.worst_node,
            0.01 * m.worst_case_leak
        );
        let shown: Vec<String> = m
            .critical_edges
            .iter()
            .take(5)
            .map(|e| {
                format!(
                    "{}-{} ({:.3e} at node {})",
                    e.from, e.to, e.sensitivity, e.node
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "    critical edges (w_e |J|, leak per unit relative error of that weight): {}",
            shown.join(", ")
        );
    }
}

fn verification_text(out: &mut String, v: &VerificationReport, kept_what: &str, n: usize) {
    let tol = v.tolerance;
    let _ = writeln!(
        out,
        "  verification ({}; every residual and margin below counts as zero at most {tol:.1e}):",
        if v.passed { "passed" } else { "FAILED" }
    );
    let _ = writeln!(
        out,
        "    kept {kept_what} ({}): max residual {:.1e}",
        v.kept.len(),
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
    let verdict = |m: f64| {
        if m <= tol {
            "unobservable at the compromised nodes"
        } else {
            "observable at the compromised nodes"
        }
    };
    match v.pbh_blocked {
        Some(m) => {
            let _ = writeln!(
                out,
                "    PBH [lambda_p I - A_cl; C_A]: relative sigma_min {m:.1e} (mode {})",
                verdict(m)
            );
        }
        None => {
            let _ = writeln!(
                out,
                "    PBH certificate ||[lambda_p I - A_cl; C_A] vhat|| = {:.1e} (mode {})",
                v.pbh_certificate,
                verdict(v.pbh_certificate)
            );
        }
    }
    if let Some(k) = v.blocked_multiplicity.filter(|&k| k > 1) {
        let _ = writeln!(
            out,
            "    lambda_p appears {k} times in the closed-loop spectrum: another eigenvector may still be seen"
        );
    }
    if let Some(m) = &v.pbh_other_modes_min {
        let _ = writeln!(
            out,
            "    PBH at every other closed-loop mode: smallest relative sigma_min {:.3e} (at {}): {}",
            m.margin,
            fmt_c(c(m.lambda)),
            if m.margin <= tol {
                "that mode is unobservable too"
            } else {
                "every other mode is observable"
            }
        );
    }
    if let (Some(verdict), Some(x)) = (&v.stability, v.max_mode_real_part) {
        let _ = writeln!(
            out,
            "    closed loop {verdict} (largest mode real part {x:.3e}{})",
            if verdict == "marginal" {
                ": the consensus mode at 0 neither grows nor decays"
            } else {
                ""
            }
        );
    } else if n > 0 {
        let _ = writeln!(
            out,
            "    closed-loop spectrum not computed at {n} nodes (certificates above prove the design)"
        );
    }
}
