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
    /// Closed loop: the same for the full state `x` (the runs really are different). By the
    /// adaptive integrator ([`crate::adversary_check_adaptive`]), over its steps rather than the
    /// samples.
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
    let (shift, shifted) = shifted_start(cl, init, vhat)?;
    let open_loop = cl.with_controller(Controller::Open)?;
    let closed = [
        simulate_exact(backend, cl, init, grid)?,
        simulate_exact(backend, cl, &shifted, grid)?,
    ];
    let open = [
        simulate_exact(
            backend,
            &open_loop,
            &InitialState::new(init.x.clone()),
            grid,
        )?,
        simulate_exact(
            backend,
            &open_loop,
            &InitialState::new(shifted.x.clone()),
            grid,
        )?,
    ];
    let (state_difference, _) = relative_difference(&closed[0].states, &closed[1].states);
    Ok(AdversaryCheck::from_runs(
        shift,
        closed,
        open,
        state_difference,
    ))
}

/// The shift `alpha = ||x(0)|| / ||vhat||` (1 / ||vhat|| when `x(0) = 0`) and the second run's
/// start `x(0) + alpha vhat`, with every observer's estimate shifted alike, after checking
/// `vhat` and `init` against the loop.
pub(crate) fn shifted_start<M: LinearOperator>(
    cl: &ClosedLoop<M>,
    init: &InitialState,
    vhat: &DVector<f64>,
) -> Result<(f64, InitialState), SimError> {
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
    let shift = shift(&init.x, vhat);
    let delta = vhat * shift;
    let estimates = init
        .estimates
        .clone()
        .unwrap_or_else(|| vec![DVector::zeros(n); cl.observers()]);
    let shifted = InitialState {
        x: &init.x + &delta,
        estimates: Some(estimates.iter().map(|e| e + &delta).collect()),
    };
    Ok((shift, shifted))
}

/// The check's shift `alpha = ||x(0)|| / ||vhat||` (`1 / ||vhat||` when `x(0) = 0`): the second
/// run starts as far from the first as the first from rest.
pub fn shift(x0: &DVector<f64>, vhat: &DVector<f64>) -> f64 {
    let (xnorm, vnorm) = (x0.norm(), vhat.norm());
    if xnorm > 0.0 {
        xnorm / vnorm
    } else {
        1.0 / vnorm
    }
}

impl AdversaryCheck {
    /// The check from its four runs and the runs' relative state difference.
    pub(crate) fn from_runs(
        shift: f64,
        closed: [Trace; 2],
        open: [Trace; 2],
        state_difference: f64,
    ) -> Self {
        let (adversary_difference, adversary_gap) =
            relative_difference(&closed[0].adversary_outputs, &closed[1].adversary_outputs);
        let (operator_difference, _) =
            relative_difference(&closed[0].operator_outputs, &closed[1].operator_outputs);
        let (open_loop_difference, open_loop_gap) =
            relative_difference(&open[0].adversary_outputs, &open[1].adversary_outputs);
        Self {
            shift,
            closed,
            open,
            adversary_difference,
            operator_difference,
            state_difference,
            open_loop_difference,
            adversary_gap,
            open_loop_gap,
        }
    }
}

/// What the compromised nodes see of an initial-state difference `delta` (two runs `delta`
/// apart differ by the run from `delta` alone: the loops are linear), with the controller and
/// without it.
#[derive(Debug, Clone, PartialEq)]
pub struct DifferenceView {
    /// The sample times.
    pub t: Vec<f64>,
    /// `|y_A(t)|_inf` of the loop, per sample.
    pub closed: Vec<f64>,
    /// The same without the controller (`x' = -L x`).
    pub open: Vec<f64>,
    /// `sqrt(int_0^T |y_A(t)|_2^2 dt)` of the loop (trapezoid rule): `sqrt(delta^T W_T delta)`
    /// with `W_T` the observability Gramian of `(-L_cl, C_A)` over the horizon.
    pub closed_energy: f64,
    /// The same without the controller.
    pub open_energy: f64,
}

/// [`DifferenceView`] of `cl` (no observers) from `delta` on `grid`, by exact propagation.
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use obsblock_linalg::Nalgebra;
/// use obsblock_sim::{ClosedLoop, Controller, Network, TimeGrid, difference_view};
///
/// // Two nodes, node 2 compromised: x2 of the difference (1, -1) is -exp(-2 t), with energy
/// // sqrt((1 - exp(-4 T)) / 4) over [0, T].
/// let l = DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0]);
/// let net = Network::with_nodes(l, &[0], &[], &[1]).unwrap();
/// let cl = ClosedLoop::new(net, Controller::Open).unwrap();
/// let grid = TimeGrid::uniform(0.0, 2.0, 1e-3).unwrap();
/// let view = difference_view(&Nalgebra, &cl, &DVector::from_vec(vec![1.0, -1.0]), &grid).unwrap();
/// assert!((view.open[1000] - (-2.0_f64).exp()).abs() < 1e-14);
/// let exact = ((1.0 - (-8.0_f64).exp()) / 4.0).sqrt();
/// assert!((view.closed_energy - exact).abs() < 1e-6 * exact);
/// ```
///
/// # Errors
/// [`SimError::InvalidOption`] for a loop with observers (their estimates would need shifting
/// too: use [`adversary_check`]); as [`simulate_exact`].
pub fn difference_view<B: Backend, M: LinearOperator + Clone>(
    backend: &B,
    cl: &ClosedLoop<M>,
    delta: &DVector<f64>,
    grid: &TimeGrid,
) -> Result<DifferenceView, SimError> {
    if cl.observers() > 0 {
        return Err(SimError::InvalidOption {
            what: "difference view",
            reason: "the loop has observers; use the adversary check".into(),
        });
    }
    let init = InitialState::new(delta.clone());
    let closed = simulate_exact(backend, cl, &init, grid)?;
    let open = simulate_exact(backend, &cl.with_controller(Controller::Open)?, &init, grid)?;
    let peaks = |y: &DMatrix<f64>| -> Vec<f64> { y.column_iter().map(|c| c.amax()).collect() };
    let energy = |trace: &Trace| -> f64 {
        let y = &trace.adversary_outputs;
        let t = &trace.t;
        (1..t.len())
            .map(|k| {
                0.5 * (t[k] - t[k - 1])
                    * (y.column(k).norm_squared() + y.column(k - 1).norm_squared())
            })
            .sum::<f64>()
            .sqrt()
    };
    Ok(DifferenceView {
        t: closed.t.clone(),
        closed: peaks(&closed.adversary_outputs),
        open: peaks(&open.adversary_outputs),
        closed_energy: energy(&closed),
        open_energy: energy(&open),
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
