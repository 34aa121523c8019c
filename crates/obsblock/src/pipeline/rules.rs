//! Every automatic choice of the pipeline, each defined once. The choices inside a design
//! (default mode, `h`, `Lambda_D`) are rules of obsblock-assign that both engines evaluate on
//! their modes; the ones here are about the request:
//!
//! * **engine** ([`engine_for`]): `auto` is sparse from [`AUTO_SPARSE_FROM`] nodes when the
//!   sparse engine serves the request, dense otherwise;
//! * **snapping** ([`snap_warning`]): a `lambda_p` that is not an eigenvalue blocks the nearest
//!   one, with a warning naming both when they differ by more than [`SNAP_TOLERANCE`];
//! * **certificates** ([`certified_modes`], [`certified_output`]): a design whose verification
//!   fails its tolerance at any blocked mode is an error, never a result.

use obsblock_assign::InfeasibilityKind;
use obsblock_graph::Scenario;
use obsblock_linalg::C64;

use super::PipelineError;
use super::options::{Approach, Engine, Formula, ModeRequest, Request, fmt_value};
use super::report::{OutputFeedbackReport, StateFeedbackReport, Status, VerificationReport};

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
pub(crate) fn engine_for(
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
