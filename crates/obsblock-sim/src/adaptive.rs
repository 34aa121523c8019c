//! Adaptive runs sampled on a grid, and the adversary check by the adaptive integrator.
//!
//! The integrator takes its own steps; the samples between them come from its continuous
//! extension. For a loop without observers a sample needs only what the trace keeps: the
//! recorded nodes', the sensors' and the compromised nodes' entries and the input functionals
//! (`W^T x` of a low-rank gain). The extension is linear in the step's vectors, so those few
//! numbers are interpolated instead of the whole state: on a 10^6-node loop a sample costs a
//! few dozen flops instead of reading eight vectors of 8 MB (a step with samples in it adds the
//! input functionals of its eight vectors: eight dot products per rank of a state feedback).
//!
//! [`adversary_check_adaptive`] integrates each pair of runs (from `x(0)` and from
//! `x(0) + alpha vhat`) as one system of twice the size. Both runs then take the same steps, and
//! since the method is linear in the state for a fixed step sequence, their difference is the
//! run from `alpha vhat` to rounding, as with exact propagation: the closed loop's
//! indistinguishability is measured at rounding level, not at the integrator's tolerance.
//! That needs every mode inside the method's stability region: with steps at its edge (where
//! the error control of a stiff loop puts them) the rounding errors of the fast modes grow up to
//! the tolerance. Cap `max_step` at about `3 / rho` for the loop's spectral radius `rho`.

use nalgebra::DVector;

use crate::SimError;
use crate::adversary::{AdversaryCheck, shifted_start};
use crate::closed_loop::{ClosedLoop, InitialState};
use crate::grid::TimeGrid;
use crate::network::Controller;
use crate::operator::LinearOperator;
use crate::rk45::{AdaptiveOptions, AdaptiveStats, Stepper, continuous};
use crate::trace::{Record, Recorder, Sampled, Trace};

/// Step `op` from `z0` over `grid`; after each accepted step `visit` gets the stepper and the
/// sample times the step covered (in `(t_old, t]`, ascending).
fn integrate<A: LinearOperator + ?Sized>(
    op: &A,
    z0: &[f64],
    grid: &TimeGrid,
    opts: &AdaptiveOptions,
    mut visit: impl FnMut(&Stepper<'_, A>, &[f64]),
) -> Result<AdaptiveStats, SimError> {
    let times = grid.times();
    if times.len() == 1 {
        return Ok(AdaptiveStats::default());
    }
    let mut stepper = Stepper::new(op, times[0], z0, opts.clone())?;
    let mut next = 1;
    let end = grid.end();
    let tenth = (end - times[0]) / 10.0;
    let mut reported = times[0];
    while next < times.len() {
        let t = stepper.step(end)?;
        if t - reported >= tenth && t < end {
            reported = t;
            obsblock_graph::progress::report(|| {
                let s = stepper.stats();
                format!(
                    "integrating: t = {t:.3} of {end} ({} steps, {} products with the loop)",
                    s.accepted, s.applications
                )
            });
        }
        if stepper.y().iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t });
        }
        let first = next;
        while next < times.len() && (times[next] <= t || t == end) {
            next += 1;
        }
        visit(&stepper, &times[first..next]);
    }
    Ok(stepper.stats())
}

/// Simulate a loop on a grid with the adaptive integrator (for loops too large to propagate
/// exactly); samples come from the continuous extension, of the few entries the trace needs when
/// the loop has no observers and `opts.record` is not [`Record::Full`].
///
/// # Errors
/// [`SimError::DimensionMismatch`] for a recorded node outside the network; as
/// [`Stepper::new`] and [`Stepper::step`]; [`SimError::Diverged`] when the state stops being
/// finite.
pub fn simulate_adaptive<M: LinearOperator>(
    cl: &ClosedLoop<M>,
    init: &InitialState,
    grid: &TimeGrid,
    opts: &AdaptiveOptions,
) -> Result<(Trace, AdaptiveStats), SimError> {
    let z0 = cl.initial_vector(init)?;
    let mut rec = Recorder::new(cl, &opts.record, grid.len())?;
    rec.push(grid.times()[0], z0.as_slice());
    if cl.observers() == 0 && opts.record != Record::Full {
        let mut probe = Probe::new(rec, 0);
        let stats = integrate(cl, z0.as_slice(), grid, opts, |s, times| {
            probe.record(s, times);
        })?;
        return Ok((probe.rec.finish(), stats));
    }
    let mut sample = vec![0.0; z0.len()];
    let stats = integrate(cl, z0.as_slice(), grid, opts, |s, times| {
        for &t in times {
            if t == s.t() {
                rec.push(t, s.y());
            } else {
                s.interpolate(t, &mut sample);
                rec.push(t, &sample);
            }
        }
    })?;
    Ok((rec.finish(), stats))
}

/// The sampling of one loop without observers whose state sits at `offset` in the integrated
/// vector.
struct Probe<'a, M> {
    rec: Recorder<'a, M>,
    entries: Vec<usize>,
    offset: usize,
}

impl<'a, M: LinearOperator> Probe<'a, M> {
    fn new(rec: Recorder<'a, M>, offset: usize) -> Self {
        let entries = rec.entries();
        Self {
            rec,
            entries,
            offset,
        }
    }

