//! The adversary's view: what the compromised nodes can and cannot tell apart.
//!
//! A blocking design makes the mode `-lambda_p` unobservable from `y_A = C_A x`: its closed-loop
//! eigenvector `vhat` is zero at the compromised nodes. Two initial states that differ by a
//! multiple of `vhat` (for observer-based loops with every observer's initial estimate shifted
//! by the same amount, so the estimation errors are equal) then produce the same `y_A(t)` for all
//! time: the difference evolves as `alpha e^(-lambda_p t) vhat`, which `C_A` does not see. In the
//! open loop `vhat` is not an eigenvector of `L`, the difference spreads to the compromised nodes
//! and the adversary tells the runs apart. [`adversary_check`] runs all four simulations and
//! reports the differences relative to the size of the outputs.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::Backend;

use crate::SimError;
use crate::closed_loop::{ClosedLoop, InitialState};
use crate::error::check_finite_vector;
use crate::exact::simulate_exact;
use crate::grid::TimeGrid;
use crate::network::Controller;
use crate::operator::LinearOperator;
use crate::trace::Trace;

/// The four runs of the adversary check and the differences they show.
#[derive(Debug, Clone)]
pub struct AdversaryCheck {
    /// The shift `alpha`: run 2 starts at `x(0) + alpha vhat`.
    pub shift: f64,
    /// Closed loop from `x(0)` and from `x(0) + alpha vhat`.
    pub closed: [Trace; 2],
    /// Open loop from the same two states.
    pub open: [Trace; 2],
    /// Closed loop: `max_t |y_A1 - y_A2|` over `max_t |y_A1|` (max over compromised nodes).
    pub adversary_difference: f64,
    /// Closed loop: the same for the operator's outputs `y_O`.
    pub operator_difference: f64,
    /// Closed loop: the same for the full state `x` (the runs really are different).
    pub state_difference: f64,
    /// Open loop: the same for `y_A` (what the adversary would see without the controller).
    pub open_loop_difference: f64,
    /// `|y_A1 - y_A2|_inf` per sample, closed loop.
    pub adversary_gap: Vec<f64>,
    /// `|y_A1 - y_A2|_inf` per sample, open loop.
    pub open_loop_gap: Vec<f64>,
}

impl AdversaryCheck {
    /// Whether the closed loop hides the shift (relative difference at most `tol`) while the open
    /// loop shows it (relative difference above `sqrt(tol)`).
    pub fn is_blocked(&self, tol: f64) -> bool {
        self.adversary_difference <= tol && self.open_loop_difference > tol.sqrt()
    }
}

/// `max_k |a_k - b_k|_inf` over `max_k |a_k|_inf`, and the per-sample gaps.
fn relative_difference(a: &DMatrix<f64>, b: &DMatrix<f64>) -> (f64, Vec<f64>) {
    let gaps: Vec<f64> = (0..a.ncols())
        .map(|k| (a.column(k) - b.column(k)).amax())
        .collect();
    let gap = gaps.iter().copied().fold(0.0, f64::max);
    let size = a.amax().max(b.amax());
    (if size > 0.0 { gap / size } else { 0.0 }, gaps)
}

/// Simulate `cl` and its open loop from `x(0)` and from `x(0) + alpha vhat`, with
/// `alpha = ||x(0)|| / ||vhat||` (1 / ||vhat|| when `x(0) = 0`), by exact propagation.
///
/// Observer estimates (given in `init` or zero) are shifted by `alpha vhat` too.
pub fn adversary_check<B: Backend, M: LinearOperator + Clone>(
    backend: &B,
    cl: &ClosedLoop<M>,
    init: &InitialState,
    vhat: &DVector<f64>,
    grid: &TimeGrid,
) -> Result<AdversaryCheck, SimError> {
    let n = cl.nodes();
    if vhat.len() != n {
        return Err(SimError::DimensionMismatch {
            what: "blocked eigenvector vhat".into(),
            expected: format!("{n} entries"),
            found: format!("{} entries", vhat.len()),
        });
    }
    check_finite_vector("blocked eigenvector vhat", vhat.as_slice())?;
    let vnorm = vhat.norm();
    if vnorm == 0.0 {
        return Err(SimError::InvalidOption {
            what: "blocked eigenvector",
            reason: "vhat is zero".into(),
        });
    }
    if init.x.len() != n {
        return Err(SimError::InitialStateLength {
            expected: n,
            found: init.x.len(),
        });
    }
    let xnorm = init.x.norm();
    let shift = if xnorm > 0.0 {
        xnorm / vnorm
    } else {
        1.0 / vnorm
    };
    let delta = vhat * shift;
    let estimates = init
        .estimates
        .clone()
        .unwrap_or_else(|| vec![DVector::zeros(n); cl.observers()]);
    let shifted = InitialState {
        x: &init.x + &delta,
        estimates: Some(estimates.iter().map(|e| e + &delta).collect()),
    };
    let open_loop = cl.with_controller(Controller::Open)?;
    let closed = [
        simulate_exact(backend, cl, init, grid)?,
        simulate_exact(backend, cl, &shifted, grid)?,
    ];
    let open_init = [
        InitialState::new(init.x.clone()),
        InitialState::new(shifted.x.clone()),
    ];
    let open = [
        simulate_exact(backend, &open_loop, &open_init[0], grid)?,
        simulate_exact(backend, &open_loop, &open_init[1], grid)?,
    ];
    let (adversary_difference, adversary_gap) =
        relative_difference(&closed[0].adversary_outputs, &closed[1].adversary_outputs);
    let (operator_difference, _) =
        relative_difference(&closed[0].operator_outputs, &closed[1].operator_outputs);
    let (state_difference, _) = relative_difference(&closed[0].states, &closed[1].states);
    let (open_loop_difference, open_loop_gap) =
        relative_difference(&open[0].adversary_outputs, &open[1].adversary_outputs);
    Ok(AdversaryCheck {
        shift,
        closed,
        open,
        adversary_difference,
        operator_difference,
        state_difference,
        open_loop_difference,
        adversary_gap,
        open_loop_gap,
    })
}

/// The real initial-state direction of a (possibly complex) mode shape `v`, as the adversary
/// check takes it: its real part, or its imaginary part when the real part vanishes (a complex
/// mode's real and imaginary parts span the same invariant plane).
pub fn real_direction(v: &nalgebra::DVector<obsblock_linalg::C64>) -> DVector<f64> {
    let re = v.map(|z| z.re);
    if re.norm() > 1e-8 * v.norm() {
        re
    } else {
        v.map(|z| z.im)
    }
}
