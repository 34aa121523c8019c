//! `obsblock design --path sparse|auto`: the design on the sparse path (obsblock-sparse) for
//! networks too large for a dense eigendecomposition. State feedback (low-rank `F2`) and output
//! feedback (Algorithm 1 over the computed modes); the observer approaches stay dense.
//! `--path auto` takes the sparse path from [`AUTO_SPARSE_FROM`] nodes on. The report prints
//! `F2` only for small networks (or with `--full`): at a million nodes it is the factors' sizes,
//! norms and the certificates.

use clap::ValueEnum;
use obsblock_assign::Modes;
use obsblock_graph::{ModeChoice as SpecMode, Scenario};
use obsblock_linalg::C64;
use obsblock_sparse::{SolverPath, SparseDesign, SparseModeChoice, SparseParams, SparsePlant};
use serde_json::{Value, json};

use super::super::common::{
    c_json, fmt_c, fmt_nodes, mat_json, nodes_json, print_json, scenario_label,
};
use super::super::{CliError, CliResult};
use super::{Approach, Args};

/// Networks of at least this many nodes take the sparse path under `--path auto`.
pub const AUTO_SPARSE_FROM: usize = 3000;

/// Largest network whose dense `F2` the report prints without `--full`.
const PRINT_LIMIT: usize = 100;

/// Which design path `obsblock design` takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum PathChoice {
    /// Full eigendecomposition (obsblock-assign): every approach, every verification extra.
    Dense,
    /// Krylov eigenpairs, bordered sparse solves, low-rank gains, residual certificates.
    Sparse,
    /// Sparse from 3000 nodes on, dense below.
    #[default]
    Auto,
}

/// Run the sparse design when `args` ask for it; `None` leaves the request to the dense path.
pub fn run_if_sparse(scenario: &Scenario, args: &Args) -> Option<CliResult> {
    let n = scenario.network().node_count();
    let sparse = match args.path {
        PathChoice::Dense => false,
        PathChoice::Sparse => true,
        PathChoice::Auto => n >= AUTO_SPARSE_FROM,
    };
    sparse.then(|| run(scenario, args))
}

fn mode_of(scenario: &Scenario, args: &Args) -> Result<SparseModeChoice, CliError> {
    if let Some(x) = args.lambda_p {
        return Ok(SparseModeChoice::Nearest(C64::new(x, 0.0)));
    }
    if let Some(k) = args.mode_index {
        if k == 0 {
            return Err(CliError::new(
                "--mode-index is 1-based: the first mode is 1",
            ));
        }
        return Ok(SparseModeChoice::Index(k - 1));
    }
    Ok(match scenario.design().mode {
        Some(SpecMode::Eigenvalue(z)) => SparseModeChoice::Nearest(z),
        Some(SpecMode::Index(i)) => SparseModeChoice::Index(i),
        None => SparseModeChoice::Index(1),
    })
}

