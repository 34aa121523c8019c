//! The whole design in one call: open-loop spectrum, choice of mode and blocking set, the
//! null-space step, then state feedback and output feedback with their verifications.

use obsblock_linalg::{Backend, C64};

use crate::verify::{ClosedLoop, Verification, VerifyParams};
use crate::{
    BlockingRule, BlockingSet, DesignError, GainFormula, ModeChoice, ModeStep, Modes,
    NullSpaceParams, NullSpaceStep, OutputFeedbackOutcome, OutputFeedbackParams, Plant,
    SeveralModesFeedback, Spectrum, StateFeedback, several_modes_feedback,
};

/// Every setting of a design, with sensible defaults.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DesignParams {
    /// Which mode to block.
    pub mode: ModeChoice,
    /// Where to block it.
    pub blocking: BlockingRule,
    /// The null-space step.
    pub null_space: NullSpaceParams,
    /// Output feedback (`Lambda_D` and tolerances).
    pub output_feedback: OutputFeedbackParams,
    /// State-feedback formula.
    pub formula: GainFormula,
    /// Verification extras.
    pub verify: VerifyParams,
    /// Relative gap (times `scale`) below which `lambda_p` is not simple; `None` means `1e-8`.
    pub gap_tolerance: Option<f64>,
}

impl DesignParams {
    /// The relative gap tolerance in force (`1e-8` unless set).
    pub fn gap_tolerance(&self) -> f64 {
        self.gap_tolerance.unwrap_or(1e-8)
    }
}

/// The mode chosen for blocking, where it is blocked, and the null-space step for it.
#[derive(Debug, Clone)]
pub struct BlockedMode {
    /// Index of `lambda_p` in the sorted open-loop spectrum.
    pub index: usize,
    /// `lambda_p`.
    pub lambda: C64,
    /// Distance from `lambda_p` to the rest of the spectrum.
    pub gap: f64,
    /// The blocking set and why.
    pub blocking: BlockingSet,
    /// The null-space step.
    pub step: NullSpaceStep,
    /// For [`ModeChoice::SmallestGain`]: every candidate tried, with `||F2||` or why it failed.
    pub candidates: Vec<(usize, Result<f64, DesignError>)>,
}

/// A state-feedback design with its verification.
#[derive(Debug, Clone)]
pub struct StateFeedbackDesign {
    /// The gain.
    pub gain: StateFeedback,
    /// What was checked.
    pub verification: Verification,
}

/// One state feedback blocking several modes (issue 14), with one verification per blocked
/// mode, in the order given (a complex mode covers its conjugate: the gain is real).
#[derive(Debug, Clone)]
pub struct SeveralModesDesign {
    /// The gain and its coupling condition.
    pub feedback: SeveralModesFeedback,
    /// Per blocked mode: its residuals and PBH certificate, the kept eigenpairs (the same set
    /// for every mode: all but the blocked ones).
    pub verifications: Vec<Verification>,
}

/// A plant, its open-loop spectrum and the chosen blocked mode: everything the approaches share.
#[derive(Debug, Clone)]
pub struct BlockingDesign {
    /// The plant.
    pub plant: Plant,
    /// Open-loop eigenstructure of `L`.
    pub spectrum: Spectrum,
    /// The mode to block.
    pub mode: BlockedMode,
}

impl BlockingDesign {
    /// Compute the spectrum, choose the mode and the blocking set, and run the null-space step.
    pub fn new<B: Backend>(
        backend: &B,
        plant: Plant,
        params: &DesignParams,
    ) -> Result<Self, DesignError> {
        let spectrum = Spectrum::compute(backend, &plant)?;
        let mode = choose_mode(backend, &plant, &spectrum, params)?;
        Ok(Self {
            plant,
            spectrum,
            mode,
        })
    }