    /// Record the samples `times` of the stepper's last step.
    fn record<A: LinearOperator + ?Sized>(&mut self, s: &Stepper<'_, A>, times: &[f64]) {
        if times.is_empty() {
            return;
        }
        let cl = self.rec.closed_loop();
        let parts = s.parts(self.offset..self.offset + cl.nodes());
        let values: Vec<[f64; 8]> = self.entries.iter().map(|&j| parts.map(|p| p[j])).collect();
        let per_part = parts.map(|p| cl.input_dots(p));
        let dots: Vec<[f64; 8]> = (0..per_part[0].len())
            .map(|k| std::array::from_fn(|i| per_part[i][k]))
            .collect();
        let h = s.last_step();
        for &t in times {
            // A sample at the step's end is its state, not the extension's rounding of it.
            let at_end = t == s.t();
            let theta = s.theta(t);
            let at = |v: &[f64; 8]| {
                if at_end {
                    v[1]
                } else {
                    continuous(theta, h, *v)
                }
            };
            let x: Vec<f64> = values.iter().map(at).collect();
            let d: Vec<f64> = dots.iter().map(at).collect();
            self.rec.push_sampled(
                t,
                &Sampled {
                    entries: &self.entries,
                    values: &x,
                    dots: &d,
                },
            );
        }
    }
}

/// Two copies of an operator side by side (`[A 0; 0 A]`): two runs integrated as one take the
/// same steps.
struct Pair<'a, A: ?Sized>(&'a A);

impl<A: LinearOperator + ?Sized> LinearOperator for Pair<'_, A> {
    fn dim(&self) -> usize {
        2 * self.0.dim()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        let d = self.0.dim();
        let (y1, y2) = y.split_at_mut(d);
        self.0.apply(&x[..d], y1);
        self.0.apply(&x[d..], y2);
    }

    fn bytes_per_apply(&self) -> usize {
        2 * self.0.bytes_per_apply()
    }
}

/// [`crate::adversary_check`] by the adaptive integrator, for large loops without observers:
/// the closed loop and the open loop, each from `x(0)` and from `x(0) + alpha vhat`, every pair
/// of runs integrated as one system so that their difference is measured at rounding level (see
/// the module docs). The traces keep what `opts.record` asks for; `state_difference` is taken
/// over the integrator's steps. Returns the check and the integrator's work over both pairs
/// (applications of the paired system, each two of the loop's).
///
/// # Errors
/// [`SimError::InvalidOption`] for a loop with observers (their gains make it stiff for an
/// explicit method: propagate it exactly); as [`crate::adversary_check`] for a bad `vhat` or
/// start; as [`simulate_adaptive`].
pub fn adversary_check_adaptive<M: LinearOperator + Clone>(
    cl: &ClosedLoop<M>,
    init: &InitialState,
    vhat: &DVector<f64>,
    grid: &TimeGrid,
    opts: &AdaptiveOptions,
) -> Result<(AdversaryCheck, AdaptiveStats), SimError> {
    if cl.observers() > 0 {
        return Err(SimError::InvalidOption {
            what: "adaptive adversary check",
            reason: "the loop has observers, whose gains make it stiff for an explicit method; \
                     use adversary_check (exact propagation)"
                .into(),
        });
    }
    let (shift, shifted) = shifted_start(cl, init, vhat)?;
    let open_loop = cl.with_controller(Controller::Open)?;
    obsblock_graph::progress::report(|| "closed loop: the adversary check's two runs".into());
    let (closed, closed_stats, state_difference) = run_pair(cl, &init.x, &shifted.x, grid, opts)?;
    obsblock_graph::progress::report(|| "open loop: the adversary check's two runs".into());
    let (open, open_stats, _) = run_pair(&open_loop, &init.x, &shifted.x, grid, opts)?;
    let stats = AdaptiveStats {
        accepted: closed_stats.accepted + open_stats.accepted,
        rejected: closed_stats.rejected + open_stats.rejected,
        applications: closed_stats.applications + open_stats.applications,
        last_step: closed_stats.last_step,
    };
    let check = AdversaryCheck::from_runs(shift, closed, open, state_difference);
    Ok((check, stats))
}

/// The runs of `cl` from `x1` and from `x2` as one system: their traces, the integrator's work,
/// and `max |x1 - x2|_inf / max(|x1|_inf, |x2|_inf)` over the steps.
fn run_pair<M: LinearOperator>(
    cl: &ClosedLoop<M>,
    x1: &DVector<f64>,
    x2: &DVector<f64>,
    grid: &TimeGrid,
    opts: &AdaptiveOptions,
) -> Result<([Trace; 2], AdaptiveStats, f64), SimError> {
    let n = cl.nodes();
    let t0 = grid.times()[0];
    let mut z0 = Vec::with_capacity(2 * n);
    z0.extend_from_slice(x1.as_slice());
    z0.extend_from_slice(x2.as_slice());
    let mut probes = [
        Probe::new(Recorder::new(cl, &opts.record, grid.len())?, 0),
        Probe::new(Recorder::new(cl, &opts.record, grid.len())?, n),
    ];
    for (p, x) in probes.iter_mut().zip([x1, x2]) {
        p.rec.push(t0, x.as_slice());
    }
    let (mut size, mut gap) = (0.0_f64, 0.0_f64);
    let mut peaks = |z: &[f64]| {
        for (a, b) in z[..n].iter().zip(&z[n..2 * n]) {
            size = size.max(a.abs()).max(b.abs());
            gap = gap.max((a - b).abs());
        }
    };
    peaks(&z0);
    let stats = integrate(&Pair(cl), &z0, grid, opts, |s, times| {
        peaks(s.y());
        for p in &mut probes {
            p.record(s, times);
        }
    })?;
    let relative = if size > 0.0 { gap / size } else { 0.0 };
    Ok((probes.map(|p| p.rec.finish()), stats, relative))
}
