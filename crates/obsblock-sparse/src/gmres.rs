//! Restarted GMRES with right preconditioning, for the bordered solves of a directed `L` without
//! factoring it ([`crate::bordered`]).
//!
//! Each cycle builds an orthonormal basis of the Krylov space of `K M^{-1}` from the true
//! residual `r = b - K x` (classical Gram–Schmidt with the selective second pass of
//! [`Basis::orthogonalize`]), reduces the Hessenberg matrix by Givens rotations as it grows, and
//! ends when the rotated residual estimate meets the goal or the basis is full; then
//! `x += M^{-1} V y`. Right preconditioning leaves the residual that GMRES minimises the true
//! one, so the goal is set on `||b - K x||` itself, and the next cycle's true residual confirms
//! it. A restart is iterative refinement: a cycle that ends early stops at the estimate, the
//! restart finds any loss of accuracy in it, and the run ends only on the true residual.
//!
//! Restarted GMRES can stagnate on an ill-conditioned `K` (a random directed network of 10^6
//! nodes, whose slow modes crowd near `lambda_p`): a cycle that does not lower the true
//! residual, or from the third cycle on one whose rate would not reach the goal within the
//! iteration limit, ends the solve with [`SparseError::Stagnated`], whose advice differs from
//! the iteration limit's ([`SparseError::NotConverged`]).
//!
//! Work per iteration: one product with `K`, one with `M^{-1}`, and the orthogonalisation against
//! the cycle's basis (on average `restart / 2` vectors, read twice when a second pass runs).

use crate::SparseError;
use crate::basis::{Basis, Scalar, norm_of};

/// Settings of the GMRES solves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GmresParams {
    /// A solve ends when `||b - K x||` is below `tolerance * max(||b||, scale ||x||)`, the same
    /// relative measure as [`crate::CgParams::tolerance`].
    pub tolerance: f64,
    /// Basis vectors per cycle.
    pub restart: usize,
    /// Iterations (products with `K`) allowed per solve.
    pub max_iterations: usize,
}

impl Default for GmresParams {
    /// A 10^5-node directed Erdős–Rényi network's bordered systems, Jacobi-preconditioned, took
    /// 330-350 iterations at restart 50 to a relative `1e-12`, as many as at 10^4 nodes (at 10^6
    /// about ten times as many: more localized modes crowd near `lambda`; BENCHMARKS.md);
    /// restart 30 took 1.6 times as many.
    fn default() -> Self {
        Self {
            tolerance: 1e-13,
            restart: 50,
            max_iterations: 10_000,
        }
    }
}

/// A square operator `K` and its preconditioner `M^{-1}`.
pub(crate) trait Preconditioned<T> {
    /// The order of `K`.
    fn order(&self) -> usize;
    /// `y = K x`.
    fn apply(&self, x: &[T], y: &mut [T]);
    /// `x = M^{-1} x`.
    fn precondition(&self, x: &mut [T]);
}

/// Solve `K x = b` from the given `x`, the residual goal relative to `max(||b||, scale ||x||)`;
/// an iterative-refinement solve passes an absolute `floor` below which no further gain matters
/// (0 for none). `what` names the system in errors and progress lines. Returns the iterations
/// (products with `K`) taken.
pub(crate) fn solve<T: Scalar>(
    op: &impl Preconditioned<T>,
    b: &[T],
    x: &mut [T],
    scale: f64,
    floor: f64,
    params: &GmresParams,
    what: &'static str,
) -> Result<usize, SparseError> {
    let n = op.order();
    let m = params.restart.clamp(1, n.max(1));
    let b_norm = norm_of(b);
    let mut basis = Basis::<T>::with_capacity(n, m, "the GMRES basis")?;
    let mut r = vec![T::zero(); n];
    let mut iterations = 0;
    let mut last = f64::INFINITY;
    let mut spent = 0;
    loop {
        residual_into(op, b, x, &mut r);
        let beta = norm_of(&r);
        let reference = b_norm.max(scale * norm_of(x));
        let goal = (params.tolerance * reference).max(floor);
        if !beta.is_finite() {
            return Err(SparseError::Factorization {
                reason: format!(
                    "{what}: GMRES's residual is not finite, so the bordered matrix is singular: lambda_p is not simple"
                ),
            });
        }
        if beta <= goal {
            return Ok(iterations);
        }
        // Restarted GMRES can stagnate: a cycle that did not lower the true residual will not,
        // and from the third cycle on, one whose rate would not reach the goal within the
        // iteration limit stops the solve (at 10^6 nodes a cycle of 50 costs seconds).
        let cycles_run = iterations / m.max(1);
        let rate_fails = cycles_run >= 3 && {
            let needed = (goal / beta).ln() / (beta / last).ln() * spent as f64;
            iterations as f64 + needed > params.max_iterations as f64
        };
        if beta >= last || rate_fails {
            return Err(SparseError::Stagnated {
                what,
                iterations,
                residual: beta / reference,
                restart: m,
            });
        }
        if iterations >= params.max_iterations {
            return Err(SparseError::NotConverged {
                what,
                iterations,
                residual: beta / reference,
            });
        }
        if iterations > 0 {
            obsblock_graph::progress::report(|| {
                format!(
                    "{what}: {iterations} GMRES iterations, residual {:.1e}",
                    beta / reference
                )
            });
        }
        last = beta;
        let budget = m.min(params.max_iterations - iterations);
        spent = cycle(op, &mut basis, &mut r, (beta, goal), x, budget);
        iterations += spent;
    }
}

