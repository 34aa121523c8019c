//! The sparse engine: Krylov eigenpairs, bordered sparse solves and low-rank gains
//! (obsblock-sparse), reported in the same [`DesignReport`] as the dense engine. Up to
//! [`obsblock_assign::VerifyParams::dense_limit`] nodes its gains are verified by the dense
//! engine's own verification (closed-loop spectrum, PBH margins, stability); above, by the
//! `O(nnz)` certificates, judged by the same tolerance.

use nalgebra::{DMatrix, DVector};
use obsblock_assign::{
    BlockingRequest, BlockingRule, BlockingSet, ClosedLoop, Modes, Verification, VerifyParams,
    distance_to_spectrum,
};
use obsblock_graph::{Blocking, Scenario};
use obsblock_linalg::{C64, Faer};
use obsblock_sparse::{
    Certificate, LowRankGain, SolverPath, SparseDesign, SparseModeChoice, SparseParams, SparsePlant,
};

use super::convert::{
    blocking_name, certificate_report, complex, complex_vec, cutset_report, direction_report,
    eigenvector, nodes, rows, verification_report,
};
use super::options::{ModeRequest, Request};
use super::report::*;
use super::{PipelineError, rules};

/// Run the sparse engine.
pub(crate) fn run(scenario: &Scenario, request: &Request) -> Result<DesignReport, PipelineError> {
    let roles = scenario.roles();
    let plant = SparsePlant::from_network(
        scenario.network(),
        roles.actuators(),
        &request.sensors,
        roles.compromised(),
    )?;
    let index = |m: &ModeRequest| match m {
        ModeRequest::Index(k) => Ok(k - 1),
        ModeRequest::Value(_) => Err(PipelineError::bad_input(
            "the sparse engine takes further modes to block by index (--mode-index 2,3)",
        )),
    };
    let also_block = request.more.iter().map(index).collect::<Result<_, _>>()?;
    let params = SparseParams {
        mode: match request.mode {
            None => SparseModeChoice::SlowestNontrivial,
            Some(ModeRequest::Index(k)) => SparseModeChoice::Index(k - 1),
            Some(ModeRequest::Value(z)) => SparseModeChoice::Nearest(z),
        },
        also_block,
        lu_flop_limit: request.lu_flop_limit,
        path: request.solver.path(),
        null_space: obsblock_sparse::SparseNullSpaceParams {
            direction: request.direction.rule(),
            ..Default::default()
        },
        ..Default::default()
    };
    // One blocking set per blocked mode, in the order the design asks for them.
    let mut blocking: Vec<BlockingSet> = Vec::new();
    let design = SparseDesign::with_blocking(plant, &params, &mut |plant, lambda, complex| {
        let set = choose_blocking(plant, request.blocking, lambda, complex)?;
        let nodes = set.nodes.clone();
        blocking.push(set);
        Ok(nodes)
    })?;
    if blocking.len() != 1 + design.also.len() {
        return Err(PipelineError::bad_input(
            "the sparse engine chose no blocking set for some blocked mode",
        ));
    }
    let n = design.plant.node_count();
    let blocked: Vec<(usize, &BlockingSet)> =
        design.blocked().map(|(i, _, _)| i).zip(&blocking).collect();
    obsblock_assign::blockable_count(n, &design.modes, &blocked)?;
    let small = (n <= VerifyParams::default().dense_limit)
        .then(|| crate::plant_of(scenario).and_then(|p| p.with_sensors(request.sensors.clone())))
        .transpose()?;
    let run = Run {
        scenario,
        request,
        show: request.full || n <= super::FULL_MATRIX_LIMIT,
        design,
        blocking,
        small,
    };
    let mut verification = Verifications {
        state_feedback: None,
        output_feedback: None,
        state_feedback_per_mode: Vec::new(),
        output_feedback_per_mode: Vec::new(),
    };
    let mut warnings = Vec::new();
    let state = if request.approach.state() {
        Some(run.state(&mut verification, &mut warnings)?)
    } else {
        None
    };
    let output = if request.approach.output() {
        Some(run.output(&mut verification, &mut warnings)?)
    } else {
        None
    };
    Ok(run.report(state, output, verification, warnings))
}

