//! The dense engine: a full eigendecomposition of `L` (obsblock-assign), then each approach
//! asked for (state and output feedback, the observer with its separation check, distributed
//! observers with default local sensors), each as a [`DesignReport`] section.

use nalgebra::DMatrix;
use obsblock_assign::{
    BlockedMode, BlockingDesign, BlockingRule, BlockingSet, DesignParams, GainFormula, ModeChoice,
    Modes, NullSpaceParams, OutputFeedbackOutcome, OutputFeedbackParams, Plant, StateFeedback,
    Verification,
};
use obsblock_graph::{Blocking, Scenario};
use obsblock_linalg::{Backend, C64};
use obsblock_observer::{
    DistributedDesign, PlaceParams, distributed_observers, local_sensors, observer_gain,
    separation_check,
};

use super::convert::{
    blocking_name, complex, complex_vec, cutset_report, direction_report, eigenvector, nodes, rows,
    verification_report,
};
use super::options::{Formula, ModeRequest, Request};
use super::report::*;
use super::{PipelineError, rules};

/// Run the dense engine on backend `B`.
pub(crate) fn run<B: Backend>(
    scenario: &Scenario,
    request: &Request,
) -> Result<DesignReport, PipelineError> {
    let backend = B::default();
    let plant = crate::plant_of(scenario)?.with_sensors(request.sensors.clone())?;
    let params = params_of(scenario, request);
    let mut design = BlockingDesign::new(&backend, plant, &params)?;
    let leaks = least_leak(&backend, scenario, &mut design, request)?;
    let mut warnings = Vec::new();
    if let Some(ModeRequest::Value(z)) = request.mode {
        warnings.extend(rules::snap_warning(
            z,
            design.mode.lambda,
            design.plant.scale(),
        ));
    }
    let (also, mode_selection) = match request.select {
        Some((count, among)) => {
            let (also, report) = selected(&backend, &mut design, &params, count, among)?;
            (also, Some(report))
        }
        None => (
            also_blocked(&backend, &design, &params, request, &mut warnings)?,
            None,
        ),
    };
    let show = request.full || design.plant.node_count() <= super::FULL_MATRIX_LIMIT;
    let vhat = show.then(|| complex_vec(design.mode.step.vhat.iter()));
    let approach = request.approach;
    let mut verification = Verifications {
        state_feedback: None,
        output_feedback: None,
        state_feedback_per_mode: Vec::new(),
        output_feedback_per_mode: Vec::new(),
    };
    let mut f2 = None;
    // `--robustness`: the leak section of a proven state-space gain, or a warning saying why not.
    let blocked: Vec<super::robustness::DenseMode<'_>> = std::iter::once(&design.mode)
        .chain(&also)
        .map(|m| (m.index, m.lambda, &m.step.vhat))
        .collect();
    let robust = |gain: &Option<DMatrix<f64>>, what: &str, warnings: &mut Vec<String>| {
        let gain = gain.as_ref().filter(|_| request.robustness)?;
        let network = scenario.network();
        super::robustness::dense_section(
            &backend,
            (network, &design.plant),
            gain,
            &blocked,
            (what, show),
            warnings,
        )
    };
    let state = approach.state().then(|| {
        let (report, checked, gain) = if also.is_empty() {
            state_section(&backend, &design, &params, show, &vhat)
        } else {
            let (report, per_mode, gain) =
                several_state_section(&backend, &design, &also, &params, show, &vhat);
            let first = per_mode.first().cloned();
            verification.state_feedback_per_mode = per_mode;
            (report, first, gain)
        };
        verification.state_feedback = checked;
        let robustness = robust(&gain, "state feedback", &mut warnings);
        f2 = gain;
        StateFeedbackReport {
            robustness,
            ..report
        }
    });
    let output = approach.output().then(|| {
        let (report, mut checked, gain) = output_section(&backend, &design, &also, &params, &vhat);
        verification.output_feedback = checked.first().cloned();
        if checked.len() > 1 {
            verification.output_feedback_per_mode = std::mem::take(&mut checked);
        }
        OutputFeedbackReport {
            robustness: robust(&gain, "output feedback", &mut warnings),
            ..report
        }
    });
    let plant = &design.plant;
    let spec = scenario.design();
    let place = PlaceParams::default();
    let observer = approach
        .observer(!plant.sensors().is_empty())
        .then(|| match &f2 {
            None => ObserverReport::failed(Status::Error, MISSING_F2.into()),
            Some(f2) => {
                observer_report(&backend, plant, f2, spec.observer_poles.as_deref(), &place)
            }
        });
    let distributed = approach
        .distributed(spec.local_sensors.is_some())
        .then(|| match &f2 {
            None => DistributedReport::failed(Status::Error, MISSING_F2.into()),
            Some(f2) => distributed_section(&backend, scenario, plant, f2, &place),
        });
    let blocked_mode = BlockedModeReport {
        leak_by_direction: leaks,
        ..blocked_mode_report(&design, &design.mode, request, show)
    };
    let mut blocked_modes = vec![blocked_mode.clone()];
    blocked_modes.extend(
        also.iter()
            .map(|m| blocked_mode_report(&design, m, request, show)),
    );
    Ok(DesignReport {
        scenario: request.label.clone(),
        backend: request.backend.name().into(),
        approach,
        nodes: plant.node_count(),
        directed: scenario.network().is_directed(),
        actuators: nodes(plant.actuators()),
        sensors: nodes(plant.sensors()),
        compromised: nodes(plant.compromised()),
        eigenvalues: complex_vec(design.spectrum.values.iter()),
        blocked_mode,
        blocked_modes,
        mode_selection,
        output_feedback: output,
        state_feedback: state,
        observer,
        distributed,
        verification,
        warnings,
        engine: EngineReport {
            name: "dense".into(),
            chosen_because: String::new(),
            solver: if plant.is_symmetric() {
                "full symmetric eigendecomposition"
            } else {
                "full eigendecomposition with left and right vectors"
            }
            .into(),
            computed_modes: design.spectrum.values.len(),
            mode_residuals: None,
            accurate_modes: None,
            work: None,
        },
        error: None,
    })
}

