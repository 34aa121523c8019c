//! The choice of `h` in `null(N4)` when `dim null(N4) > 1`, shared by both engines (issue 14):
//! every `h = K y` (`K` an orthonormal basis of `null(N4)`) blocks the mode; the rules differ in
//! what they make of the freedom.
//!
//! * [`DirectionRule::ClosestToMode`] (default): `vhat = N1 K y` closest in least squares to the
//!   open-loop `v_p`, so the closed loop changes the blocked eigenvector least.
//! * [`DirectionRule::LeastGain`]: the `h` of least `||F2||_F`. For a real mode the one-mode gain
//!   is `F2 = g w^T / (w^T vhat)`, so `||F2||_F = ||g|| ||w|| / |w^T vhat|` with `g = N2 K y`,
//!   `vhat = N1 K y`: minimising it is maximising the generalised Rayleigh quotient
//!   `|c^T y|^2 / (y^H A y)`, `A = (N2 K)^H (N2 K)`, `c = (N1 K)^T w`, whose maximiser is
//!   `y = A^{-1} conj(c)` (Cauchy–Schwarz in the `A` inner product). For a complex pair the rank-two
//!   gain also couples `vhat` with its conjugate and has no closed form: a local minimum by BFGS
//!   on the pair's gain (`PairGain`) from the better of that `y` and the closest direction, never
//!   worse than the closest direction.
//!
//! Both gains are reported ([`RuleGains`]) whenever there is a choice.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::C64;

use crate::{DesignError, low_rank_factors};

/// How to choose `h` when `dim null(N4) > 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DirectionRule {
    /// `vhat` closest to the open-loop eigenvector `v_p`.
    #[default]
    ClosestToMode,
    /// The least `||F2||_F` of the one-mode state feedback.
    LeastGain,
}

impl DirectionRule {
    /// The rule's name as reports print it (`closest_to_v_p`, `least_gain`).
    pub fn name(self) -> &'static str {
        match self {
            Self::ClosestToMode => "closest_to_v_p",
            Self::LeastGain => "least_gain",
        }
    }
}

/// `||F2||_F` of the one-mode state feedback under each rule (when `dim null(N4) > 1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RuleGains {
    /// With `vhat` closest to `v_p`.
    pub closest_to_mode: f64,
    /// With the least-gain `h`.
    pub least_gain: f64,
}

/// What the rule sees: the null-space basis, `null(N4)` and the mode.
#[derive(Debug, Clone, Copy)]
pub struct DirectionProblem<'a> {
    /// First `n` rows of the null-space basis (n x q).
    pub n1: &'a DMatrix<C64>,
    /// Last `q` rows (q x q).
    pub n2: &'a DMatrix<C64>,
    /// Orthonormal basis `K` of `null(N4)` (q x d).
    pub blocking_basis: &'a DMatrix<C64>,
    /// The eigenvalue.
    pub lambda: C64,
    /// Its right eigenvector `v_p`.
    pub v_p: &'a DVector<C64>,
    /// Its left eigenvector `w_p`.
    pub w_p: &'a DVector<C64>,
    /// Whether `lambda` is real.
    pub real: bool,
}

/// The chosen direction.
#[derive(Debug, Clone)]
pub struct Direction {
    /// `h`, normalised by [`normalized_direction`].
    pub h: DVector<C64>,
    /// `vhat = N1 h`: unit norm, first significant entry real positive.
    pub vhat: DVector<C64>,
    /// The gain under each rule, when there was a choice (`None` for `dim null(N4) = 1`).
    pub gains: Option<RuleGains>,
}

