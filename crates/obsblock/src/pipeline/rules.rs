//! Every automatic choice of the pipeline, each defined once. The choices inside a design
//! (default mode, `h`, `Lambda_D`) are rules of obsblock-assign that both engines evaluate on
//! their modes; the ones here are about the request:
//!
//! * **engine**, one rule per command: a design ([`design_engine`]) is sparse from
//!   [`AUTO_SPARSE_FROM`] nodes when the sparse engine serves the request, dense otherwise; a
//!   check ([`check_engine`]) is dense while it fits the dense limit and the operation budget,
//!   and whenever a feasibility map is asked for; a simulation ([`simulate_engine`]) is dense
//!   for observer-based loops and while exact propagation fits, sparse otherwise;
//! * **snapping** ([`snap_warning`]): a `lambda_p` that is not an eigenvalue blocks the nearest
//!   one, with a warning naming both when they differ by more than [`SNAP_TOLERANCE`];
//! * **certificates** ([`certified_modes`], [`certified_output`]): a design whose verification
//!   fails its tolerance at any blocked mode is an error, never a result.

use obsblock_assign::InfeasibilityKind;
use obsblock_graph::Scenario;
use obsblock_linalg::C64;

use super::options::{Approach, Engine, Formula, ModeRequest, Request, fmt_value};
use super::report::{OutputFeedbackReport, StateFeedbackReport, Status, VerificationReport};
use super::simulate::{Loop, MAX_EXACT_DIM};
use super::{CheckOptions, PipelineError, SimulateOptions};

/// `--path auto` takes the sparse engine from this many nodes on (for requests it serves).
/// Measured on this project's 2-core machine, process start to JSON (BENCHMARKS.md, "Engine
/// crossover"): up to 500 nodes both engines run the same `O(n^3)` verification extras and take
/// the same time; above, the sparse engine is 17x faster at 800 nodes (Watts–Strogatz) and 9x at
/// 600 (directed Erdős–Rényi).
pub const AUTO_SPARSE_FROM: usize = 500;

/// A requested `lambda_p` within `SNAP_TOLERANCE * scale` of the eigenvalue it snaps to names
/// it (values typed to a few digits); farther, the report warns.
pub const SNAP_TOLERANCE: f64 = 1e-4;

/// Which engine serves `request` on a network of `n` nodes, and why. Observer-based parts need
/// full pole placement (dense): asked for explicitly they need the dense engine; as parts of
/// `--approach all` they keep a network up to the dense limit on the dense engine (so the report
/// is complete) and are skipped, with the reason, above it.
pub(crate) fn design_engine(
    asked: Engine,
    n: usize,
    request: &Request,
    scenario: &Scenario,
) -> Result<(Engine, String), PipelineError> {
    let limit = obsblock_sparse::DENSE_LIMIT;
    let required = dense_only_reason(request);
    let wanted = (request.approach == Approach::All
        && (!request.sensors.is_empty() || scenario.design().local_sensors.is_some()))
    .then_some(
        "--approach all includes the observer-based designs, which need full pole placement",
    );
    match asked {
        Engine::Dense => Ok((Engine::Dense, "asked for (--path dense)".into())),
        Engine::Sparse => match required {
            Some(why) => Err(PipelineError::bad_input(format!(
                "the sparse engine cannot serve this request: {why}"
            ))),
            None => Ok((Engine::Sparse, "asked for (--path sparse)".into())),
        },
        Engine::Auto => match (required, wanted) {
            (Some(why), _) if n > limit => Err(PipelineError::bad_input(format!(
                "{why}, and {n} nodes is above the dense engine's limit of {limit}; leave out what \
                 needs the dense engine and ask for state or output feedback (approach state or \
                 output), which the sparse engine serves"
            ))),
            (Some(why), _) => Ok((Engine::Dense, format!("auto: {why}"))),
            (None, _) if n < AUTO_SPARSE_FROM => Ok((
                Engine::Dense,
                format!("auto: {n} nodes < {AUTO_SPARSE_FROM}"),
            )),
            (None, Some(why)) if n <= limit => Ok((
                Engine::Dense,
                format!("auto: {why} (dense engine up to {limit} nodes)"),
            )),
            (None, Some(_)) => Ok((
                Engine::Sparse,
                format!(
                    "auto: {n} nodes > {limit}, the dense limit; the observer-based designs are skipped"
                ),
            )),
            (None, None) => Ok((
                Engine::Sparse,
                format!("auto: {n} nodes >= {AUTO_SPARSE_FROM}"),
            )),
        },
    }
}

