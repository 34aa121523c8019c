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
//! Restarting forgets the directions that made the last cycles progress, and on an
//! ill-conditioned `K` the next cycle rebuilds them, or does not: the solve crawls or stalls.
//! So each cycle also searches along the corrections of the last
//! [`GmresParams::augment`] cycles (loose GMRES, Baker, Jessup and Manteuffel, SIAM J. Matrix
//! Anal. Appl. 26, 2005): a correction `z` and its image `K z` (the difference of the two true
//! residuals around it, so no product) join the cycle's basis after its Krylov vectors, and the
//! least-squares problem is solved over both (the flexible form `K Z = V H`).
//!
//! Restarted GMRES can still stagnate (a random directed network of 10^6 nodes, whose slow modes
//! crowd near `lambda_p`): a cycle that does not lower the true residual, or from the sixth cycle
//! on a rate over the last three cycles that would not reach the goal within the iteration
//! limit, ends the solve with [`SparseError::Stagnated`], whose advice differs from the iteration
//! limit's ([`SparseError::NotConverged`]).
//!
//! Work per iteration: one product with `K`, one with `M^{-1}`, and the orthogonalisation against
//! the cycle's basis (on average `restart / 2` vectors, read twice when a second pass runs); per
//! cycle, `augment` more orthogonalisations and no products.

use crate::SparseError;
use crate::basis::{Basis, Scalar, norm_of};
use crate::gauss_seidel::GaussSeidel;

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
    /// Corrections of the last cycles searched again in each cycle (loose GMRES; 0: plain
    /// restarted GMRES). Each costs two vectors of memory and one orthogonalisation per cycle.
    pub augment: usize,
    /// The preconditioner of the bordered solves.
    pub preconditioner: Preconditioner,
}

/// The preconditioner `M` of `L - lambda I` in GMRES's bordered solves (right preconditioning,
/// so the residual GMRES minimises and certifies is the true one either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Preconditioner {
    /// `diag(L) - lambda`: one streaming pass over the vector.
    Jacobi,
    /// `(D + E) D^{-1} (D + F)` of `L - lambda I = D + E + F` in node order: a forward and a
    /// backward sweep over `L`'s entries, sequential (one core). On random directed networks it
    /// takes several times fewer iterations than Jacobi (3.4 times fewer for a 10^5-node
    /// design's bordered solves, 4.3 at 10^6), and each costs more (at 10^6 nodes the sweeps
    /// were 30% of the GMRES phase).
    #[default]
    SymmetricGaussSeidel,
}