impl DirectionProblem<'_> {
    /// `h` by `rule`.
    ///
    /// # Errors
    /// [`DesignError::DegenerateEigenvector`] when a candidate `vhat` has no component along
    /// `w_p` (no state feedback keeps the other eigenpairs with it).
    pub fn choose(&self, rule: DirectionRule) -> Result<Direction, DesignError> {
        let k = self.blocking_basis;
        // `N1 K` and `N2 K`, formed once: every rule below works on them.
        let (m1, m2) = (self.n1 * k, self.n2 * k);
        let y_closest = closest_direction(&m1, self.v_p);
        let closest = self.normalized(&y_closest);
        if k.ncols() == 1 {
            return Ok(Direction {
                h: closest.0,
                vhat: closest.1,
                gains: None,
            });
        }
        let mut y = self.least_gain_y(&m1, &m2);
        if !self.real {
            y = PairGain::new(self.w_p, &m1, &m2).descend(&y, &y_closest);
        }
        let least = self.normalized(&y);
        let (gain_closest, gain_least) = (self.gain(&closest)?, self.gain(&least)?);
        // Exact for a real mode (up to rounding), a local minimum for a pair: never worse than
        // the closest direction.
        let (least, gain_least) = if gain_least <= gain_closest {
            (least, gain_least)
        } else {
            (closest.clone(), gain_closest)
        };
        let (h, vhat) = match rule {
            DirectionRule::ClosestToMode => closest,
            DirectionRule::LeastGain => least,
        };
        Ok(Direction {
            h,
            vhat,
            gains: Some(RuleGains {
                closest_to_mode: gain_closest,
                least_gain: gain_least,
            }),
        })
    }

    /// `(h, vhat)` of `h = K y`, normalised.
    fn normalized(&self, y: &DVector<C64>) -> (DVector<C64>, DVector<C64>) {
        normalized_direction(self.n1, &(self.blocking_basis * y))
    }

    /// `y = A^{-1} conj(c)` for `m1 = N1 K`, `m2 = N2 K`: `A = m2^H m2 = R^H R` by a Gram–Schmidt QR of `m2`
    /// (`d` columns), then two triangular solves. Diagonal entries of `R` are floored at
    /// `eps * max |r_jj|`: a direction with no input at all (an open-loop eigenvector already
    /// zero on the blocking set) then dominates, as it should (its gain is zero).
    fn least_gain_y(&self, m1: &DMatrix<C64>, m2: &DMatrix<C64>) -> DVector<C64> {
        let c = (m1.transpose() * self.w_p).conjugate();
        let (_, mut r) = gram_schmidt(m2);
        let d = r.ncols();
        let big = (0..d).map(|j| r[(j, j)].norm()).fold(0.0, f64::max);
        let floor = (f64::EPSILON * big).max(f64::MIN_POSITIVE);
        for j in 0..d {
            if r[(j, j)].norm() < floor {
                r[(j, j)] = C64::new(floor, 0.0);
            }
        }
        // R^H t = conj(c) (forward), then R y = t (backward).
        let mut t = DVector::<C64>::zeros(d);
        for i in 0..d {
            let s: C64 = (0..i).map(|j| r[(j, i)].conj() * t[j]).sum();
            t[i] = (c[i] - s) / r[(i, i)].conj();
        }
        let mut y = DVector::<C64>::zeros(d);
        for i in (0..d).rev() {
            let s: C64 = (i + 1..d).map(|j| r[(i, j)] * y[j]).sum();
            y[i] = (t[i] - s) / r[(i, i)];
        }
        y
    }

    /// `||F2||_F` of the one-mode gain with this `(h, vhat)`.
    fn gain(&self, (h, vhat): &(DVector<C64>, DVector<C64>)) -> Result<f64, DesignError> {
        let g = self.n2 * h;
        let (left, right) = low_rank_factors(self.w_p, vhat, &g, self.lambda, self.real)?;
        Ok(factors_norm(&left, &right))
    }
}

/// The gain of a conjugate pair as a function of the real parameters `t = [Re y; Im y]` of
/// `h = K y`, in `O(q d)` per evaluation. With `vhat = a + i b`, `g = c + i d` and
/// `W_S = [Re w, Im w]`, the real gain that keeps every other eigenpair has its rows in the span
/// of `W_S^T`, so `F2 = [c d] M^{-1} W_S^T` with `M = W_S^T [a b]` (2 x 2), and
/// `||F2||_F^2 = trace([c d] M^{-1} S M^{-T} [c d]^T)`, `S = W_S^T W_S`. `a, b, c, d` are linear in
/// `t`; the 2 x 2d and q x 2d maps are formed once.
struct PairGain {
    wa: DMatrix<f64>,
    wb: DMatrix<f64>,
    ga: DMatrix<f64>,
    gb: DMatrix<f64>,
    s: nalgebra::Matrix2<f64>,
}