/// A sparse design and what its report sections need.
struct Run<'a> {
    scenario: &'a Scenario,
    request: &'a Request,
    /// Give vectors and full matrices (size limit or `--full`).
    show: bool,
    design: SparseDesign,
    /// The blocking set of each blocked mode, in the order of [`SparseDesign::blocked`].
    blocking: Vec<BlockingSet>,
    /// The dense plant, for the dense engine's verification of a small design.
    small: Option<obsblock_assign::Plant>,
}

impl Run<'_> {
    fn vhat(&self) -> Option<Vec<Complex>> {
        self.show.then(|| complex_vec(self.design.step.vhat.iter()))
    }

    /// State feedback: the low-rank `F2` and its verification, mode by mode.
    fn state(
        &self,
        checked: &mut Verifications,
        warnings: &mut Vec<String>,
    ) -> Result<StateFeedbackReport, PipelineError> {
        let sf = match self.design.state_feedback() {
            Ok(sf) => sf,
            Err(e) => return Ok(StateFeedbackReport::failed(Status::Error, e.to_string())),
        };
        let f2 = (self.show || self.small.is_some()).then(|| sf.gain.to_dense());
        let certificates = std::iter::once(&sf.certificate).chain(&sf.also_certificates);
        let (per_mode, closed) = self.verify_each(f2.as_ref(), certificates)?;
        let report = StateFeedbackReport {
            status: Status::Ok,
            reason: None,
            f2: f2.as_ref().filter(|_| self.show).map(rows),
            v_hat: self.vhat(),
            closed_loop_eigenvalues: closed,
            formula: Some("low_rank".into()),
            rank: Some(sf.gain.rank()),
            factors: Some(Factors {
                left: rows(&sf.gain.left),
                right: rows(&sf.gain.right),
            }),
            gain_norm: Some(sf.gain.frobenius_norm()),
            coupling_condition: sf.coupling_condition,
            robustness: self.robustness(&sf.gain, "state feedback", warnings),
        };
        let report = rules::certified_modes(report, &per_mode, &self.blocked_modes());
        checked.state_feedback = per_mode.first().cloned();
        if per_mode.len() > 1 {
            checked.state_feedback_per_mode = per_mode;
        }
        Ok(report)
    }

    /// Output feedback: the shared precheck, Algorithm 1 over the computed modes (every blocked
    /// mode in `Lambda_D`), verification mode by mode.
    fn output(
        &self,
        checked: &mut Verifications,
        warnings: &mut Vec<String>,
    ) -> Result<OutputFeedbackReport, PipelineError> {
        let design = &self.design;
        let sensed: Vec<obsblock_assign::SensedMode<'_>> = design
            .blocked()
            .zip(&self.blocking)
            .map(
                |((index, lambda, step), blocking)| obsblock_assign::SensedMode {
                    lambda,
                    complex: !design.modes.is_real(index),
                    vhat: &step.vhat,
                    blocking,
                },
            )
            .collect();
        let tolerance = obsblock_assign::OutputFeedbackParams::default().singular_tolerance;
        let sensors = design.plant.sensors();
        let precheck = match obsblock_assign::precheck(&Faer, sensors, &sensed, tolerance) {
            Ok(precheck) => precheck,
            Err(e) => return Ok(OutputFeedbackReport::failed(Status::Error, e.to_string())),
        };
        if let Some(why) = precheck {
            return Ok(OutputFeedbackReport {
                kind: Some(rules::infeasibility_kind(&why.kind).into()),
                ..OutputFeedbackReport::failed(Status::Infeasible, why.explanation)
            });
        }
        let lambda_d = self.scenario.design().lambda_d.clone();
        let of = match design.output_feedback(lambda_d.as_deref(), tolerance) {
            Ok(of) => of,
            Err(e @ obsblock_sparse::SparseError::SingularSensing { .. }) => {
                // Condition 3 of Theorem 1 fails for every admissible (or the given) Lambda_D.
                let kind = match lambda_d {
                    Some(_) => "singular_for_given_lambda_d",
                    None => "singular_for_every_choice",
                };
                return Ok(OutputFeedbackReport {
                    kind: Some(kind.into()),
                    ..OutputFeedbackReport::failed(Status::Infeasible, e.to_string())
                });
            }
            Err(e) => return Ok(OutputFeedbackReport::failed(Status::Error, e.to_string())),
        };
        let gain = self.small.as_ref().map(|p| &of.f1 * p.sensor_matrix());
        let certificates = std::iter::once(&of.certificate).chain(&of.also_certificates);
        let (mut per_mode, closed) = self.verify_each(gain.as_ref(), certificates)?;
        for v in &mut per_mode {
            v.gain_norm = of.f1.norm();
        }
        let choice = match lambda_d {
            Some(_) => "given",
            None => "best conditioned among the slowest modes",
        };
        let report = OutputFeedbackReport {
            status: Status::Ok,
            reason: None,
            kind: None,
            lambda_d: Some(complex_vec(of.lambda_d.iter())),
            f1: Some(rows(&of.f1)),
            v_hat: self.vhat(),
            closed_loop_eigenvalues: closed,
            condition_co_vh: Some(of.condition),
            lambda_d_choice: Some(choice.into()),
            stable: per_mode[0].stable,
            robustness: self.robustness(
                &LowRankGain::output_feedback(&of.f1, sensors, design.plant.node_count()),
                "output feedback",
                warnings,
            ),
        };
        let report = rules::certified_output(report, &per_mode, &self.blocked_modes());
        checked.output_feedback = per_mode.first().cloned();
        if per_mode.len() > 1 {
            checked.output_feedback_per_mode = per_mode;
        }
        Ok(report)
    }

    /// `--robustness`: the leak section of `gain`, or a warning saying why not.
    fn robustness(
        &self,
        gain: &LowRankGain,
        what: &str,
        warnings: &mut Vec<String>,
    ) -> Option<RobustnessReport> {
        if !self.request.robustness {
            return None;
        }
        let network = self.scenario.network();
        super::robustness::sparse_section(network, &self.design, gain, (what, self.show), warnings)
    }

    /// Every blocked mode, the first first: index and eigenvalue.
    fn blocked_modes(&self) -> Vec<(usize, C64)> {
        self.design
            .blocked()
            .map(|(i, lambda, _)| (i, lambda))
            .collect()
    }

    /// The verification of one gain at every blocked mode ([`Self::verify`] with that mode's
    /// certificate, `certificates` in [`SparseDesign::blocked`] order), and the closed-loop
    /// eigenvalues where computed.
    fn verify_each<'c>(
        &self,
        gain: Option<&DMatrix<f64>>,
        certificates: impl Iterator<Item = &'c Certificate>,
    ) -> Result<(Vec<VerificationReport>, Option<Vec<Complex>>), PipelineError> {
        let blocked: Vec<(usize, C64, &DVector<C64>)> = self
            .design
            .blocked()
            .map(|(i, lambda, step)| (i, lambda, &step.vhat))
            .collect();
        let mut per_mode = Vec::with_capacity(blocked.len());
        let mut closed = None;
        for (&mode, certificate) in blocked.iter().zip(certificates) {
            let others = blocked
                .iter()
                .filter(|o| o.0 != mode.0)
                .map(|o| o.1)
                .collect();
            let (v, eigenvalues) = self.verify(gain, certificate, mode, others)?;
            closed = closed.or(eigenvalues);
            per_mode.push(v);
        }
        Ok((per_mode, closed))
    }

    /// The verification of a sparse gain (`F` as a dense q x n matrix) for one blocked mode
    /// (index, `lambda`, `vhat`; `others` the other blocked eigenvalues): the dense engine's on
    /// a small plant, the `O(nnz)` certificate otherwise; and the closed-loop eigenvalues,
    /// where computed.
    fn verify(
        &self,
        gain: Option<&DMatrix<f64>>,
        certificate: &Certificate,
        (index, lambda, vhat): (usize, C64, &DVector<C64>),
        others: Vec<C64>,
    ) -> Result<(VerificationReport, Option<Vec<Complex>>), PipelineError> {
        let design = &self.design;
        let plant = &design.plant;
        let (Some(dense), Some(gain)) = (self.small.as_ref(), gain) else {
            return Ok((
                certificate_report(certificate, plant.node_count(), plant.scale()),
                None,
            ));
        };
        let kept: Vec<C64> = certificate.kept.iter().map(|&(z, _)| z).collect();
        let kept_vectors = kept_vectors(design, &kept);
        let cl = ClosedLoop {
            gain,
            gain_norm: certificate.gain_norm,
            lambda_p: lambda,
            vhat,
            v_p: &design.modes.right_vector(index),
            kept_vectors: &kept_vectors,
            kept_values: kept,
            also_blocked: others,
        };
        let v = Verification::compute(&Faer, dense, &cl, &VerifyParams::default())?;
        let closed = v
            .closed_loop_eigenvalues
            .as_ref()
            .map(|e| complex_vec(e.iter()));
        Ok((verification_report(&v), closed))
    }

    /// The whole report.
    fn report(
        self,
        state: Option<StateFeedbackReport>,
        output: Option<OutputFeedbackReport>,
        verification: Verifications,
        mut warnings: Vec<String>,
    ) -> DesignReport {
        let Self {
            scenario,
            request,
            show,
            design,
            blocking,
            ..
        } = self;
        let plant = &design.plant;
        let modes = &design.modes;
        let skipped = rules::sparse_skips(request);
        if let Some(ModeRequest::Value(z)) = request.mode {
            warnings.extend(rules::snap_warning(z, design.lambda, plant.scale()));
        }
        let highest = design.blocked().map(|(i, _, _)| i).max().unwrap_or(0);
        if highest >= modes.ordered {
            warnings.push(format!(
                "mode {} is numbered among the {} computed modes nearest 0, by real part, but only the first {} are \
                 proven to be the slowest of this directed network (a Gershgorin bound): a mode of smaller real part \
                 and larger imaginary part may be missing below it, and the dense engine would then number it \
                 differently; use the dense engine or give the mode by value",
                highest + 1,
                modes.len(),
                modes.ordered
            ));
        }
        let gaps = std::iter::once(design.gap).chain(design.also.iter().map(|m| m.gap));
        let blocked_modes: Vec<BlockedModeReport> = design
            .blocked()
            .zip(&blocking)
            .zip(gaps)
            .map(|(((index, lambda, step), blocking), gap)| {
                let (direction, gain_by_direction) = direction_report(request, step.rule_gains);
                BlockedModeReport {
                    lambda_p: complex(lambda),
                    index: index + 1,
                    gap,
                    blocking_set: nodes(&step.blocking_set),
                    blocking: blocking_name(blocking).into(),
                    reason: blocking.reason.clone(),
                    freedom: step.freedom(),
                    direction,
                    gain_by_direction,
                    leak_by_direction: None,
                    null_space_method: "bordered".into(),
                    null_space_residual: step.residual,
                    blocking_residual: step.blocking_residual,
                    g: complex_vec(step.g.iter()),
                    v_p: show.then(|| eigenvector(modes.right.column(index).iter().copied())),
                    cutset: cutset_report(blocking),
                    v_hat: show.then(|| complex_vec(step.vhat.iter())),
                }
            })
            .collect();
        DesignReport {
            scenario: request.label.clone(),
            backend: request.backend.name().into(),
            approach: request.approach,
            nodes: plant.node_count(),
            directed: scenario.network().is_directed(),
            actuators: nodes(plant.actuators()),
            sensors: nodes(plant.sensors()),
            compromised: nodes(plant.compromised()),
            eigenvalues: complex_vec(modes.values.iter()),
            blocked_mode: blocked_modes[0].clone(),
            blocked_modes,
            mode_selection: None,
            output_feedback: output,
            state_feedback: state,
            observer: skipped
                .filter(|_| !plant.sensors().is_empty())
                .map(|why| ObserverReport::failed(Status::Skipped, why.into())),
            distributed: skipped
                .filter(|_| scenario.design().local_sensors.is_some())
                .map(|why| DistributedReport::failed(Status::Skipped, why.into())),
            verification,
            warnings,
            engine: EngineReport {
                name: "sparse".into(),
                chosen_because: String::new(),
                solver: match (design.path, plant.is_symmetric()) {
                    (SolverPath::Lu, _) => "shift-invert Arnoldi + bordered sparse LU",
                    (_, true) => "thick-restart Lanczos + deflated CG",
                    (_, false) => {
                        "thick-restart Arnoldi by products + Gauss-Seidel-preconditioned GMRES"
                    }
                }
                .into(),
                computed_modes: modes.len(),
                mode_residuals: Some(modes.residuals.clone()),
                accurate_modes: Some(modes.accurate),
                work: Some(Work {
                    eigen: modes.work,
                    cg_iterations: design.blocked().map(|(_, _, s)| s.solve_iterations).sum(),
                }),
            },
            error: None,
        }
    }
}

