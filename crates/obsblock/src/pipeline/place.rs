//! [`place`]: pole placement for any real system `(A, B)`, `eig(A - B K) = poles`, full or
//! partial, as a [`PlaceReport`] (the `obsblock place --json` output, and what the Python
//! bindings' `placement` returns).

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64};
use obsblock_observer::{PartialPlacement, PlaceError, PlaceParams, Placement};
use serde::{Deserialize, Serialize};

use super::convert::{complex_vec, rows};
use super::{BackendChoice, Complex, PipelineError, Rows};

/// What a placement can be asked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlaceOptions {
    /// Move only the `poles.len()` slowest modes of `A` (largest real parts) and keep the others.
    pub partial: bool,
    /// Which backend.
    pub backend: BackendChoice,
}

/// A placement and its diagnostics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaceReport {
    /// `K` (inputs x states), `u = -K x`.
    pub gain: Rows,
    /// The eigenvalues of `A - B K`, matched to the requested poles.
    pub computed_poles: Vec<Complex>,
    /// The requested poles.
    pub requested_poles: Vec<Complex>,
    /// Each pole's relative error (relative to `max(|p|, 1e-3 * ||A||)`); the largest is
    /// `max_rel_error`.
    pub relative_errors: Vec<f64>,
    /// Largest relative error of a placed pole.
    pub max_rel_error: f64,
    /// The error the eigenvector conditioning predicts.
    pub predicted_error: f64,
    /// Condition number of the closed-loop eigenvector matrix.
    pub eigenvector_condition: f64,
    /// `||K||_F`.
    pub gain_norm: f64,
    /// KNV sweeps.
    pub iterations: usize,
    /// Whether the sweeps converged.
    pub converged: bool,
    /// The placement method.
    pub method: String,
    /// Whether the placed poles are within their predicted accuracy.
    pub accurate: bool,
    /// Warnings, in words.
    pub warnings: Vec<String>,
    /// The backend.
    pub backend: String,
    /// For partial placement: which modes moved and how well the others were kept; `null` for a
    /// full placement.
    pub partial: Option<PartialReport>,
}

/// The partial-placement extras.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartialReport {
    /// The modes of `A` that moved.
    pub moved_modes: Vec<Complex>,
    /// Largest relative change of a kept mode (dense check), where computed.
    pub kept_max_error: Option<f64>,
    /// Residual of the kept invariant subspace.
    pub invariance_residual: f64,
    /// Residual of the moved modes' left eigenpairs.
    pub modal_residual: f64,
}

/// Place `poles` for `(A, B)`: a gain `K` with `eig(A - B K) = poles` (python-control's
/// convention), or with [`PlaceOptions::partial`] one that moves only the slowest modes.
///
/// # Errors
/// [`PipelineError::BadInput`] with the placement's reason (shapes, non-finite entries, pole
/// count, a pole without conjugate, an uncontrollable mode, ...) and what to do.
pub fn place(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[C64],
    options: &PlaceOptions,
) -> Result<PlaceReport, PipelineError> {
    match options.backend {
        BackendChoice::Nalgebra => place_on(&obsblock_linalg::Nalgebra, a, b, poles, options),
        BackendChoice::Faer => place_on(&obsblock_linalg::Faer, a, b, poles, options),
    }
}

fn place_on<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[C64],
    options: &PlaceOptions,
) -> Result<PlaceReport, PipelineError> {
    let params = PlaceParams::default();
    let (placement, partial) = if options.partial {
        let p = obsblock_observer::place_slowest(backend, a, b, poles, &params)
            .map_err(|e| refused(e, true))?;
        (p.placement.clone(), Some(p))
    } else {
        let p = obsblock_observer::place(backend, a, b, poles, &params)
            .map_err(|e| refused(e, false))?;
        (p, None)
    };
    Ok(report(&placement, partial.as_ref(), B::NAME))
}

fn refused(e: PlaceError, partial: bool) -> PipelineError {
    use obsblock_observer::PlaceError as E;
    let hint = match &e {
        E::Uncontrollable { .. } if !partial => {
            Some("partial placement with fewer poles keeps the modes that B cannot move")
        }
        E::PoleCount { .. } if partial => Some(
            "a complex-conjugate pair of modes moves together: give one more pole, or one fewer",
        ),
        E::PoleCount { .. } => {
            Some("give one pole per state, or use partial placement to move only the slowest modes")
        }
        E::Multiplicity { .. } => Some("perturb repeated poles slightly (e.g. -2 and -2.001)"),
        _ => None,
    };
    PipelineError::BadInput {
        message: e.to_string(),
        hint: hint.map(str::to_string),
    }
}

fn report(p: &Placement, partial: Option<&PartialPlacement>, backend: &str) -> PlaceReport {
    PlaceReport {
        gain: rows(&p.gain),
        computed_poles: complex_vec(&p.achieved_poles),
        requested_poles: complex_vec(&p.poles),
        relative_errors: p.rel_errors.clone(),
        max_rel_error: p.max_rel_error,
        predicted_error: p.predicted_error,
        eigenvector_condition: p.eigenvector_condition,
        gain_norm: p.gain_norm,
        iterations: p.iterations,
        converged: p.converged,
        method: p.method.name().into(),
        accurate: p.is_accurate(),
        warnings: p.warnings.iter().map(|w| w.to_string()).collect(),
        backend: backend.into(),
        partial: partial.map(|q| PartialReport {
            moved_modes: complex_vec(&q.moved_modes),
            kept_max_error: q.kept_max_error,
            invariance_residual: q.invariance_residual,
            modal_residual: q.modal_residual,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_backends_place_and_refuse_alike() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let poles = [C64::new(-1.0, 2.0), C64::new(-1.0, -2.0)];
        for backend in [BackendChoice::Nalgebra, BackendChoice::Faer] {
            let options = PlaceOptions {
                partial: false,
                backend,
            };
            let r = place(&a, &b, &poles, &options).unwrap();
            assert!(r.accurate && r.max_rel_error < 1e-12 && r.partial.is_none());
            let e = place(&a, &b, &poles[..1], &options).unwrap_err();
            assert!(e.hint().is_some(), "{e}");
        }
    }
}