/// State feedback, its verification, and `F2` for the observers when it is proven.
fn state_section<B: Backend>(
    backend: &B,
    design: &BlockingDesign,
    params: &DesignParams,
    show: bool,
    vhat: &Option<Vec<Complex>>,
) -> (
    StateFeedbackReport,
    Option<VerificationReport>,
    Option<DMatrix<f64>>,
) {
    let sf = match design.state_feedback(backend, params) {
        Ok(sf) => sf,
        Err(e) => {
            return (
                StateFeedbackReport::failed(Status::Error, e.to_string()),
                None,
                None,
            );
        }
    };
    let v = verification_report(&sf.verification);
    let report = gain_report(&sf.gain, &sf.verification, show, vhat);
    let mode = (design.mode.index, design.mode.lambda);
    let report = rules::certified_modes(report, std::slice::from_ref(&v), &[mode]);
    let proven = (report.status == Status::Ok).then_some(sf.gain.f2);
    (report, Some(v), proven)
}

/// The `ok` section of a state-feedback gain (before its certificate is judged).
fn gain_report(
    gain: &StateFeedback,
    verification: &Verification,
    show: bool,
    vhat: &Option<Vec<Complex>>,
) -> StateFeedbackReport {
    StateFeedbackReport {
        status: Status::Ok,
        reason: None,
        f2: show.then(|| rows(&gain.f2)),
        v_hat: vhat.clone(),
        closed_loop_eigenvalues: verification
            .closed_loop_eigenvalues
            .as_ref()
            .map(|e| complex_vec(e.iter())),
        formula: Some(formula_name(gain.formula).into()),
        rank: Some(gain.rank()),
        factors: Some(Factors {
            left: rows(&gain.left),
            right: rows(&gain.right),
        }),
        gain_norm: Some(gain.gain_norm()),
        coupling_condition: None,
        robustness: None,
    }
}

/// The further modes a request blocks beside the first (empty for one mode), each by the rules
/// of the first: an index as given, a value snapped to the nearest eigenvalue (with a warning).
fn also_blocked<B: Backend>(
    backend: &B,
    design: &BlockingDesign,
    params: &DesignParams,
    request: &Request,
    warnings: &mut Vec<String>,
) -> Result<Vec<BlockedMode>, PipelineError> {
    let spectrum = &design.spectrum;
    let scale = design.plant.scale();
    let mut indices = vec![design.mode.index];
    for &m in &request.more {
        indices.push(match m {
            ModeRequest::Index(k) => k - 1,
            ModeRequest::Value(z) => {
                let p = spectrum.nearest(z);
                warnings.extend(rules::snap_warning(z, spectrum.values[p], scale));
                p
            }
        });
    }
    obsblock_assign::distinct_modes(spectrum, &indices)?;
    let also = indices[1..]
        .iter()
        .map(|&p| design.also_block(backend, p, params))
        .collect::<Result<Vec<_>, _>>()?;
    check_count(design, &also)?;
    Ok(also)
}