    /// The state-feedback gain `F2` (low-rank formula unless asked otherwise), verified: every
    /// other open-loop eigenpair must be kept.
    pub fn state_feedback<B: Backend>(
        &self,
        backend: &B,
        params: &DesignParams,
    ) -> Result<StateFeedbackDesign, DesignError> {
        let p = self.mode.index;
        let step = &self.mode.step;
        let gain = match params.formula {
            GainFormula::LowRank => StateFeedback::low_rank(&self.spectrum, p, step)?,
            GainFormula::Full => {
                StateFeedback::full(backend, &self.plant, &self.spectrum, p, step)?
            }
        };
        let pair = self.spectrum.conjugate_of(p);
        let kept: Vec<usize> = (0..self.spectrum.len())
            .filter(|&i| i != p && Some(i) != pair)
            .collect();
        let kept_vectors = self.spectrum.right.select_columns(kept.iter());
        let closed_loop = ClosedLoop {
            gain: &gain.f2,
            gain_norm: gain.gain_norm(),
            lambda_p: step.lambda,
            vhat: &step.vhat,
            v_p: &self.spectrum.right_vector(p),
            kept_values: kept.iter().map(|&i| self.spectrum.values[i]).collect(),
            kept_vectors: &kept_vectors,
            also_blocked: Vec::new(),
        };
        let verification =
            Verification::compute(backend, &self.plant, &closed_loop, &params.verify)?;
        Ok(StateFeedbackDesign { gain, verification })
    }

    /// Mode, blocking set and null-space step of another mode to block beside [`Self::mode`],
    /// by the same rules (the blocking set is chosen, and its conditions checked, per mode).
    ///
    /// # Errors
    /// As [`BlockingDesign::new`] for that mode.
    pub fn also_block<B: Backend>(
        &self,
        backend: &B,
        p: usize,
        params: &DesignParams,
    ) -> Result<BlockedMode, DesignError> {
        if p >= self.spectrum.len() {
            return Err(DesignError::NoSuchMode {
                index: p + 1,
                modes: self.spectrum.len(),
            });
        }
        let (blocking, step) = plan(backend, &self.plant, &self.spectrum, p, params)?;
        Ok(BlockedMode {
            index: p,
            lambda: self.spectrum.values[p],
            gap: self.spectrum.gap(p),
            blocking,
            step,
            candidates: Vec::new(),
        })
    }

    /// The state feedback that blocks [`Self::mode`] and every mode of `also` at once
    /// ([`several_modes_feedback`]), verified mode by mode: each `vhat_i` is an eigenvector of
    /// the closed loop unseen at the compromised nodes, and every other eigenpair is kept.
    ///
    /// # Errors
    /// As [`several_modes_feedback`], or a failed verification step.
    pub fn state_feedback_several<B: Backend>(
        &self,
        backend: &B,
        also: &[BlockedMode],
        params: &DesignParams,
    ) -> Result<SeveralModesDesign, DesignError> {
        let modes: Vec<&BlockedMode> = std::iter::once(&self.mode).chain(also).collect();
        let steps: Vec<ModeStep<'_>> = modes
            .iter()
            .map(|m| ModeStep {
                index: m.index,
                vhat: &m.step.vhat,
                g: &m.step.g,
            })
            .collect();
        let feedback = several_modes_feedback(backend, &self.spectrum, &steps)?;
        let blocked: Vec<usize> = modes
            .iter()
            .flat_map(|m| std::iter::once(m.index).chain(self.spectrum.conjugate_of(m.index)))
            .collect();
        let kept: Vec<usize> = (0..self.spectrum.len())
            .filter(|i| !blocked.contains(i))
            .collect();
        let gain = &feedback.gain;
        let kept_vectors = self.spectrum.right.select_columns(kept.iter());
        let v_ps: Vec<_> = modes
            .iter()
            .map(|m| self.spectrum.right_vector(m.index))
            .collect();
        let loops: Vec<ClosedLoop<'_>> = modes
            .iter()
            .zip(&v_ps)
            .map(|(m, v_p)| ClosedLoop {
                gain: &gain.f2,
                gain_norm: gain.gain_norm(),
                lambda_p: m.step.lambda,
                vhat: &m.step.vhat,
                v_p,
                kept_values: kept.iter().map(|&i| self.spectrum.values[i]).collect(),
                kept_vectors: &kept_vectors,
                also_blocked: modes
                    .iter()
                    .filter(|o| o.index != m.index)
                    .map(|o| o.lambda)
                    .collect(),
            })
            .collect();
        let verifications =
            Verification::compute_each(backend, &self.plant, &loops, &params.verify)?;
        Ok(SeveralModesDesign {
            feedback,
            verifications,
        })
    }

