//! The one design pipeline: a [`Scenario`] and [`DesignOptions`] in, a [`DesignReport`] out.
//! `obsblock design`, `obsblock paper`, `obsblock simulate` and the Python bindings all call
//! [`design`]; the report's serialization is the `--json` output (schema:
//! `docs/design-report.md`).
//!
//! Two engines serve it, and they give the same answer to the same question: the dense engine
//! (a full eigendecomposition, obsblock-assign and obsblock-observer) and the sparse engine
//! (Krylov eigenpairs and bordered sparse solves, obsblock-sparse). Every automatic choice is
//! one rule that both evaluate on the modes they computed:
//!
//! | choice | rule | where |
//! |---|---|---|
//! | blocked mode | the slowest simple eigenvalue other than the consensus mode 0 (for a conjugate pair, the member with positive imaginary part) | [`obsblock_assign::slowest_nontrivial`] |
//! | `lambda_p` by value | the nearest eigenvalue; a warning names both when farther than [`SNAP_TOLERANCE`]` * scale` | [`rules`] |
//! | `h` when `dim null(N4) > 1` | `vhat` closest to the open-loop `v_p` in least squares, or (`--direction least-gain`) the least `\|\|F2\|\|_F` of blocking the mode alone, or (`--direction least-leak`, dense engine) the least worst-case leak, searched | [`obsblock_assign::DirectionProblem::choose`], [`obsblock_assign::least_leak_direction`] |
//! | `Lambda_D` | the best-conditioned admissible set among the [`obsblock_assign::lambda_d_window`] slowest modes, skipping sets whose closed loop repeats `lambda_p` | [`obsblock_assign::search_lambda_d`] |
//! | blocking set | the compromised nodes when there are enough actuators (Theorem 1), else a minimum vertex cutset (dense engine) | [`obsblock_assign::BlockingSet`] |
//! | engine | sparse from [`AUTO_SPARSE_FROM`] nodes when it serves the request | [`rules`] |
//!
//! # Example: the paper's design from the library alone
//! ```
//! use obsblock::graph::Scenario;
//! use obsblock::pipeline::{DesignOptions, Status, design};
//!
//! let scenario = Scenario::builtin("paper").unwrap();
//! let report = design(&scenario, &DesignOptions::default()).unwrap();
//! assert_eq!(report.blocked_mode.blocking_set, vec![6]); // the cutset {6}, 1-based
//! let state = report.state_feedback.as_ref().unwrap();
//! assert_eq!(state.status, Status::Ok);
//! assert!(report.verification.state_feedback.as_ref().unwrap().adversary_residual < 1e-12);
//! let json = serde_json::to_value(&report).unwrap(); // what `obsblock design paper --json` prints
//! assert!(json["blocked_mode"]["lambda_p"].is_array());
//! ```

mod check;
mod check_sparse;
mod convert;
mod cost;
mod dense;
mod error;
mod options;
mod place;
mod report;
mod robustness;
mod robustness_run;
pub mod rules;
mod simulate;
mod simulate_sparse;
mod source;
mod sparse;

pub use check::{
    CheckEngine, CheckOptions, CheckReport, CutsetCheck, FEASIBILITY_ALL_LIMIT,
    ModeFeasibilityReport, PbhCheck, SPARSE_CHECK_MODES, check, check_with,
};
pub use convert::matrix;
pub use cost::{DENSE_FLOP_LIMIT, OPERATIONS_PER_SECOND};
pub use error::PipelineError;
pub use obsblock_assign::MonteCarloParams;
pub use obsblock_observer::pbh::SVD_PBH_LIMIT;
pub use options::{
    Approach, BackendChoice, DesignOptions, DirectionChoice, Engine, Formula, ModeRequest,
    SparseSolver,
};
pub use place::{PartialReport, PlaceOptions, PlaceReport, place};
pub use report::*;
pub use robustness_run::{MonteCarloReport, RobustnessOptions, RobustnessRun, robustness};
pub use rules::{AUTO_SPARSE_FROM, SNAP_TOLERANCE};
pub use simulate::{
    CONVERGED, Loop, MAX_EXACT_DIM, SAMPLED_NODES, SimulateOptions, Simulation, SimulationEngine,
    Start, simulate,
};
pub use source::load_scenario;

use obsblock_graph::Scenario;

/// Gains and vectors with one entry per node are given in full up to this many nodes (all
/// sizes with [`DesignOptions::full`]); the low-rank factors always.
pub const FULL_MATRIX_LIMIT: usize = 10_000;

/// Design the controllers `options` ask for on `scenario`, verified. `Err` when the request is
/// invalid, an engine refuses it, or every approach asked for failed
/// ([`PipelineError::NothingDesigned`] still carries the report).
pub fn design(scenario: &Scenario, options: &DesignOptions) -> Result<DesignReport, PipelineError> {
    let request = options.validate(scenario)?;
    let n = scenario.network().node_count();
    let (engine, because) = rules::design_engine(options.engine, n, &request, scenario)?;
    if engine != Engine::Sparse && n <= obsblock_sparse::DENSE_LIMIT {
        // (Above, the dense engine refuses with the dense limit's reason.)
        let approach = request.approach;
        let observers = match approach.distributed(scenario.design().local_sensors.is_some()) {
            true => scenario.roles().actuators().len(),
            false => 0,
        };
        cost::design_cost(
            n,
            !scenario.network().is_directed(),
            approach,
            approach.observer(!request.sensors.is_empty()),
            observers,
            request.more.len() + request.select.map_or(0, |(_, among)| among),
            leak_jacobians(&request),
        )
        .within(request.dense_flop_limit)?;
    }
    let mut report = match (engine, request.backend) {
        (Engine::Sparse, _) => sparse::run(scenario, &request)?,
        (_, BackendChoice::Nalgebra) => {
            dense::run::<obsblock_linalg::Nalgebra>(scenario, &request)?
        }
        (_, BackendChoice::Faer) => dense::run::<obsblock_linalg::Faer>(scenario, &request)?,
    };
    report.engine.chosen_because = because;
    if report.any_designed() {
        return Ok(report);
    }
    let reasons = report.failure_reasons();
    let mut error = PipelineError::NothingDesigned {
        reasons,
        report: Box::new(report),
    };
    let summary = error.to_report();
    if let PipelineError::NothingDesigned { report, .. } = &mut error {
        report.error = Some(summary);
    }
    Err(error)
}

/// How many leak Jacobians a request computes: one per blocked mode and feedback gain asked
/// for, and at most [`obsblock_assign::LEAST_LEAK_EVALUATIONS`] for the least-leak direction.
fn leak_jacobians(request: &options::Request) -> usize {
    let search = match request.direction {
        options::DirectionChoice::LeastLeak => obsblock_assign::LEAST_LEAK_EVALUATIONS,
        _ => 0,
    };
    if !request.robustness {
        return search;
    }
    let modes = match request.select {
        Some((count, _)) => count,
        None => 1 + request.more.len(),
    };
    let gains = usize::from(request.approach.state()) + usize::from(request.approach.output());
    modes * gains + search
}

impl PipelineError {
    /// The error as the report's `error` object.
    pub fn to_report(&self) -> ErrorReport {
        ErrorReport {
            kind: self.kind().into(),
            message: self.to_string(),
            hint: self.hint(),
        }
    }
}