/// Eigenvectors of the kept values among the computed modes (`vhat` and its conjugate stand in
/// for `lambda_p`'s pair in `Lambda_D`; they are never kept values).
fn kept_vectors(design: &SparseDesign, kept: &[C64]) -> DMatrix<C64> {
    let modes = &design.modes;
    let n = design.plant.node_count();
    let mut v = DMatrix::zeros(n, kept.len());
    for (c, &z) in kept.iter().enumerate() {
        let col: DVector<C64> = modes.right_vector(modes.nearest(z));
        v.set_column(c, &col);
    }
    v
}

/// The blocking set by the rule both engines share, on the structure of `L` in the canonical
/// order ([`obsblock_assign::structure`]); the cutset condition on `L[V_2, V_2]` as a dense
/// block, up to the dense limit.
fn choose_blocking(
    plant: &SparsePlant,
    rule: Blocking,
    lambda: C64,
    complex: bool,
) -> Result<BlockingSet, obsblock_sparse::SparseError> {
    // `L` in CSR only where the rule needs it (the cutset): an unweighted network's plant
    // builds it again from its product kernel.
    let structure = || {
        let l = plant.laplacian();
        let arcs = (0..plant.node_count())
            .flat_map(|k| {
                let (cols, vals) = l.row(k);
                cols.iter()
                    .zip(vals)
                    .filter(move |&(&i, &a)| i != k && a != 0.0)
                    .map(move |(&i, _)| (i, k))
            })
            .collect();
        obsblock_assign::structure(plant.node_count(), arcs)
    };
    let request = BlockingRequest {
        structure: &structure,
        actuators: plant.actuators(),
        compromised: plant.compromised(),
        lambda,
        complex,
        rule: match rule {
            Blocking::Auto => BlockingRule::Auto,
            Blocking::Compromised => BlockingRule::Compromised,
            Blocking::Cutset => BlockingRule::Cutset,
        },
        tolerance: obsblock_assign::DesignParams::default().gap_tolerance() * plant.scale(),
    };
    let set = BlockingSet::decide(&request, &mut |v2| {
        let limit = obsblock_sparse::DENSE_LIMIT;
        if v2.len() > limit {
            return Err(obsblock_assign::DesignError::InvalidPlant {
                reason: format!(
                    "the cutset condition needs the spectrum of L[V_2, V_2], {} nodes on the compromised \
                     side, above the dense limit of {limit}; block at the compromised nodes (more actuators)",
                    v2.len()
                ),
            });
        }
        let mut index = vec![usize::MAX; plant.node_count()];
        for (i, &k) in v2.iter().enumerate() {
            index[k] = i;
        }
        let mut block = DMatrix::<f64>::zeros(v2.len(), v2.len());
        let l = plant.laplacian();
        for (i, &r) in v2.iter().enumerate() {
            let (cols, vals) = l.row(r);
            for (&c, &a) in cols.iter().zip(vals) {
                if index[c] != usize::MAX {
                    block[(i, index[c])] = a;
                }
            }
        }
        distance_to_spectrum(&Faer, &block, plant.is_symmetric(), lambda)
    })?;
    Ok(set)
}