    /// The output-feedback gain `F1` by Algorithm 1, verified, or why none exists.
    pub fn output_feedback<B: Backend>(
        &self,
        backend: &B,
        params: &DesignParams,
    ) -> Result<OutputFeedbackOutcome, DesignError> {
        self.output_feedback_several(backend, &[], params)
    }

    /// The output feedback that blocks [`Self::mode`] and every mode of `also` at once
    /// (`Lambda_D` holds them all), verified mode by mode, or why none exists.
    pub fn output_feedback_several<B: Backend>(
        &self,
        backend: &B,
        also: &[BlockedMode],
        params: &DesignParams,
    ) -> Result<OutputFeedbackOutcome, DesignError> {
        let blocked: Vec<&BlockedMode> = std::iter::once(&self.mode).chain(also).collect();
        OutputFeedbackOutcome::design(
            backend,
            &self.plant,
            &self.spectrum,
            &blocked,
            &params.output_feedback,
            &params.verify,
        )
    }
}

/// Mode, blocking set and null-space step for one candidate index.
pub(crate) fn plan<B: Backend>(
    backend: &B,
    plant: &Plant,
    spectrum: &Spectrum,
    p: usize,
    params: &DesignParams,
) -> Result<(BlockingSet, NullSpaceStep), DesignError> {
    spectrum.require_simple(p, params.gap_tolerance(), plant.scale(), "lambda_p")?;
    let blocking = BlockingSet::choose(
        backend,
        plant,
        spectrum,
        p,
        params.blocking,
        params.gap_tolerance(),
    )?;
    let step = NullSpaceStep::compute(
        backend,
        plant,
        spectrum,
        p,
        &blocking.nodes,
        &params.null_space,
    )?;
    Ok((blocking, step))
}

fn choose_mode<B: Backend>(
    backend: &B,
    plant: &Plant,
    spectrum: &Spectrum,
    params: &DesignParams,
) -> Result<BlockedMode, DesignError> {
    let finish = |p: usize, candidates| -> Result<BlockedMode, DesignError> {
        let (blocking, step) = plan(backend, plant, spectrum, p, params)?;
        Ok(BlockedMode {
            index: p,
            lambda: spectrum.values[p],
            gap: spectrum.gap(p),
            blocking,
            step,
            candidates,
        })
    };
    match params.mode {
        ModeChoice::Nearest(z) => finish(spectrum.nearest(z), Vec::new()),
        ModeChoice::SlowestNontrivial => {
            let tolerance = params.gap_tolerance() * plant.scale();
            match crate::slowest_nontrivial(spectrum, spectrum.len(), tolerance, plant.scale()) {
                Some(p) => finish(p, Vec::new()),
                None => Err(DesignError::InvalidPlant {
                    reason: "no eigenvalue of L other than the consensus mode 0 is simple, so none can be \
                             blocked by default; give a mode by value (lambda_p)"
                        .into(),
                }),
            }
        }
        ModeChoice::Index(i) if i < spectrum.len() => finish(i, Vec::new()),
        ModeChoice::Index(i) => Err(DesignError::NoSuchMode {
            index: i + 1,
            modes: spectrum.len(),
        }),
        ModeChoice::SmallestGain => {
            let n = spectrum.len();
            let simple: Vec<usize> = (0..n)
                .filter(|&i| spectrum.gap(i) >= params.gap_tolerance() * plant.scale())
                .collect();
            // One representative per conjugate pair (the one with positive imaginary part).
            let mut candidates: Vec<usize> = simple
                .into_iter()
                .filter(|&i| spectrum.values[i].im >= 0.0)
                .collect();
            if n > 60 {
                candidates.truncate(10);
            }
            let mut tried = Vec::new();
            let mut best: Option<(usize, f64)> = None;
            for &p in &candidates {
                let outcome = plan(backend, plant, spectrum, p, params)
                    .and_then(|(_, step)| StateFeedback::low_rank(spectrum, p, &step))
                    .map(|g| g.gain_norm());
                if let Ok(norm) = outcome
                    && best.is_none_or(|(_, b)| norm < b)
                {
                    best = Some((p, norm));
                }
                tried.push((p, outcome));
            }
            match best {
                Some((p, _)) => finish(p, tried),
                None => match tried.into_iter().next() {
                    Some((_, Err(e))) => Err(e),
                    _ => Err(DesignError::InvalidPlant {
                        reason: "no simple eigenvalue to block".into(),
                    }),
                },
            }
        }
    }
}