impl PairGain {
    /// From the left eigenvector `w` and `m1 = N1 K`, `m2 = N2 K`.
    fn new(w: &DVector<C64>, m1: &DMatrix<C64>, m2: &DMatrix<C64>) -> Self {
        let split = |u: &DMatrix<C64>| {
            let (re, im) = (u.map(|z| z.re), u.map(|z| z.im));
            let d = u.ncols();
            let mut a = DMatrix::<f64>::zeros(u.nrows(), 2 * d);
            let mut b = DMatrix::<f64>::zeros(u.nrows(), 2 * d);
            a.columns_mut(0, d).copy_from(&re);
            a.columns_mut(d, d).copy_from(&(-&im));
            b.columns_mut(0, d).copy_from(&im);
            b.columns_mut(d, d).copy_from(&re);
            (a, b)
        };
        let ws = DMatrix::from_fn(w.len(), 2, |i, c| if c == 0 { w[i].re } else { w[i].im });
        let (ua, ub) = split(m1);
        let (ga, gb) = split(m2);
        let gram = ws.transpose() * &ws;
        Self {
            wa: ws.transpose() * ua,
            wb: ws.transpose() * ub,
            ga,
            gb,
            s: nalgebra::Matrix2::new(gram[(0, 0)], gram[(0, 1)], gram[(1, 0)], gram[(1, 1)]),
        }
    }

    /// `||F2||_F^2` at `t` (infinite where `M` is singular).
    fn value(&self, t: &DVector<f64>) -> f64 {
        let (wa, wb) = ((&self.wa * t), (&self.wb * t));
        // M = [wa wb] (2 x 2), inverted by its adjugate.
        let det = wa[0] * wb[1] - wb[0] * wa[1];
        if det == 0.0 {
            return f64::INFINITY;
        }
        let mi = nalgebra::Matrix2::new(wb[1], -wb[0], -wa[1], wa[0]) / det;
        let x = mi * self.s * mi.transpose();
        let (c, d) = (&self.ga * t, &self.gb * t);
        let v = x[(0, 0)] * c.norm_squared()
            + 2.0 * x[(0, 1)] * c.dot(&d)
            + x[(1, 1)] * d.norm_squared();
        if v.is_finite() {
            v.max(0.0)
        } else {
            f64::INFINITY
        }
    }

    /// A local minimum of the gain by BFGS (central-difference gradients) from the better of
    /// two starting directions; `t` is renormalised each step (the gain does not depend on the
    /// scale of `h`).
    fn descend(&self, y1: &DVector<C64>, y2: &DVector<C64>) -> DVector<C64> {
        let real = |y: &DVector<C64>| {
            let d = y.len();
            let t = DVector::from_fn(2 * d, |i, _| if i < d { y[i].re } else { y[i - d].im });
            let n = t.norm().max(f64::MIN_POSITIVE);
            t / n
        };
        let (t1, t2) = (real(y1), real(y2));
        let mut t = if self.value(&t1) <= self.value(&t2) {
            t1
        } else {
            t2
        };
        let dim = t.len();
        let mut f = self.value(&t);
        let mut grad = self.gradient(&t);
        let mut h = DMatrix::<f64>::identity(dim, dim);
        for _iteration in 0..PAIR_ITERATIONS {
            let dir = -(&h * &grad);
            let mut step = 1.0;
            let mut next = None;
            while step > 1e-12 {
                let trial = &t + &dir * step;
                let trial = &trial / trial.norm().max(f64::MIN_POSITIVE);
                let ft = self.value(&trial);
                if ft < f - 1e-4 * step * grad.dot(&dir).abs() {
                    next = Some((trial, ft));
                    break;
                }
                step *= 0.5;
            }
            let Some((tn, fn_)) = next else { break };
            let gn = self.gradient(&tn);
            let (sv, yv) = (&tn - &t, &gn - &grad);
            let sy = sv.dot(&yv);
            if sy > 1e-300 {
                let rho = 1.0 / sy;
                let i = DMatrix::<f64>::identity(dim, dim);
                let left = &i - &sv * yv.transpose() * rho;
                h = &left * &h * left.transpose() + &sv * sv.transpose() * rho;
            }
            let done = f - fn_ <= 1e-14 * f;
            (t, f, grad) = (tn, fn_, gn);
            if done {
                break;
            }
        }
        let d = dim / 2;
        DVector::from_fn(d, |i, _| C64::new(t[i], t[i + d]))
    }

