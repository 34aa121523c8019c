//! Adaptive Dormand–Prince 5(4) integration of `z' = A z` for large sparse loops.
//!
//! The method of Dormand and Prince (1980) with the step-size control of Hairer, Nørsett and
//! Wanner, *Solving Ordinary Differential Equations I*, Sec. II.4 and II.5: seven stages with
//! first-same-as-last (six operator applications per step), the embedded fourth-order
//! error estimate in a weighted RMS norm `sk_i = atol + rtol max(|y_i|, |ynew_i|)`, a PI
//! controller (`beta = 0.04`, safety 0.9, step ratio in [0.2, 10]) and Hairer's initial-step
//! heuristic. Samples between steps come from the method's fourth-order continuous extension
//! (dense output), so the step sequence does not depend on the sample grid.
//!
//! A step costs six applications of the operator: for a closed loop one sparse Laplacian product
//! per block plus the low-rank controller and observer terms, and a few vector updates. The method
//! is explicit: its stability bound limits `h |lambda_max|` to about 3.3, so a loop with large
//! observer gains is stiff and should be propagated exactly (see [`crate::simulate_exact`]).

use std::ops::Range;

use rayon::prelude::*;

use crate::SimError;
use crate::operator::LinearOperator;
use crate::trace::Record;
use crate::vector::{CHUNK, PARALLEL_LEN, by_chunks};

// Dormand–Prince tableau (the nodes c_i are not needed: the system is autonomous).
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Fifth minus fourth order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Continuous extension (Hairer's dense output of DOPRI5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Tolerances and limits of the adaptive integrator.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance (per component).
    pub rtol: f64,
    /// Absolute tolerance (per component).
    pub atol: f64,
    /// Most steps (accepted and rejected) before giving up.
    pub max_steps: usize,
    /// First step; `None` picks one (Hairer's heuristic).
    pub initial_step: Option<f64>,
    /// Largest step; `None` for no limit beyond the span.
    pub max_step: Option<f64>,
    /// What to keep at each sample.
    pub record: Record,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-9,
            max_steps: 1_000_000,
            initial_step: None,
            max_step: None,
            record: Record::Full,
        }
    }
}

impl AdaptiveOptions {
    fn check(&self) -> Result<(), SimError> {
        let bad = |what, reason: &str| {
            Err(SimError::InvalidOption {
                what,
                reason: reason.to_string(),
            })
        };
        if !(self.rtol.is_finite() && self.rtol >= 0.0 && self.atol.is_finite() && self.atol >= 0.0)
        {
            return bad("tolerance", "rtol and atol must be finite and non-negative");
        }
        if !(self.rtol > 0.0 || self.atol > 0.0) {
            return bad("tolerance", "rtol and atol cannot both be zero");
        }
        if self.rtol > 0.0 && self.rtol < 10.0 * f64::EPSILON {
            return bad(
                "tolerance",
                "rtol below 10 eps cannot be met in double precision; use 1e-14 or more",
            );
        }
        for (what, h) in [
            ("initial step", self.initial_step),
            ("maximum step", self.max_step),
        ] {
            if let Some(h) = h
                && !(h.is_finite() && h > 0.0)
            {
                return bad(what, "must be positive and finite");
            }
        }
        if self.max_steps == 0 {
            return bad("maximum number of steps", "must be at least 1");
        }
        Ok(())
    }
}

/// What the integrator did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdaptiveStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Operator applications (right-hand side evaluations).
    pub applications: usize,
    /// Size of the last accepted step.
    pub last_step: f64,
}

/// A Dormand–Prince integrator stepping `y' = A y` one accepted step at a time.
pub struct Stepper<'a, A: ?Sized> {
    op: &'a A,
    opts: AdaptiveOptions,
    t: f64,
    t_old: f64,
    h: f64,
    h_last: f64,
    y: Vec<f64>,
    y_old: Vec<f64>,
    y_new: Vec<f64>,
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    fac_old: f64,
    last_rejected: bool,
    stepped: bool,
    stats: AdaptiveStats,
}

/// `dst = y + h (c_1 k_1 + ... + c_K k_K)` in one pass over the vectors.
fn combine<const K: usize>(dst: &mut [f64], y: &[f64], h: f64, coef: [f64; K], ks: [&[f64]; K]) {
    by_chunks(dst, |first, dst| {
        let n = dst.len();
        let y = &y[first..first + n];
        let ks = ks.map(|k| &k[first..first + n]);
        for i in 0..n {
            let mut s = 0.0;
            for k in 0..K {
                s += coef[k] * ks[k][i];
            }
            dst[i] = y[i] + h * s;
        }
    });
}