/// The count bound of several modes ([`obsblock_assign::blockable_count`]).
fn check_count(design: &BlockingDesign, also: &[BlockedMode]) -> Result<(), PipelineError> {
    let blocked: Vec<(usize, &BlockingSet)> = std::iter::once(&design.mode)
        .chain(also)
        .map(|m| (m.index, &m.blocking))
        .collect();
    obsblock_assign::blockable_count(design.plant.node_count(), &design.spectrum, &blocked)?;
    Ok(())
}

/// `--block-count`: the `count` modes of least joint gain among the `among` slowest simple
/// nonzero modes (a pair once, by its member of positive imaginary part). Each candidate gets
/// its step by the usual rules; those that cannot be blocked alone are left out, with why. The
/// design's mode becomes the chosen set's first; the others are returned.
fn selected<B: Backend>(
    backend: &B,
    design: &mut BlockingDesign,
    params: &DesignParams,
    count: usize,
    among: usize,
) -> Result<(Vec<BlockedMode>, ModeSelectionReport), PipelineError> {
    let spectrum = &design.spectrum;
    let scale = design.plant.scale();
    let tolerance = params.gap_tolerance() * scale;
    let candidates: Vec<usize> = (0..spectrum.len())
        .filter(|&i| obsblock_assign::is_simple_nontrivial(spectrum, i, tolerance, scale))
        .take(among)
        .collect();
    let mut blockable = Vec::new();
    let mut excluded = Vec::new();
    for &i in &candidates {
        match design.also_block(backend, i, params) {
            Ok(m) => blockable.push(m),
            Err(e) => excluded.push(ExcludedMode {
                index: i + 1,
                reason: e.to_string(),
            }),
        }
    }
    let steps: Vec<obsblock_assign::ModeStep<'_>> = blockable
        .iter()
        .map(|m| obsblock_assign::ModeStep {
            index: m.index,
            vhat: &m.step.vhat,
            g: &m.step.g,
        })
        .collect();
    let search = obsblock_assign::least_gain_sets(backend, spectrum, &steps, count)?;
    let report = ModeSelectionReport {
        count,
        candidates: candidates.iter().map(|i| i + 1).collect(),
        excluded,
        method: search.method.name().into(),
        sets_evaluated: search.evaluated,
        ranked: search
            .ranked
            .iter()
            .map(|s| RankedSet {
                modes: s.members.iter().map(|&c| blockable[c].index + 1).collect(),
                gain: s.gain,
                coupling_condition: s.coupling_condition,
            })
            .collect(),
    };
    let chosen = &search.ranked[0].members;
    let mut picked: Vec<BlockedMode> = Vec::with_capacity(chosen.len());
    for (c, m) in blockable.into_iter().enumerate() {
        if chosen.contains(&c) {
            picked.push(m);
        }
    }
    design.mode = picked.remove(0);
    check_count(design, &picked)?;
    Ok((picked, report))
}

/// One state feedback blocking the design's mode and every mode of `also`: its report, one
/// verification per blocked mode, and `F2` when every one of them is proven.
fn several_state_section<B: Backend>(
    backend: &B,
    design: &BlockingDesign,
    also: &[BlockedMode],
    params: &DesignParams,
    show: bool,
    vhat: &Option<Vec<Complex>>,
) -> (
    StateFeedbackReport,
    Vec<VerificationReport>,
    Option<DMatrix<f64>>,
) {
    let several = match design.state_feedback_several(backend, also, params) {
        Ok(s) => s,
        Err(e) => {
            let failed = StateFeedbackReport::failed(Status::Error, e.to_string());
            return (failed, Vec::new(), None);
        }
    };
    let checked: Vec<VerificationReport> = several
        .verifications
        .iter()
        .map(verification_report)
        .collect();
    let gain = &several.feedback.gain;
    let report = StateFeedbackReport {
        coupling_condition: Some(several.feedback.coupling_condition),
        ..gain_report(gain, &several.verifications[0], show, vhat)
    };
    let report = rules::certified_modes(report, &checked, &blocked_modes(design, also));
    let proven = (report.status == Status::Ok).then(|| gain.f2.clone());
    (report, checked, proven)
}

/// Every blocked mode, the design's first: index and eigenvalue.
fn blocked_modes(design: &BlockingDesign, also: &[BlockedMode]) -> Vec<(usize, C64)> {
    std::iter::once(&design.mode)
        .chain(also)
        .map(|m| (m.index, m.lambda))
        .collect()
}