/// `r = b - K x`.
fn residual_into<T: Scalar>(op: &impl Preconditioned<T>, b: &[T], x: &[T], r: &mut [T]) {
    op.apply(x, r);
    for (ri, &bi) in r.iter_mut().zip(b) {
        *ri = bi - *ri;
    }
}

/// One GMRES cycle of at most `m` iterations from the residual `r` (overwritten) of norm
/// `beta`, ending early at the residual `goal`: `x += M^{-1} V y`. Returns the iterations taken.
fn cycle<T: Scalar>(
    op: &impl Preconditioned<T>,
    basis: &mut Basis<T>,
    r: &mut [T],
    (beta, goal): (f64, f64),
    x: &mut [T],
    m: usize,
) -> usize {
    let n = op.order();
    basis.clear();
    let inv = T::from_real(1.0 / beta);
    r.iter_mut().for_each(|z| *z *= inv);
    basis.push(r);
    // Columns of the rotated Hessenberg matrix (R), the rotations, the rotated right side.
    let mut columns: Vec<Vec<T>> = Vec::with_capacity(m);
    let mut rotations: Vec<(f64, T)> = Vec::with_capacity(m);
    let mut g = vec![T::from_real(beta)];
    let mut z = vec![T::zero(); n];
    let mut w = vec![T::zero(); n];
    for j in 0..m {
        z.copy_from_slice(basis.column(j));
        op.precondition(&mut z);
        op.apply(&z, &mut w);
        let (mut h, next) = basis.orthogonalize(&mut w);
        for (i, &(c, s)) in rotations.iter().enumerate() {
            let (a, b) = (h[i], h[i + 1]);
            h[i] = a * T::from_real(c) + s * b;
            h[i + 1] = b * T::from_real(c) - s.conjugate() * a;
        }
        h.push(T::from_real(next));
        let (c, s, top) = givens(h[j], next);
        h[j] = top;
        h.truncate(j + 1);
        let gj = g[j];
        g[j] = gj * T::from_real(c);
        g.push(-(s.conjugate() * gj));
        rotations.push((c, s));
        columns.push(h);
        let estimate = g[j + 1].modulus();
        if estimate <= goal || next == 0.0 || j + 1 == m {
            break;
        }
        let inv = T::from_real(1.0 / next);
        w.iter_mut().for_each(|a| *a *= inv);
        basis.push(&w);
    }
    // Back substitution R y = g, then x += M^{-1} V y.
    let k = columns.len();
    let mut y = g[..k].to_vec();
    for i in (0..k).rev() {
        let mut t = y[i];
        for (l, yl) in y.iter().enumerate().take(k).skip(i + 1) {
            t -= columns[l][i] * *yl;
        }
        y[i] = t / columns[i][i];
    }
    let mut update = Vec::new();
    basis.combine_into(&y, 1, &mut update);
    op.precondition(&mut update);
    for (a, &u) in x.iter_mut().zip(&update) {
        *a += u;
    }
    k
}

/// The rotation `[c, s; -conj(s), c]` that takes `(a, b)` (`b` real, at least 0) to `(t, 0)`:
/// `c` and `t` as returned.
fn givens<T: Scalar>(a: T, b: f64) -> (f64, T, T) {
    let (abs_a, r) = (a.modulus(), a.modulus().hypot(b));
    if r == 0.0 {
        return (1.0, T::zero(), T::zero());
    }
    if abs_a == 0.0 {
        return (0.0, T::one(), T::from_real(b));
    }
    let phase = a * T::from_real(1.0 / abs_a);
    (
        abs_a / r,
        phase * T::from_real(b / r),
        phase * T::from_real(r),
    )
}

