//! The feasibility map (issue 14): for each mode of `L`, whether it can be blocked at the
//! compromised nodes and at a minimum vertex cutset, the gain `||F2||_F` of blocking it alone
//! there, how visible it is today (`||C_A v_p|| / ||v_p||`), and whether output feedback can
//! block it with the given sensors (the conditions no `Lambda_D` can repair: Theorem 1's sensor
//! count and Corollary 2). Each entry costs one or two bordered solves of order `n + 1`.

use obsblock_linalg::{Backend, C64};

use crate::design::plan;
use crate::{
    BlockingRule, DesignError, DesignParams, Modes, Plant, SensedMode, Spectrum, StateFeedback,
    precheck,
};

/// What blocking one mode would take.
#[derive(Debug, Clone)]
pub struct ModeFeasibility {
    /// Index in the ascending spectrum (0-based).
    pub index: usize,
    /// The eigenvalue.
    pub lambda: C64,
    /// Distance to the nearest other eigenvalue.
    pub gap: f64,
    /// `||C_A v_p|| / ||v_p||`: how much of the mode the adversary sees today.
    pub visibility: f64,
    /// Blocking at the compromised nodes: `||F2||_F` of the single-mode gain, or why not.
    pub at_compromised: Result<f64, DesignError>,
    /// Blocking at a minimum vertex cutset: the same, or why not.
    pub at_cutset: Result<f64, DesignError>,
    /// Output feedback with the plant's sensors: `None` when it may exist (a `Lambda_D` still has
    /// to be found), else why it cannot. Judged at the compromised nodes when the mode can be
    /// blocked there, else at the cutset.
    pub output_feedback: Option<String>,
}

/// The feasibility of blocking each mode of `modes` (indices into `spectrum`; a complex mode
/// stands for its pair), by the rules and tolerances of `params`.
///
/// # Errors
/// [`DesignError::NoSuchMode`] for an index outside the spectrum.
pub fn feasibility_map<B: Backend>(
    backend: &B,
    plant: &Plant,
    spectrum: &Spectrum,
    modes: &[usize],
    params: &DesignParams,
) -> Result<Vec<ModeFeasibility>, DesignError> {
    if let Some(&p) = modes.iter().find(|&&p| p >= spectrum.len()) {
        return Err(DesignError::NoSuchMode {
            index: p + 1,
            modes: spectrum.len(),
        });
    }
    modes
        .iter()
        .map(|&p| -> Result<ModeFeasibility, DesignError> {
            let at = |rule| {
                let params = DesignParams {
                    blocking: rule,
                    ..params.clone()
                };
                plan(backend, plant, spectrum, p, &params).and_then(|(set, step)| {
                    let gain = StateFeedback::low_rank(spectrum, p, &step)?;
                    Ok((set, step, gain.gain_norm()))
                })
            };
            let compromised = at(BlockingRule::Compromised);
            let cutset = at(BlockingRule::Cutset);
            let output_feedback = match compromised.as_ref().or(cutset.as_ref()) {
                Ok((set, step, _)) => {
                    let mode = SensedMode {
                        lambda: spectrum.values[p],
                        complex: !spectrum.is_real(p),
                        vhat: &step.vhat,
                        blocking: set,
                    };
                    let tolerance = params.output_feedback.singular_tolerance;
                    match precheck(backend, plant.sensors(), &[mode], tolerance) {
                        Ok(why) => why.map(|why| why.explanation),
                        Err(e) => Some(format!("not decided: the sensing check failed ({e})")),
                    }
                }
                Err(e) => Some(format!(
                    "no state feedback blocks it either (at the compromised nodes: {}; at a cutset: {e})",
                    compromised.as_ref().err().map(ToString::to_string).unwrap_or_default()
                )),
            };
            Ok(ModeFeasibility {
                index: p,
                lambda: spectrum.values[p],
                gap: spectrum.gap(p),
                visibility: plant.visibility(&spectrum.right_vector(p)),
                at_compromised: compromised.map(|(_, _, norm)| norm),
                at_cutset: cutset.map(|(_, _, norm)| norm),
                output_feedback,
            })
        })
        .collect()
}