/// Output feedback (Algorithm 1) blocking the design's mode and every mode of `also`, its
/// verification at each blocked mode, and its state-space gain `F1 C_O` when it is proven.
fn output_section<B: Backend>(
    backend: &B,
    design: &BlockingDesign,
    also: &[BlockedMode],
    params: &DesignParams,
    vhat: &Option<Vec<Complex>>,
) -> (
    OutputFeedbackReport,
    Vec<VerificationReport>,
    Option<DMatrix<f64>>,
) {
    match design.output_feedback_several(backend, also, params) {
        Ok(OutputFeedbackOutcome::Designed(of, verified)) => {
            let checked: Vec<VerificationReport> =
                verified.iter().map(verification_report).collect();
            let report = OutputFeedbackReport {
                status: Status::Ok,
                reason: None,
                kind: None,
                lambda_d: Some(complex_vec(of.lambda_d.iter())),
                f1: Some(rows(&of.f1)),
                v_hat: vhat.clone(),
                closed_loop_eigenvalues: verified[0]
                    .closed_loop_eigenvalues
                    .as_ref()
                    .map(|e| complex_vec(e.iter())),
                condition_co_vh: Some(of.condition),
                lambda_d_choice: Some(of.choice.to_string()),
                stable: checked[0].stable,
                robustness: None,
            };
            let modes = blocked_modes(design, also);
            let report = rules::certified_output(report, &checked, &modes);
            let proven =
                (report.status == Status::Ok).then(|| &of.f1 * design.plant.sensor_matrix());
            (report, checked, proven)
        }
        Ok(OutputFeedbackOutcome::Infeasible(why)) => (
            OutputFeedbackReport {
                kind: Some(rules::infeasibility_kind(&why.kind).into()),
                ..OutputFeedbackReport::failed(Status::Infeasible, why.explanation)
            },
            Vec::new(),
            None,
        ),
        Err(e) => (
            OutputFeedbackReport::failed(Status::Error, e.to_string()),
            Vec::new(),
            None,
        ),
    }
}

/// Distributed observers with the scenario's local sensors, the default (the node and its
/// in-neighbours) where it gives none.
fn distributed_section<B: Backend>(
    backend: &B,
    scenario: &Scenario,
    plant: &Plant,
    f2: &DMatrix<f64>,
    place: &PlaceParams,
) -> DistributedReport {
    let spec = scenario.design();
    let l = plant.laplacian();
    let sets: Vec<Vec<usize>> = plant
        .actuators()
        .iter()
        .map(|a| {
            spec.local_sensors
                .as_ref()
                .and_then(|given| given.get(a).cloned())
                .unwrap_or_else(|| local_sensors(l, *a))
        })
        .collect();
    let poles = spec.observer_poles.as_deref();
    match distributed_observers(backend, l, plant.actuators(), f2, Some(&sets), poles, place) {
        Ok(d) => distributed_report(&d),
        Err(e) => DistributedReport::failed(Status::Error, e.to_string()),
    }
}

/// Why an observer-based approach has no result when state feedback failed.
const MISSING_F2: &str = "needs the state-feedback gain F2, which could not be designed";