    fn gradient(&self, t: &DVector<f64>) -> DVector<f64> {
        let e = 1e-6 * t.norm().max(1.0);
        DVector::from_fn(t.len(), |i, _| {
            let (mut a, mut b) = (t.clone(), t.clone());
            a[i] += e;
            b[i] -= e;
            (self.value(&a) - self.value(&b)) / (2.0 * e)
        })
    }
}

/// BFGS iterations of the pair's least-gain search (each `O(q d^2)`).
const PAIR_ITERATIONS: usize = 200;

/// `||left * right||_F = sqrt(trace(left^T left right right^T))` in `O(r^2 (q + n))`, without
/// forming the product.
pub fn factors_norm(left: &DMatrix<f64>, right: &DMatrix<f64>) -> f64 {
    let a = left.transpose() * left;
    let b = right * right.transpose();
    a.component_mul(&b).sum().max(0.0).sqrt()
}

/// `(h, vhat = N1 h)` scaled so that `vhat` has unit norm and its first significant entry
/// (above `1e-8` of the largest) is real and positive: the one normalisation of both engines.
pub fn normalized_direction(n1: &DMatrix<C64>, h: &DVector<C64>) -> (DVector<C64>, DVector<C64>) {
    let vhat = n1 * h;
    let norm = vhat.norm();
    let big = vhat.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let pivot = vhat
        .iter()
        .find(|z| z.norm() > 1e-8 * big)
        .copied()
        .unwrap_or(C64::new(1.0, 0.0));
    let alpha = pivot / pivot.norm() * norm;
    (h.map(|z| z / alpha), vhat.map(|z| z / alpha))
}

/// `M = Q R` by modified Gram–Schmidt (twice) on the few columns of `M` (a zero column stays
/// zero in `Q`, with `r_jj = 0`).
fn gram_schmidt(m: &DMatrix<C64>) -> (DMatrix<C64>, DMatrix<C64>) {
    let k = m.ncols();
    let mut q = m.clone();
    let mut r = DMatrix::<C64>::zeros(k, k);
    for j in 0..k {
        for _pass in 0..2 {
            for i in 0..j {
                let proj = q.column(i).dotc(&q.column(j));
                r[(i, j)] += proj;
                let qi = q.column(i).into_owned();
                q.column_mut(j).axpy(-proj, &qi, C64::new(1.0, 0.0));
            }
        }
        let nrm = q.column(j).norm();
        r[(j, j)] = C64::new(nrm, 0.0);
        if nrm > 0.0 {
            q.column_mut(j).unscale_mut(nrm);
        }
    }
    (q, r)
}

/// `argmin_y ||M y - v||` by [`gram_schmidt`]; `e_1` when `v` has no component in `span(M)`.
fn closest_direction(m: &DMatrix<C64>, v: &DVector<C64>) -> DVector<C64> {
    let k = m.ncols();
    let mut y = DVector::zeros(k);
    if k == 1 {
        y[0] = C64::new(1.0, 0.0);
        return y;
    }
    let (q, r) = gram_schmidt(m);
    let c = q.adjoint() * v;
    if c.norm() <= 1e-12 * v.norm() || r[(k - 1, k - 1)].norm() == 0.0 {
        y[0] = C64::new(1.0, 0.0);
        return y;
    }
    for i in (0..k).rev() {
        let mut s = c[i];
        for j in i + 1..k {
            s -= r[(i, j)] * y[j];
        }
        y[i] = s / r[(i, i)];
    }
    y
}