/// The last stage `y_new = y + h (b_1 k_1 + b_3 k_3 + ... + b_6 k_6)` and, in the same pass,
/// `part = e_1 k_1 + e_3 k_3 + ... + e_6 k_6` (the error estimate without its `k_7` term).
fn last_stage(y_new: &mut [f64], part: &mut [f64], y: &[f64], h: f64, ks: [&[f64]; 5]) {
    let n = y_new.len();
    let body = |first: usize, y_new: &mut [f64], part: &mut [f64]| {
        let m = y_new.len();
        let y = &y[first..first + m];
        let [k1, k3, k4, k5, k6] = ks.map(|k| &k[first..first + m]);
        for i in 0..m {
            y_new[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
            part[i] = E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i];
        }
    };
    let part = &mut part[..n];
    if n >= PARALLEL_LEN {
        y_new
            .par_chunks_mut(CHUNK)
            .zip(part.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(b, (yc, pc))| body(b * CHUNK, yc, pc));
    } else {
        body(0, y_new, part);
    }
}

/// `x / sk`, an error or size measured in its tolerance `sk`; an exactly zero `x` is 0 also when
/// `sk` is (atol 0 and a component at 0: nothing to control there, not 0 / 0).
fn scaled(x: f64, sk: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x / sk }
}

/// `sum_i (h (part_i + e_7 k7_i) / (atol + rtol max(|y_i|, |y_new_i|)))^2`, in parallel for long
/// vectors.
fn error_sum(y: &[f64], y_new: &[f64], part: &[f64], k7: &[f64], h: f64, tol: (f64, f64)) -> f64 {
    let (rtol, atol) = tol;
    let range = |first: usize, last: usize| -> f64 {
        (first..last)
            .map(|i| {
                let e = h * (part[i] + E7 * k7[i]);
                let sk = atol + rtol * y[i].abs().max(y_new[i].abs());
                scaled(e, sk).powi(2)
            })
            .sum()
    };
    let n = y_new.len();
    if n >= PARALLEL_LEN {
        // The chunks' sums added in order, so a run repeats exactly (rayon's own `sum` follows
        // its work stealing): the step size depends on this sum.
        (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|b| range(b * CHUNK, ((b + 1) * CHUNK).min(n)))
            .collect::<Vec<f64>>()
            .iter()
            .sum()
    } else {
        range(0, n)
    }
}

impl<'a, A: LinearOperator + ?Sized> Stepper<'a, A> {
    /// Start at `y(t0) = y0`.
    pub fn new(op: &'a A, t0: f64, y0: &[f64], opts: AdaptiveOptions) -> Result<Self, SimError> {
        opts.check()?;
        let n = op.dim();
        if y0.len() != n {
            return Err(SimError::InitialStateLength {
                expected: n,
                found: y0.len(),
            });
        }
        crate::error::check_finite_vector("initial state", y0)?;
        if !t0.is_finite() {
            return Err(SimError::InvalidTimeSpan { start: t0, end: t0 });
        }
        let zeros = vec![0.0; n];
        let mut s = Self {
            op,
            opts,
            t: t0,
            t_old: t0,
            h: 0.0,
            h_last: 0.0,
            y: y0.to_vec(),
            y_old: y0.to_vec(),
            y_new: zeros.clone(),
            k: std::array::from_fn(|_| zeros.clone()),
            tmp: zeros,
            fac_old: 1e-4,
            last_rejected: false,
            stepped: false,
            stats: AdaptiveStats::default(),
        };
        s.op.apply(&s.y, &mut s.k[0]);
        s.stats.applications += 1;
        s.h = match s.opts.initial_step {
            Some(h) => h,
            None => s.initial_step(),
        };
        Ok(s)
    }