/// The dense engine's settings for a request.
fn params_of(scenario: &Scenario, request: &Request) -> DesignParams {
    DesignParams {
        mode: match request.mode {
            None => ModeChoice::SlowestNontrivial,
            Some(ModeRequest::Index(k)) => ModeChoice::Index(k - 1),
            Some(ModeRequest::Value(z)) => ModeChoice::Nearest(z),
        },
        blocking: match request.blocking {
            Blocking::Auto => BlockingRule::Auto,
            Blocking::Compromised => BlockingRule::Compromised,
            Blocking::Cutset => BlockingRule::Cutset,
        },
        output_feedback: OutputFeedbackParams {
            lambda_d: scenario.design().lambda_d.clone(),
            ..Default::default()
        },
        formula: match request.formula {
            Formula::LowRank => GainFormula::LowRank,
            Formula::Full => GainFormula::Full,
        },
        null_space: NullSpaceParams {
            direction: request.direction.rule(),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// `--direction least-leak`: replace the blocked mode's step by the least-leak one and say
/// what each rule's direction leaks (one blocked mode with a choice of `h`).
fn least_leak<B: Backend>(
    backend: &B,
    scenario: &Scenario,
    design: &mut BlockingDesign,
    request: &Request,
) -> Result<Option<DirectionLeaks>, PipelineError> {
    if request.direction != super::options::DirectionChoice::LeastLeak {
        return Ok(None);
    }
    if !request.more.is_empty() || request.select.is_some() {
        return Err(PipelineError::bad_input(
            "the least-leak direction is searched for one blocked mode; block one mode, or choose \
             the closest or least-gain direction",
        ));
    }
    let mode = &design.mode;
    if mode.step.freedom() < 2 {
        return Err(PipelineError::bad_input(format!(
            "mode {} has no choice of h to search (dim null(N4) = 1 at its blocking set): every \
             direction rule gives the same design",
            mode.index + 1
        )));
    }
    let found = obsblock_assign::least_leak_direction(
        backend,
        scenario.network(),
        &design.plant,
        &design.spectrum,
        mode.index,
        &mode.step,
    )?;
    design.mode.step = found.step;
    Ok(Some(DirectionLeaks {
        closest_to_v_p: found.closest_to_mode,
        least_gain: found.least_gain,
        least_leak: found.least_leak,
        gain: found.gain,
        evaluations: found.evaluations,
    }))
}

fn formula_name(f: GainFormula) -> &'static str {
    match f {
        GainFormula::LowRank => "low_rank",
        GainFormula::Full => "full",
    }
}

fn blocked_mode_report(
    design: &BlockingDesign,
    mode: &BlockedMode,
    request: &Request,
    show: bool,
) -> BlockedModeReport {
    let step = &mode.step;
    let (direction, gain_by_direction) = direction_report(request, step.rule_gains);
    BlockedModeReport {
        lambda_p: complex(mode.lambda),
        index: mode.index + 1,
        gap: mode.gap,
        blocking_set: nodes(&mode.blocking.nodes),
        blocking: blocking_name(&mode.blocking).into(),
        reason: mode.blocking.reason.clone(),
        freedom: step.freedom(),
        direction,
        gain_by_direction,
        leak_by_direction: None,
        null_space_method: step.method.name().into(),
        null_space_residual: step.residual,
        blocking_residual: step.blocking_residual,
        g: complex_vec(step.g.iter()),
        v_p: show.then(|| eigenvector(design.spectrum.right.column(mode.index).iter().copied())),
        cutset: cutset_report(&mode.blocking),
        v_hat: show.then(|| complex_vec(step.vhat.iter())),
    }
}

fn observer_report<B: Backend>(
    backend: &B,
    plant: &Plant,
    f2: &DMatrix<f64>,
    poles: Option<&[C64]>,
    place: &PlaceParams,
) -> ObserverReport {
    if plant.sensors().is_empty() {
        return ObserverReport::failed(
            Status::Infeasible,
            "no sensors are given; an observer needs at least one".into(),
        );
    }
    let c_o = plant.sensor_matrix();
    let l = plant.laplacian();
    let designed = observer_gain(backend, l, &c_o, poles, place).map_err(|e| e.to_string());
    let separated = designed.and_then(|d| {
        separation_check(backend, l, &plant.input_matrix(), f2, &d.k, &c_o)
            .map(|s| (d, s))
            .map_err(|e| e.to_string())
    });
    match separated {
        Err(e) => ObserverReport::failed(Status::Error, e),
        Ok((d, separation)) => ObserverReport {
            status: Status::Ok,
            reason: None,
            k: Some(rows(&d.k)),
            poles: Some(complex_vec(d.poles.iter())),
            achieved_poles: Some(complex_vec(d.achieved_poles.iter())),
            method: Some(d.method_name()),
            max_rel_error: Some(d.max_rel_error),
            eigenvector_condition: Some(d.eigenvector_condition),
            gain_norm: Some(d.gain_norm),
            warnings: d.warnings.iter().map(|w| w.to_string()).collect(),
            separation_max_rel_error: Some(separation.max_rel_error),
        },
    }
}

fn distributed_report(d: &DistributedDesign) -> DistributedReport {
    DistributedReport {
        status: Status::Ok,
        reason: None,
        observers: d
            .observers
            .iter()
            .map(|o| LocalObserverReport {
                node: o.node + 1,
                sensors: nodes(&o.sensors),
                k: rows(&o.design.k),
                poles: complex_vec(o.design.poles.iter()),
                achieved_poles: complex_vec(o.design.achieved_poles.iter()),
                max_rel_error: o.design.max_rel_error,
                gain_norm: o.design.gain_norm,
                observability_margin: o.observability.worst.margin,
                feedback: o.feedback.iter().copied().collect(),
                warnings: o.design.warnings.iter().map(|w| w.to_string()).collect(),
            })
            .collect(),
        max_gain_norm: Some(d.max_gain_norm),
        separation_max_rel_error: d.separation.as_ref().map(|s| s.max_rel_error),
    }
}