/// The engine of a check and why: asked for, or by the automatic rule (dense while it fits
/// the dense limit and the operation budget, and whenever a feasibility map is asked for).
pub(crate) fn check_engine(
    options: &CheckOptions,
    n: usize,
    directed: bool,
    feasibility_modes: usize,
) -> Result<(Engine, String), PipelineError> {
    let cost = super::cost::check_cost(n, !directed, feasibility_modes);
    let limit = obsblock_sparse::DENSE_LIMIT;
    let dense = || -> Result<(), PipelineError> {
        if n > limit {
            return Err(PipelineError::bad_input_with_hint(
                format!(
                    "{n} nodes is above the dense check's limit of {limit} (a dense {n} x {n} \
                     Laplacian and its eigendecomposition)"
                ),
                "check the slowest modes on the sparse engine (--engine sparse; without --modes)",
            ));
        }
        cost.clone().within(options.dense_flop_limit)
    };
    match options.engine {
        Engine::Dense => dense().map(|()| (Engine::Dense, "asked for (--engine dense)".into())),
        Engine::Sparse if options.modes.is_some_and(|k| k > 0) => Err(feasibility_needs_dense()),
        Engine::Sparse => Ok((Engine::Sparse, "asked for (--engine sparse)".into())),
        Engine::Auto if options.modes.is_some_and(|k| k > 0) => dense().map(|()| {
            (
                Engine::Dense,
                "auto: the feasibility map (--modes) needs the dense engine".into(),
            )
        }),
        Engine::Auto if n > limit => Ok((
            Engine::Sparse,
            format!("auto: {n} nodes > {limit}, the dense limit"),
        )),
        Engine::Auto if cost.flops > options.dense_flop_limit => Ok((
            Engine::Sparse,
            format!(
                "auto: the dense check would cost {:.1e} operations, above the budget of {:.1e}",
                cost.flops, options.dense_flop_limit
            ),
        )),
        Engine::Auto => dense().map(|()| {
            (
                Engine::Dense,
                format!(
                    "auto: the dense check costs {:.1e} operations, within the budget of {:.1e}",
                    cost.flops, options.dense_flop_limit
                ),
            )
        }),
    }
}

/// Why the sparse engine refuses a feasibility map.
fn feasibility_needs_dense() -> PipelineError {
    PipelineError::bad_input_with_hint(
        "the feasibility map (--modes) needs the dense engine: each row is a design of its own",
        "leave out --modes for the sparse check, or design one mode with `obsblock design \
         --engine sparse --mode-index K` to see its gain",
    )
}

/// The simulation's engine and why: observers need the dense engine (pole placement, and exact
/// propagation of a stiff loop), and so do the design requests only it serves; `auto` keeps the
/// dense engine while exact propagation of the loop's states fits [`MAX_EXACT_DIM`] and the
/// budget (for the automatic loop with sensors, the observer-based loop's `2 n`: it is the
/// dense engine's loop when Algorithm 1 fails; the sparse engine's is state feedback).
pub(crate) fn simulate_engine(
    options: &SimulateOptions,
    request: &Request,
    scenario: &Scenario,
    samples: usize,
) -> Result<(Engine, String), PipelineError> {
    let n = scenario.network().node_count();
    let observers = options.approach.has_observers(scenario);
    let states = match options.approach {
        Loop::Auto if !observers && !request.sensors.is_empty() => 2 * n,
        _ => n,
    };
    let loop_states = if states > n {
        format!(
            "{states} states (2n: the observer-based loop, the automatic loop when output feedback fails)"
        )
    } else {
        format!("{states} states")
    };
    let exact = super::cost::propagation_cost(states, samples);
    let fits = exact.flops <= options.design.dense_flop_limit;
    if let (Engine::Auto, Some(why)) = (options.design.engine, dense_only_reason(request)) {
        return Ok((Engine::Dense, format!("auto: {why}")));
    }
    match options.design.engine {
        Engine::Dense => Ok((Engine::Dense, "asked for (--engine dense)".into())),
        Engine::Sparse if observers => Err(PipelineError::bad_input_with_hint(
            "the sparse engine simulates output and state feedback only: observer-based loops \
             need full pole placement, and their gains make the loop too stiff for the adaptive \
             integrator",
            "simulate with the dense engine (--engine dense, up to 4000 states), or choose \
             --approach output or state",
        )),
        Engine::Sparse => Ok((Engine::Sparse, "asked for (--engine sparse)".into())),
        Engine::Auto if observers => Ok((
            Engine::Dense,
            "auto: the loop has observers (dense engine)".into(),
        )),
        Engine::Auto if states <= MAX_EXACT_DIM && fits => Ok((
            Engine::Dense,
            format!(
                "auto: exact propagation of {loop_states} takes about {:.1e} operations, within \
                 the budget",
                exact.flops
            ),
        )),
        Engine::Auto if states > MAX_EXACT_DIM => Ok((
            Engine::Sparse,
            format!(
                "auto: {loop_states}, above the {MAX_EXACT_DIM} that exact propagation handles"
            ),
        )),
        Engine::Auto => Ok((
            Engine::Sparse,
            format!(
                "auto: exact propagation of {loop_states} takes about {:.1e} operations, above \
                 the budget",
                exact.flops
            ),
        )),
    }
}