fn run(scenario: &Scenario, args: &Args) -> CliResult {
    if matches!(args.approach, Approach::Observer | Approach::Distributed) {
        return Err(CliError::new(
            "observer-based designs need full pole placement, which stays dense",
        )
        .with_hint(
            "use --path dense (networks up to a few thousand nodes), or --approach state|output",
        ));
    }
    let roles = scenario.roles();
    let sensors: Vec<usize> = match &args.sensors {
        Some(list) => list.iter().map(|&s| s.saturating_sub(1)).collect(),
        None => roles.sensors().to_vec(),
    };
    let fail = |e: obsblock_sparse::SparseError| CliError::new(e.to_string());
    let plant = SparsePlant::from_network(
        scenario.network(),
        roles.actuators(),
        &sensors,
        roles.compromised(),
    )
    .map_err(fail)?;
    let params = SparseParams {
        mode: mode_of(scenario, args)?,
        lu_flop_limit: args.lu_flop_limit,
        ..Default::default()
    };
    let design = SparseDesign::new(plant, &params).map_err(|e| match e {
        obsblock_sparse::SparseError::FactorsTooCostly { flops, .. } => CliError::new(e.to_string())
            .with_hint(format!(
                "--lu-flop-limit {:.0e} takes it on anyway; for scale, a directed random network of 10^4 nodes \
                 (1.2e11) designs in about 90 s on 2 cores",
                flops * 1.01
            )),
        e => fail(e),
    })?;
    let want_state = !matches!(args.approach, Approach::Output);
    let want_output =
        matches!(args.approach, Approach::Output | Approach::All) && !sensors.is_empty();
    let state = want_state.then(|| design.state_feedback());
    let lambda_d = scenario.design().lambda_d.clone();
    let output = want_output.then(|| design.output_feedback(lambda_d.as_deref(), 1e-10));
    let label = scenario_label(scenario, &args.scenario);
    let n = design.plant.node_count();
    let show_f2 = args.full || n <= PRINT_LIMIT;
    let solver = match design.path {
        SolverPath::Lu => "shift-invert Arnoldi + bordered sparse LU",
        _ => "thick-restart Lanczos + deflated CG",
    };
    if args.json {
        let mut value = json!({
            "scenario": label,
            "path": "sparse",
            "solver": solver,
            "nodes": n,
            "mode_index": design.index + 1,
            "lambda_p": c_json(design.lambda),
            "gap": design.gap,
            "blocking_set": nodes_json(&design.step.blocking_set),
            "vhat_residual": design.step.residual,
            "computed_modes": design.modes.values.iter().map(|&z| c_json(z)).collect::<Vec<_>>(),
            "mode_residuals": design.modes.residuals,
            "accurate_modes": design.modes.accurate,
            "work": { "eigen": design.modes.work, "cg_iterations": design.step.solve_iterations },
        });
        if let Some(sf) = &state {
            value["state_feedback"] = match sf {
                Ok(sf) => {
                    let mut s = json!({
                        "rank": sf.gain.rank(),
                        "gain_norm": sf.certificate.gain_norm,
                        "left": mat_json(&sf.gain.left),
                        "certificate": certificate_json(&sf.certificate),
                    });
                    if show_f2 {
                        s["f2"] = mat_json(&sf.gain.to_dense());
                    }
                    s
                }
                Err(e) => json!({ "error": e.to_string() }),
            };
        }
        if let Some(of) = &output {
            value["output_feedback"] = match of {
                Ok(of) => json!({
                    "lambda_d": of.lambda_d.iter().map(|&z| c_json(z)).collect::<Vec<_>>(),
                    "f1": mat_json(&of.f1),
                    "condition": of.condition,
                    "certificate": certificate_json(&of.certificate),
                }),
                Err(e) => json!({ "error": e.to_string() }),
            };
        }
        print_json(&value)?;
    } else {
        println!("{label}: {n} nodes, sparse path ({solver})");
        println!(
            "blocked mode {} (lambda_p = {}, gap {:.3e}) at {}",
            design.index + 1,
            fmt_c(design.lambda),
            design.gap,
            fmt_nodes(&design.step.blocking_set)
        );
        let window = design.modes.len() - design.modes.accurate;
        if window > 0 {
            let worst = design.modes.residuals[design.modes.accurate..]
                .iter()
                .copied()
                .fold(0.0, f64::max);
            println!(
                "modes: {} to full accuracy, {window} more above them for the gap (residual <= {worst:.1e})",
                design.modes.accurate
            );
        }
        if let Some(sf) = &state {
            match sf {
                Ok(sf) => {
                    println!(
                        "state feedback: F2 of rank {} (q x n = {} x {n}), ||F2||_F = {:.6e}",
                        sf.gain.rank(),
                        sf.gain.rows(),
                        sf.certificate.gain_norm
                    );
                    if show_f2 {
                        println!("F2 = {:.6}", sf.gain.to_dense());
                    }
                    println!("  {}", certificate_text(&sf.certificate));
                }
                Err(e) => println!("state feedback: not designed: {e}"),
            }
        }
        if let Some(of) = &output {
            match of {
                Ok(of) => {
                    println!(
                        "output feedback: F1 (cond(C_O V_h) = {:.3e}) = {:.6}",
                        of.condition, of.f1
                    );
                    println!("  {}", certificate_text(&of.certificate));
                }
                Err(e) => println!("output feedback: not designed: {e}"),
            }
        }
    }
    let designed = matches!(state, Some(Ok(_))) || matches!(output, Some(Ok(_)));
    if designed {
        Ok(())
    } else {
        Err(CliError::new(
            "no approach could be designed on the sparse path",
        ))
    }
}

fn certificate_json(c: &obsblock_sparse::Certificate) -> Value {
    json!({
        "blocked_residual": c.blocked_residual,
        "adversary_residual": c.adversary_residual,
        "open_loop_adversary_margin": c.open_loop_adversary_margin,
        "pbh_certificate": c.pbh_certificate,
        "max_kept_residual": c.max_kept_residual,
        "kept_modes": c.kept.len(),
    })
}

fn certificate_text(c: &obsblock_sparse::Certificate) -> String {
    format!(
        "certificate: ||L_cl vhat - lambda_p vhat|| {:.1e}, ||C_A vhat|| {:.1e} (open loop {:.3e}), PBH {:.1e}, \
         {} kept modes within {:.1e}",
        c.blocked_residual,
        c.adversary_residual,
        c.open_loop_adversary_margin,
        c.pbh_certificate,
        c.kept.len(),
        c.max_kept_residual
    )
}