impl Default for GmresParams {
    /// Chosen with the Jacobi preconditioner on directed Erdős–Rényi networks: at 10^5 nodes
    /// restart 30 took 1.6 times the iterations of restart 50; at 10^6 plain GMRES(50) stalled
    /// near `3e-3`, and five kept corrections made that a steady factor 2-3 per cycle. With the
    /// Gauss–Seidel sweeps (the default [`Preconditioner`], several times fewer iterations) both
    /// matter less: at 10^6, GMRES(30) and no kept corrections each came within 10% of these
    /// settings, inside the sitting's noise, so they stay (BENCHMARKS.md).
    fn default() -> Self {
        Self {
            tolerance: 1e-13,
            restart: 50,
            max_iterations: 10_000,
            augment: 5,
            preconditioner: Preconditioner::default(),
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
    let mut basis = Basis::<T>::with_capacity(n, m + params.augment + 1, "the GMRES basis")?;
    let mut r = vec![T::zero(); n];
    // The last cycles' corrections, newest first, and the residual before the newest.
    let mut kept: Vec<Correction<T>> = Vec::with_capacity(params.augment);
    let mut before = Vec::new();
    let mut iterations = 0;
    let mut last = f64::INFINITY;
    // The true residual at the start of each cycle, with the iterations before it.
    let mut history: Vec<(usize, f64)> = Vec::new();
    loop {
        residual_into(op, b, x, &mut r);
        if let Some(newest) = kept.first_mut() {
            newest.image_from(&before, &r);
        }
        kept.retain(|c| !c.image.is_empty());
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
        // and from the sixth cycle on, a rate over the last three cycles that would not reach
        // the goal within the iteration limit stops the solve (at 10^6 nodes a cycle of 50
        // costs seconds). The first cycles are no measure: the kept corrections need a few
        // cycles to gather (a 10^6-node directed network's null-space solve gained 0-20% per
        // cycle in its first three).
        let rate_fails = history.len() >= 5 && {
            let (then_iterations, then_beta) = history[history.len() - 3];
            let per_iteration = (beta / then_beta).ln() / (iterations - then_iterations) as f64;
            let needed = (goal / beta).ln() / per_iteration;
            iterations as f64 + needed > params.max_iterations as f64
        };
        history.push((iterations, beta));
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
        if params.augment > 0 {
            before.clone_from(&r);
        }
        let (spent, correction) = cycle(op, &mut basis, &mut r, (beta, goal), x, budget, &kept);
        iterations += spent;
        if params.augment > 0 {
            kept.truncate(params.augment - 1);
            let fresh = Correction {
                direction: correction,
                image: Vec::new(),
            };
            kept.insert(0, fresh);
        }
    }
}

/// A cycle's correction `z` of `x` and its image `K z` (empty until the next true residual
/// gives it), both scaled so that `||K z|| = 1`.
struct Correction<T> {
    direction: Vec<T>,
    image: Vec<T>,
}

impl<T: Scalar> Correction<T> {
    /// `K z = r_before - r_after` (the true residuals around the cycle that made `z`); left
    /// empty when that is zero or not finite, so the correction is dropped.
    fn image_from(&mut self, before: &[T], after: &[T]) {
        let mut image: Vec<T> = before.iter().zip(after).map(|(&a, &b)| a - b).collect();
        let size = norm_of(&image);
        if size > 0.0 && size.is_finite() {
            let inv = T::from_real(1.0 / size);
            image.iter_mut().for_each(|z| *z *= inv);
            self.direction.iter_mut().for_each(|z| *z *= inv);
            self.image = image;
        }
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
/// `beta`, then the `kept` corrections, ending early at the residual `goal`: `x += Z y` with
/// `Z = [M^{-1} V_m, kept directions]`. Returns the iterations taken and the correction `Z y`.
fn cycle<T: Scalar>(
    op: &impl Preconditioned<T>,
    basis: &mut Basis<T>,
    r: &mut [T],
    (beta, goal): (f64, f64),
    x: &mut [T],
    m: usize,
    kept: &[Correction<T>],
) -> (usize, Vec<T>) {
    let n = op.order();
    basis.clear();
    let inv = T::from_real(1.0 / beta);
    r.iter_mut().for_each(|z| *z *= inv);
    basis.push(r);
    // Columns of the rotated Hessenberg matrix (R), the rotations, the rotated right side.
    let steps = m + kept.len();
    let mut columns: Vec<Vec<T>> = Vec::with_capacity(steps);
    let mut rotations: Vec<(f64, T)> = Vec::with_capacity(steps);
    let mut g = vec![T::from_real(beta)];
    let mut z = vec![T::zero(); n];
    let mut w = vec![T::zero(); n];
    // Krylov steps taken, then the kept corrections that joined (in order).
    let mut krylov = 0;
    let mut joined: Vec<&Correction<T>> = Vec::with_capacity(kept.len());
    for j in 0..steps {
        if j < m {
            z.copy_from_slice(basis.column(j));
            op.precondition(&mut z);
            op.apply(&z, &mut w);
            krylov += 1;
        } else {
            w.copy_from_slice(&kept[j - m].image);
        }
        let (mut h, next) = basis.orthogonalize(&mut w);
        if j >= m {
            // A unit image (nearly) in the span adds nothing but a tiny pivot.
            if next <= f64::EPSILON.sqrt() {
                continue;
            }
            joined.push(&kept[j - m]);
        }
        for (i, &(c, s)) in rotations.iter().enumerate() {
            let (a, b) = (h[i], h[i + 1]);
            h[i] = a * T::from_real(c) + s * b;
            h[i + 1] = b * T::from_real(c) - s.conjugate() * a;
        }
        h.push(T::from_real(next));
        let i = columns.len();
        let (c, s, top) = givens(h[i], next);
        h[i] = top;
        h.truncate(i + 1);
        let gi = g[i];
        g[i] = gi * T::from_real(c);
        g.push(-(s.conjugate() * gi));
        rotations.push((c, s));
        columns.push(h);
        let estimate = g[i + 1].modulus();
        if estimate <= goal || next == 0.0 || j + 1 == steps {
            break;
        }
        let inv = T::from_real(1.0 / next);
        w.iter_mut().for_each(|a| *a *= inv);
        basis.push(&w);
    }
    // Back substitution R y = g, then x += M^{-1} V y_krylov + (kept directions) y_kept.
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
    basis.combine_into(&y[..krylov], 1, &mut update);
    op.precondition(&mut update);
    for (correction, &c) in joined.iter().zip(&y[krylov..]) {
        for (u, &d) in update.iter_mut().zip(&correction.direction) {
            *u += d * c;
        }
    }
    for (a, &u) in x.iter_mut().zip(&update) {
        *a += u;
    }
    (krylov, update)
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
/// preconditioned by `blockdiag(M, 1)`, `M` the Jacobi `diag(A) - lambda` or the symmetric
/// Gauss–Seidel preconditioner of `A - lambda I` ([`Preconditioner`]): products only.
pub(crate) struct BorderedOperator<'a, T> {
    /// `y = A x`.
    pub product: &'a (dyn Fn(&[T], &mut [T]) + Sync),
    pub lambda: T,
    pub column: &'a [T],
    pub row: &'a [T],
    /// `A_ii - lambda` and its inverse.
    diagonal: (Vec<T>, Vec<T>),
    /// The Gauss–Seidel sweeps over `L`'s rows and whether `A = L^T` (`None`: Jacobi).
    sweeps: Option<(&'a GaussSeidel<'a>, bool)>,
}

impl<'a, T: Scalar> BorderedOperator<'a, T> {
    /// The operator with its preconditioner: Jacobi from `A`'s diagonal, or the sweeps over
    /// `L`'s rows when given (with whether `A = L^T`). A diagonal entry within
    /// `sqrt(eps) * scale` of `lambda` is moved out to that distance (the preconditioner only has
    /// to be nonsingular and near `K`).
    pub(crate) fn new(
        product: &'a (dyn Fn(&[T], &mut [T]) + Sync),
        (diagonal, sweeps): (&[f64], Option<(&'a GaussSeidel<'a>, bool)>),
        lambda: T,
        (column, row): (&'a [T], &'a [T]),
        scale: f64,
    ) -> Self {
        let floor = f64::EPSILON.sqrt() * scale.max(f64::MIN_POSITIVE);
        let shifted: Vec<T> = diagonal
            .iter()
            .map(|&d| {
                let t = T::from_real(d) - lambda;
                let size = t.modulus();
                if size >= floor {
                    t
                } else if size == 0.0 {
                    T::from_real(floor)
                } else {
                    t * T::from_real(floor / size)
                }
            })
            .collect();
        let inverse = shifted.iter().map(|&t| T::one() / t).collect();
        Self {
            product,
            lambda,
            column,
            row,
            diagonal: (shifted, inverse),
            sweeps,
        }
    }
}

impl<T: Scalar> Preconditioned<T> for BorderedOperator<'_, T> {
    fn order(&self) -> usize {
        self.column.len() + 1
    }

    fn apply(&self, x: &[T], y: &mut [T]) {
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
        last[0] = crate::kernel::sum_row_blocks(ys, rows, |a, b| a + b);
    }

    fn precondition(&self, x: &mut [T]) {
        let (diagonal, inverse) = (&self.diagonal.0[..], &self.diagonal.1[..]);
        let n = inverse.len();
        match self.sweeps {
            Some((sweeps, transpose)) => sweeps.apply((diagonal, inverse), &mut x[..n], transpose),
            None => {
                for (a, &d) in x.iter_mut().zip(inverse) {
                    *a *= d;
                }
            }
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

    /// `L - 0.9 I` of a strongly connected random directed network: nonsymmetric and indefinite
    /// (the consensus mode lies at -0.9, the rest of the spectrum on both sides of 0.9).
    struct Shifted(obsblock_graph::CsrMatrix);

    impl Preconditioned<f64> for Shifted {
        fn order(&self) -> usize {
            self.0.nrows()
        }
        fn apply(&self, x: &[f64], y: &mut [f64]) {
            self.0.mul_vec_into(x, y);
            for (a, &b) in y.iter_mut().zip(x) {
                *a -= 0.9 * b;
            }
        }
        fn precondition(&self, _x: &mut [f64]) {}
    }

    #[test]
    fn searching_the_last_corrections_again_takes_fewer_iterations() {
        let mut rng = obsblock_graph::Rng::seed_from_u64(1);
        let net = obsblock_graph::generate::erdos_renyi(&mut rng, 500, 3000, true, true).unwrap();
        let op = Shifted(net.laplacian_csr());
        let b: Vec<f64> = (0..500).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let mut taken = Vec::new();
        for augment in [0, 5] {
            let params = GmresParams {
                restart: 10,
                augment,
                ..GmresParams::default()
            };
            let mut x = vec![0.0; 500];
            let iterations = solve(&op, &b, &mut x, 12.0, 0.0, &params, "a test solve")
                .unwrap_or_else(|e| panic!("augment {augment}: {e}"));
            let mut r = vec![0.0; 500];
            residual_into(&op, &b, &x, &mut r);
            let reference = norm_of(&b).max(12.0 * norm_of(&x));
            assert!(
                norm_of(&r) <= params.tolerance * reference,
                "augment {augment}"
            );
            taken.push(iterations);
        }
        eprintln!(
            "GMRES(10): {} iterations, with 5 corrections: {}",
            taken[0], taken[1]
        );
        assert!(4 * taken[1] < 3 * taken[0], "{taken:?}");
    }

    #[test]
    fn a_cycle_without_progress_is_stagnation_not_an_iteration_limit() {
        let op = Shift(6);
        let mut b = vec![0.0; 6];
        b[0] = 1.0;
        let params = GmresParams {
            restart: 2,
            augment: 0,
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