/// Why only the dense engine can serve the request, if so.
pub(crate) fn dense_only_reason(request: &Request) -> Option<String> {
    if request.approach.needs_placement() {
        return Some("observer-based designs need full pole placement (dense engine)".into());
    }
    if request.formula == Formula::Full {
        return Some("the full F2 formula needs every eigenvector (dense engine)".into());
    }
    if request.direction == super::options::DirectionChoice::LeastLeak {
        return Some(
            "the least-leak direction searches null(N4) with a dense leak Jacobian per candidate (dense engine)"
                .into(),
        );
    }
    if request.select.is_some() {
        return Some(
            "choosing the least-gain set of modes (block_count) runs on the dense engine so far"
                .into(),
        );
    }
    let by_value = |m: &Option<ModeRequest>| matches!(m, Some(ModeRequest::Value(_)));
    if !request.more.is_empty()
        && (by_value(&request.mode) || request.more.iter().any(|m| by_value(&Some(*m))))
    {
        return Some(format!(
            "blocking {} modes given by value needs the dense engine (the sparse engine takes \
             several modes by index, --mode-index)",
            request.more.len() + 1
        ));
    }
    None
}

/// `report` unless the verification of some blocked mode fails (`checked[i]` of `modes[i]`,
/// index and eigenvalue), else an error naming the mode and the certificate.
pub(crate) fn certified_modes(
    report: StateFeedbackReport,
    checked: &[VerificationReport],
    modes: &[(usize, C64)],
) -> StateFeedbackReport {
    match first_failure(checked, modes) {
        None => report,
        Some(why) => StateFeedbackReport::failed(Status::Error, why),
    }
}

/// [`certified_modes`] for an output-feedback gain.
pub(crate) fn certified_output(
    report: OutputFeedbackReport,
    checked: &[VerificationReport],
    modes: &[(usize, C64)],
) -> OutputFeedbackReport {
    match first_failure(checked, modes) {
        None => report,
        Some(why) => OutputFeedbackReport::failed(Status::Error, why),
    }
}

/// The first failed certificate among the blocked modes, naming the mode when there are several.
fn first_failure(checked: &[VerificationReport], modes: &[(usize, C64)]) -> Option<String> {
    let several = modes.len() > 1;
    checked.iter().zip(modes).find_map(|(v, &(index, lambda))| {
        failed_certificate(v).map(|why| {
            if several {
                format!("mode {} (lambda = {}): {why}", index + 1, fmt_value(lambda))
            } else {
                why
            }
        })
    })
}

/// Whether the sparse engine leaves out parts of an `all` request (the observers), and why.
pub(crate) fn sparse_skips(request: &Request) -> Option<&'static str> {
    (request.approach == Approach::All).then_some(
        "not computed on the sparse engine: full pole placement needs the dense engine (--path dense, up to 8000 nodes)",
    )
}

/// The warning for a requested `lambda_p` that snapped to a different eigenvalue.
pub(crate) fn snap_warning(target: C64, lambda: C64, scale: f64) -> Option<String> {
    let distance = (lambda - target).norm();
    (distance > SNAP_TOLERANCE * scale.max(f64::MIN_POSITIVE)).then(|| {
        format!(
            "lambda_p = {} is not an eigenvalue of L; blocking the nearest one, {} (distance {distance:.3e})",
            fmt_value(target),
            fmt_value(lambda)
        )
    })
}

/// A certificate failure as a reason.
fn failed_certificate(v: &VerificationReport) -> Option<String> {
    v.failure().map(|(what, value)| {
        format!(
            "the design failed its own certificate: {what} is {value:.3e}, above the tolerance {:.3e}",
            v.tolerance
        )
    })
}

/// The report's name of an infeasibility.
pub(crate) fn infeasibility_kind(kind: &InfeasibilityKind) -> &'static str {
    match kind {
        InfeasibilityKind::NoSensors => "no_sensors",
        InfeasibilityKind::TooFewSensors { .. } => "too_few_sensors",
        InfeasibilityKind::SensorsMissBlockedEigenvector { .. } => {
            "sensors_miss_blocked_eigenvector"
        }
        InfeasibilityKind::BlockedEigenvectorsDependentAtSensors { .. } => {
            "blocked_eigenvectors_dependent_at_sensors"
        }
        InfeasibilityKind::SingularForEveryChoice { .. } => "singular_for_every_choice",
        InfeasibilityKind::SingularForGivenLambdaD { .. } => "singular_for_given_lambda_d",
    }
}