    /// Hairer's starting step: from the sizes of y, y' and an estimate of y''.
    fn initial_step(&mut self) -> f64 {
        let (rtol, atol) = (self.opts.rtol, self.opts.atol);
        let n = self.y.len().max(1) as f64;
        let (mut dnf, mut dny) = (0.0, 0.0);
        for (y, f) in self.y.iter().zip(&self.k[0]) {
            let sk = atol + rtol * y.abs();
            if sk > 0.0 {
                dnf += (f / sk).powi(2);
                dny += (y / sk).powi(2);
            }
        }
        let hmax = self.opts.max_step.unwrap_or(f64::INFINITY);
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(hmax);
        let (f0, rest) = self.k.split_at_mut(1);
        combine(&mut self.tmp, &self.y, h, [1.0], [&f0[0]]);
        self.op.apply(&self.tmp, &mut rest[0]);
        self.stats.applications += 1;
        let mut der2 = 0.0;
        for ((y, f1), f0) in self.y.iter().zip(&rest[0]).zip(&f0[0]) {
            let sk = atol + rtol * y.abs();
            if sk > 0.0 {
                der2 += ((f1 - f0) / sk).powi(2);
            }
        }
        let der2 = (der2 / n).sqrt() / h;
        let der12 = der2.max((dnf / n).sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        let h = (100.0 * h).min(h1).min(hmax);
        // Tolerances of 0 at tiny components can overflow the estimates: start small instead.
        if h.is_finite() && h > 0.0 {
            h
        } else {
            1e-6_f64.min(hmax)
        }
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The time the last accepted step started from.
    pub fn t_old(&self) -> f64 {
        self.t_old
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Statistics so far.
    pub fn stats(&self) -> AdaptiveStats {
        self.stats
    }

    /// Take one accepted step, not past `t_end`; returns the new time.
    pub fn step(&mut self, t_end: f64) -> Result<f64, SimError> {
        if self.stepped {
            // First same as last: the last stage of the previous step is f(y) now.
            self.k.swap(0, 6);
        }
        let uround = f64::EPSILON;
        loop {
            if self.stats.accepted + self.stats.rejected >= self.opts.max_steps {
                return Err(SimError::TooManySteps {
                    t: self.t,
                    steps: self.stats.accepted + self.stats.rejected,
                });
            }
            let mut h = self.h.min(self.opts.max_step.unwrap_or(f64::INFINITY));
            if self.t + 1.01 * h >= t_end {
                h = t_end - self.t;
            }
            if h.is_nan() || h <= 0.0 || 0.1 * h <= self.t.abs() * uround {
                return Err(SimError::StepSizeUnderflow { t: self.t, h });
            }
            let err = self.attempt(h);
            let expo1 = 0.2 - 0.04 * 0.75;
            let fac11 = err.powf(expo1);
            if err <= 1.0 {
                let fac = (fac11 / self.fac_old.powf(0.04) / 0.9).clamp(0.1, 5.0);
                let mut h_new = h / fac;
                if self.last_rejected {
                    h_new = h_new.min(h);
                }
                self.fac_old = err.max(1e-4);
                self.last_rejected = false;
                self.stats.accepted += 1;
                self.stats.last_step = h;
                self.t_old = self.t;
                self.h_last = h;
                self.t = if h == t_end - self.t {
                    t_end
                } else {
                    self.t + h
                };
                std::mem::swap(&mut self.y_old, &mut self.y);
                std::mem::swap(&mut self.y, &mut self.y_new);
                self.h = h_new;
                self.stepped = true;
                return Ok(self.t);
            }
            self.stats.rejected += 1;
            self.last_rejected = true;
            self.h = if err.is_finite() {
                h / (fac11 / 0.9).min(5.0)
            } else {
                h / 10.0
            };
        }
    }

    /// Try a step of size h from (t, y): fills the stages and `y_new`, returns the scaled error.
    fn attempt(&mut self, h: f64) -> f64 {
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let (y, tmp, op) = (&self.y, &mut self.tmp, self.op);
        combine(tmp, y, h, [A21], [k1]);
        op.apply(tmp, k2);
        combine(tmp, y, h, [A31, A32], [k1, k2]);
        op.apply(tmp, k3);
        combine(tmp, y, h, [A41, A42, A43], [k1, k2, k3]);
        op.apply(tmp, k4);
        combine(tmp, y, h, [A51, A52, A53, A54], [k1, k2, k3, k4]);
        op.apply(tmp, k5);
        combine(tmp, y, h, [A61, A62, A63, A64, A65], [k1, k2, k3, k4, k5]);
        op.apply(tmp, k6);
        last_stage(&mut self.y_new, tmp, y, h, [k1, k3, k4, k5, k6]);
        op.apply(&self.y_new, k7);
        self.stats.applications += 6;
        let n = y.len();
        let tol = (self.opts.rtol, self.opts.atol);
        let sum = error_sum(y, &self.y_new[..n], &tmp[..n], &k7[..n], h, tol);
        let err = (sum / n.max(1) as f64).sqrt();
        if err.is_finite() { err } else { f64::INFINITY }
    }

    /// The continuous extension of the last accepted step at time `t` in `[t_old, t]`.
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let (theta, h) = (self.theta(t), self.h_last);
        let parts = self.parts(0..out.len());
        for (i, o) in out.iter_mut().enumerate() {
            *o = continuous(theta, h, parts.map(|p| p[i]));
        }
    }

    /// Where `t` lies in the last accepted step, as the fraction `theta` of its length.
    pub(crate) fn theta(&self, t: f64) -> f64 {
        if self.h_last > 0.0 {
            ((t - self.t_old) / self.h_last).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// The size of the last accepted step.
    pub(crate) fn last_step(&self) -> f64 {
        self.h_last
    }

    /// Entries `range` of the eight vectors the continuous extension combines: `y_old`, `y`,
    /// `k_1`, `k_3`, ..., `k_7` of the last accepted step.
    pub(crate) fn parts(&self, range: Range<usize>) -> [&[f64]; 8] {
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        [&self.y_old, &self.y, k1, k3, k4, k5, k6, k7].map(|v| &v[range.clone()])
    }
}

/// Hairer's fourth-order continuous extension at `theta` of one entry of [`Stepper::parts`] (or
/// of any linear functional of them: it is linear in the eight values).
pub(crate) fn continuous(theta: f64, h: f64, p: [f64; 8]) -> f64 {
    let [y0, y1, k1, k3, k4, k5, k6, k7] = p;
    let theta1 = 1.0 - theta;
    let ydiff = y1 - y0;
    let bspl = h * k1 - ydiff;
    let r4 = ydiff - h * k7 - bspl;
    let r5 = h * (D1 * k1 + D3 * k3 + D4 * k4 + D5 * k5 + D6 * k6 + D7 * k7);
    y0 + theta * (ydiff + theta1 * (bspl + theta * (r4 + theta1 * r5)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// y' = -diag(1, 10) y, y(0) = (1, 1): exact solution exp(-d t).
    fn decay() -> DMatrix<f64> {
        DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[-1.0, -10.0]))
    }

    #[test]
    fn steps_meet_the_tolerance_and_scale_with_it() {
        let a = decay();
        let mut errs = Vec::new();
        for rtol in [1e-4, 1e-7, 1e-10] {
            let opts = AdaptiveOptions {
                rtol,
                atol: rtol * 1e-3,
                ..AdaptiveOptions::default()
            };
            let mut s = Stepper::new(&a, 0.0, &[1.0, 1.0], opts).unwrap();
            let mut worst: f64 = 0.0;
            while s.t() < 3.0 {
                let t = s.step(3.0).unwrap();
                worst = worst.max((s.y()[0] - (-t).exp()).abs() / (-t).exp());
            }
            assert_eq!(s.t(), 3.0);
            errs.push(worst);
            assert!(worst < 50.0 * rtol, "rtol {rtol}: global error {worst:e}");
        }
        // Tighter tolerance, smaller error (roughly proportional).
        assert!(
            errs[1] < errs[0] * 1e-2 && errs[2] < errs[1] * 1e-2,
            "{errs:?}"
        );
    }

    #[test]
    fn dense_output_is_fourth_order_accurate() {
        let a = decay();
        let opts = AdaptiveOptions {
            rtol: 1e-9,
            atol: 1e-12,
            ..AdaptiveOptions::default()
        };
        let mut s = Stepper::new(&a, 0.0, &[1.0, 1.0], opts).unwrap();
        let mut out = [0.0; 2];
        let mut worst: f64 = 0.0;
        while s.t() < 2.0 {
            let t1 = s.step(2.0).unwrap();
            let t0 = t1 - s.stats().last_step;
            for j in 1..10 {
                let t = t0 + (t1 - t0) * j as f64 / 10.0;
                s.interpolate(t, &mut out);
                worst = worst
                    .max((out[0] - (-t).exp()).abs())
                    .max((out[1] - (-10.0 * t).exp()).abs());
            }
        }
        assert!(worst < 1e-8, "dense output error {worst:e}");
    }

    #[test]
    fn bad_options_are_rejected() {
        let a = decay();
        for opts in [
            AdaptiveOptions {
                rtol: -1.0,
                ..AdaptiveOptions::default()
            },
            AdaptiveOptions {
                rtol: 0.0,
                atol: 0.0,
                ..AdaptiveOptions::default()
            },
            AdaptiveOptions {
                rtol: 1e-17,
                ..AdaptiveOptions::default()
            },
            AdaptiveOptions {
                initial_step: Some(0.0),
                ..AdaptiveOptions::default()
            },
            AdaptiveOptions {
                max_step: Some(f64::NAN),
                ..AdaptiveOptions::default()
            },
            AdaptiveOptions {
                max_steps: 0,
                ..AdaptiveOptions::default()
            },
        ] {
            assert!(matches!(
                Stepper::new(&a, 0.0, &[1.0, 1.0], opts),
                Err(SimError::InvalidOption { .. })
            ));
        }
        assert!(matches!(
            Stepper::new(&a, 0.0, &[1.0], AdaptiveOptions::default()),
            Err(SimError::InitialStateLength {
                expected: 2,
                found: 1
            })
        ));
        let opts = AdaptiveOptions {
            max_steps: 3,
            ..AdaptiveOptions::default()
        };
        let mut s = Stepper::new(&a, 0.0, &[1.0, 1.0], opts).unwrap();
        let r = (0..10).try_for_each(|_| s.step(100.0).map(|_| ()));
        assert!(matches!(r, Err(SimError::TooManySteps { steps: 3, .. })));
    }
}