/// The bordered system `[[A - lambda I, c], [d^T, 0]]` of `A = L` (or `L^T`, by its own product),
/// with the Jacobi preconditioner `diag(A) - lambda` (1 on the border): products only.
pub(crate) struct BorderedOperator<'a, T> {
    /// `y = A x`.
    pub product: &'a (dyn Fn(&[T], &mut [T]) + Sync),
    pub lambda: T,
    pub column: &'a [T],
    pub row: &'a [T],
    /// `1 / (A_ii - lambda)`, then 1.
    pub inverse_diagonal: Vec<T>,
}

impl<'a, T: Scalar> BorderedOperator<'a, T> {
    /// The operator with its Jacobi preconditioner from `A`'s diagonal. A diagonal entry within
    /// `sqrt(eps) * scale` of `lambda` is moved out to that distance (the preconditioner only has
    /// to be nonsingular and near `K`).
    pub(crate) fn new(
        product: &'a (dyn Fn(&[T], &mut [T]) + Sync),
        diagonal: &[f64],
        lambda: T,
        (column, row): (&'a [T], &'a [T]),
        scale: f64,
    ) -> Self {
        let floor = f64::EPSILON.sqrt() * scale.max(f64::MIN_POSITIVE);
        let mut inverse_diagonal: Vec<T> = diagonal
            .iter()
            .map(|&d| {
                let t = T::from_real(d) - lambda;
                let size = t.modulus();
                let t = if size >= floor {
                    t
                } else if size == 0.0 {
                    T::from_real(floor)
                } else {
                    t * T::from_real(floor / size)
                };
                T::one() / t
            })
            .collect();
        inverse_diagonal.push(T::one());
        Self {
            product,
            lambda,
            column,
            row,
            inverse_diagonal,
        }
    }
}

impl<T: Scalar> Preconditioned<T> for BorderedOperator<'_, T> {
    fn order(&self) -> usize {
        self.inverse_diagonal.len()
    }

    fn apply(&self, x: &[T], y: &mut [T]) {
        use rayon::prelude::*;
        let n = self.column.len();
        let (xs, mu) = (&x[..n], x[n]);
        let (ys, last) = y.split_at_mut(n);
        (self.product)(xs, ys);
        let (lambda, column, row) = (self.lambda, self.column, self.row);
        // Rows `start..` of the border and shift; their share of `row^T x`.
        let rows = |start: usize, y: &mut [T]| {
            let mut along = T::zero();
            for (k, yk) in y.iter_mut().enumerate() {
                let i = start + k;
                *yk = *yk - lambda * xs[i] + column[i] * mu;
                along += row[i] * xs[i];
            }
            along
        };
        let chunk = crate::kernel::PAR_CHUNK;
        last[0] = if n >= chunk {
            ys.par_chunks_mut(chunk)
                .enumerate()
                .map(|(b, y)| rows(b * chunk, y))
                .reduce(T::zero, |a, b| a + b)
        } else {
            rows(0, ys)
        };
    }

    fn precondition(&self, x: &mut [T]) {
        for (a, &d) in x.iter_mut().zip(&self.inverse_diagonal) {
            *a *= d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cyclic shift `K e_i = e_{i+1 mod n}`, unpreconditioned: GMRES(m) with `m < n` makes
    /// no progress on `K x = e_0` (the residual of its Krylov space is `e_0` itself).
    struct Shift(usize);

    impl Preconditioned<f64> for Shift {
        fn order(&self) -> usize {
            self.0
        }
        fn apply(&self, x: &[f64], y: &mut [f64]) {
            for i in 0..self.0 {
                y[(i + 1) % self.0] = x[i];
            }
        }
        fn precondition(&self, _x: &mut [f64]) {}
    }

    #[test]
    fn a_cycle_without_progress_is_stagnation_not_an_iteration_limit() {
        let op = Shift(6);
        let mut b = vec![0.0; 6];
        b[0] = 1.0;
        let params = GmresParams {
            restart: 2,
            ..GmresParams::default()
        };
        let mut x = vec![0.0; 6];
        let err = solve(&op, &b, &mut x, 1.0, 0.0, &params, "a test solve").unwrap_err();
        assert!(
            matches!(
                err,
                SparseError::Stagnated {
                    iterations: 2,
                    restart: 2,
                    ..
                }
            ),
            "{err:?}"
        );
        let message = err.to_string();
        assert!(
            message.starts_with("a test solve stagnated: restarted GMRES(2)"),
            "{message}"
        );
        assert!(!message.contains("raise the iteration limit"), "{message}");
        // With the whole space in one cycle it converges.
        let params = GmresParams {
            restart: 6,
            ..GmresParams::default()
        };
        let mut x = vec![0.0; 6];
        solve(&op, &b, &mut x, 1.0, 0.0, &params, "a test solve").unwrap();
        assert!((x[5] - 1.0).abs() < 1e-12 && x[..5].iter().all(|a| a.abs() < 1e-12));
    }
}
