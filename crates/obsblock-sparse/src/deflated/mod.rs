//! Bordered solves for a symmetric `L` without factoring it: find `x`, `mu` with
//!
//! ```text
//! (L - lambda_p I) x + v_p mu = b,    v_p^T x = 0
//! ```
//!
//! (the dense path's bordered system `[[L - lambda I, w], [v^T, 0]]` with `w = v_p`). The `k`
//! computed eigenvectors `V_k` (all eigenvalues below `lambda_p` among them) are split off:
//! `x = V_k c + y` with `y` orthogonal to `V_k`. On that complement `P (L - lambda_p I) P` is
//! symmetric positive definite (its spectrum is `lambda_i - lambda_p` for `i >= k`), so conjugate
//! gradients converge at the rate set by `(lambda_max - lambda_p) / (lambda_k - lambda_p)`, and the
//! small `(k+1) x (k+1)` bordered system gives `c` and `mu`. A block Gauss–Seidel sweep between
//! the two parts (the coupling is the eigen-residual, ~1e-13) and a check of the true bordered
//! residual make the result as accurate as a direct solve.
//!
//! The `q - 1` right-hand sides of a design run in lockstep, interleaved ([`lanes`]): one sparse
//! product serves them all, and each conjugate-gradient step is the product plus two fused passes
//! ([`cg`]).

mod cg;
mod lanes;

use nalgebra::{DMatrix, DVector};

use rayon::prelude::*;

use crate::kernel::PAR_CHUNK;
use crate::{SparseError, SparsePlant};
use lanes::{Lanes, column_dots, for_rows, interleave, lane, lane_dots, reduce_rows};
use obsblock_linalg::{Backend, Nalgebra};

/// Settings of the deflated conjugate-gradient solves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgParams {
    /// Stop when the bordered residual is below `tolerance * scale * ||x||` (and `||b||`).
    pub tolerance: f64,
    /// Conjugate-gradient iterations per sweep.
    pub max_iterations: usize,
    /// Block Gauss–Seidel sweeps.
    pub max_sweeps: usize,
}

impl Default for CgParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-13,
            max_iterations: 20_000,
            max_sweeps: 4,
        }
    }
}

/// One solved bordered system and how hard it was.
#[derive(Debug, Clone)]
pub(crate) struct BorderedSolution {
    pub x: Vec<f64>,
    pub iterations: usize,
    pub residual: f64,
}

/// The deflation data shared by every right-hand side.
pub(crate) struct Deflation<'a> {
    plant: &'a SparsePlant,
    lambda: f64,
    p: usize,
    vectors: DMatrix<f64>,
    /// `V_k^T L V_k - lambda I`, bordered by `e_p`: (k+1) x (k+1) LU.
    small: obsblock_linalg::Lu<f64>,
}

impl<'a> Deflation<'a> {
    /// Prepare the deflation for eigenvalue `values[p]` with accurate eigenvectors `vectors`
    /// (n x k): the given modes up to `p + 2` are split off (those below `lambda_p` must be, for
    /// definiteness; conjugate gradients resolve the remaining isolated low modes in a few steps
    /// each, for less than the cost of projecting them out in every step). A design without
    /// sensors passes only the modes up to `p`. Vectors only converged to a window tolerance
    /// must not be passed: the block Gauss–Seidel coupling is their eigen-residual.
    pub(crate) fn new(
        plant: &'a SparsePlant,
        values: &[f64],
        vectors: nalgebra::DMatrixView<'_, f64>,
        p: usize,
    ) -> Result<Self, SparseError> {
        let n = plant.node_count();
        let k = vectors.ncols().min(p + 3);
        let vectors = vectors.columns(0, k).into_owned();
        if p >= k || values.len() < k {
            return Err(SparseError::Unsupported {
                reason: "deflation needs the blocked mode among the computed ones".into(),
            });
        }
        let lambda = values[p];
        let mut lv = DMatrix::<f64>::zeros(n, k);
        let mut col = vec![0.0; n];
        for c in 0..k {
            plant.apply(vectors.column(c).as_slice(), &mut col);
            lv.column_mut(c).copy_from_slice(&col);
        }
        let mut m = DMatrix::<f64>::zeros(k + 1, k + 1);
        let t = vectors.transpose() * &lv;
        for i in 0..k {
            for j in 0..k {
                m[(i, j)] = 0.5 * (t[(i, j)] + t[(j, i)]);
            }
            m[(i, i)] -= lambda;
        }
        m[(p, k)] = 1.0;
        m[(k, p)] = 1.0;
        Ok(Self {
            plant,
            lambda,
            p,
            vectors,
            small: Nalgebra.lu(&m)?,
        })
    }

    /// The deflation at mode `p` of `modes` (real symmetric modes, the accurate ones split off).
    pub(crate) fn for_mode(
        plant: &'a SparsePlant,
        modes: &crate::SparseModes,
        p: usize,
    ) -> Result<Self, SparseError> {
        let vectors = modes
            .real_vectors
            .as_ref()
            .ok_or_else(|| SparseError::Unsupported {
                reason: "deflated solves need real symmetric modes".into(),
            })?;
        let values: Vec<f64> = modes.values.iter().map(|z| z.re).collect();
        Self::new(plant, &values, vectors.columns(0, modes.accurate), p)
    }

    /// `lambda_p`.
    pub(crate) fn lambda(&self) -> f64 {
        self.lambda
    }

    /// `||b - V_k V_k^T b|| / ||b||`: how much of `b` the conjugate gradients must resolve (none,
    /// to rounding, for a combination of the deflated eigenvectors). `O(k n)`.
    pub(crate) fn outside_share(&self, b: &[f64]) -> f64 {
        let mut rest = b.to_vec();
        for _pass in 0..2 {
            for c in 0..self.vectors.ncols() {
                let v = self.column(c);
                let along = crate::plant::dot(v, &rest);
                crate::plant::axpy(-along, v, &mut rest);
            }
        }
        crate::plant::norm(&rest) / crate::plant::norm(b).max(f64::MIN_POSITIVE)
    }

    /// `v_p`, the (unit) eigenvector of the bordered system.
    pub(crate) fn blocked_vector(&self) -> &[f64] {
        self.column(self.p)
    }

    /// Solve the bordered system for every `b` (each should satisfy `v_p^T b ~ 0`), up to four
    /// at a time in lockstep. Below [`PAR_CHUNK`] rows the passes run serially, so there the
    /// systems are solved one per rayon task instead.
    pub(crate) fn solve_all(
        &self,
        bs: &[Vec<f64>],
        params: &CgParams,
    ) -> Result<Vec<BorderedSolution>, SparseError> {
        if self.vectors.nrows() < PAR_CHUNK {
            let solved: Vec<Vec<BorderedSolution>> = bs
                .par_iter()
                .map(|b| self.solve_block::<1>(std::slice::from_ref(b), params))
                .collect::<Result<_, _>>()?;
            return Ok(solved.into_iter().flatten().collect());
        }
        let mut out = Vec::with_capacity(bs.len());
        let mut rest = bs;
        while !rest.is_empty() {
            let taken = match rest.len() {
                1 => self.solve_block::<1>(&rest[..1], params)?,
                2 => self.solve_block::<2>(&rest[..2], params)?,
                3 => self.solve_block::<3>(&rest[..3], params)?,
                _ => self.solve_block::<4>(&rest[..4], params)?,
            };
            rest = &rest[taken.len()..];
            out.extend(taken);
        }
        Ok(out)
    }

    /// Column `c` of `V_k`.
    fn column(&self, c: usize) -> &[f64] {
        let n = self.vectors.nrows();
        &self.vectors.as_slice()[c * n..(c + 1) * n]
    }

    /// `out = (L - lambda I) x`.
    fn shifted<const N: usize>(&self, x: &[Lanes<N>], out: &mut [Lanes<N>]) {
        let lambda = self.lambda;
        self.plant.update(x, out, |lx, xr, _| lx - xr * lambda);
    }

    /// `V_k^T a`, lane by lane (`k` rows of `N`), in one pass.
    fn coefficients<const N: usize>(&self, a: &[Lanes<N>]) -> Vec<[f64; N]> {
        let k = self.vectors.ncols();
        let sums = reduce_rows(a.len(), |rows| {
            let mut s = vec![0.0; k * N];
            for c in 0..k {
                let v = &self.column(c)[rows.clone()];
                let mut acc = Lanes::<N>::default();
                for (&vr, &x) in v.iter().zip(&a[rows.clone()]) {
                    acc = acc + x * vr;
                }
                s[c * N..(c + 1) * N].copy_from_slice(&acc.0);
            }
            s
        });
        (0..k)
            .map(|c| std::array::from_fn(|l| sums[c * N + l]))
            .collect()
    }

    /// `V_k h` (`h`: `k` rows of `N`).
    fn combine<const N: usize>(&self, h: &[[f64; N]], n: usize) -> Vec<Lanes<N>> {
        let mut out = vec![Lanes::<N>::default(); n];
        self.subtract_combination(h, &mut out, -1.0);
        out
    }

    /// `a -= s V_k h`, one pass.
    fn subtract_combination<const N: usize>(&self, h: &[[f64; N]], a: &mut [Lanes<N>], s: f64) {
        let n = self.vectors.nrows();
        let v = self.vectors.as_slice();
        for_rows(a, |r, x| {
            let mut t = Lanes::<N>::default();
            for (c, hc) in h.iter().enumerate() {
                t = t + Lanes(*hc) * v[c * n + r];
            }
            *x = *x - t * s;
        });
    }

    /// `a -= V_k (V_k^T a)`, `passes` times (classical Gram–Schmidt).
    fn project_out<const N: usize>(&self, a: &mut [Lanes<N>], passes: usize) {
        for _pass in 0..passes {
            let h = self.coefficients(a);
            self.subtract_combination(&h, a, 1.0);
        }
    }

    /// Solve `N` bordered systems in lockstep.
    fn solve_block<const N: usize>(
        &self,
        bs: &[Vec<f64>],
        params: &CgParams,
    ) -> Result<Vec<BorderedSolution>, SparseError> {
        let n = self.vectors.nrows();
        let k = self.vectors.ncols();
        let scale = self.plant.scale().max(f64::MIN_POSITIVE);
        let b = interleave::<N>(&bs.iter().map(Vec::as_slice).collect::<Vec<_>>());
        let bnorm = lane_dots(&b, &b).map(|x| x.sqrt().max(f64::MIN_POSITIVE));
        let mut y = vec![Lanes::<N>::default(); n];
        let mut x = vec![Lanes::<N>::default(); n];
        let mut tmp = vec![Lanes::<N>::default(); n];
        let mut iterations = [0; N];
        let mut residual = [f64::INFINITY; N];
        for _sweep in 0..params.max_sweeps {
            // Small part: V_k^T (L - lambda I) V_k c + e_p mu = V_k^T (b - (L - lambda I) y), c_p = 0.
            self.shifted(&y, &mut tmp);
            for_rows(&mut tmp, |r, t| *t = b[r] - *t);
            let rhs = self.coefficients(&tmp);
            let mut c = vec![[0.0; N]; k];
            let mut mu = [0.0; N];
            for l in 0..N {
                let mut small = DVector::<f64>::zeros(k + 1);
                for (i, row) in rhs.iter().enumerate() {
                    small[i] = row[l];
                }
                let sol = self
                    .small
                    .solve(&DMatrix::from_column_slice(k + 1, 1, small.as_slice()))
                    .map_err(|_| SparseError::Factorization {
                        reason: "the deflated bordered system is singular (lambda_p not simple among the computed modes)".into(),
                    })?;
                for (i, ci) in c.iter_mut().enumerate() {
                    ci[l] = sol[i];
                }
                mu[l] = sol[k];
            }
            let vc = self.combine(&c, n);
            // Complement: P (L - lambda I) P y = P (b - (L - lambda I) V_k c - v_p mu).
            let mut g = b.clone();
            let lambda = self.lambda;
            self.plant
                .update(&vc, &mut g, |lx, xr, br| br - (lx - xr * lambda));
            self.project_out(&mut g, 2);
            let done = self.cg(&g, bnorm, &mut y, params)?;
            iterations.iter_mut().zip(done).for_each(|(a, d)| *a += d);
            // True bordered residual.
            for_rows(&mut x, |r, a| *a = vc[r] + y[r]);
            self.shifted(&x, &mut tmp);
            let vp = self.column(self.p);
            for_rows(&mut tmp, |r, t| *t = *t + Lanes(mu) * vp[r] - b[r]);
            let r2 = lane_dots(&tmp, &tmp);
            let x2 = lane_dots(&x, &x);
            let orth = column_dots(vp, &x);
            for l in 0..N {
                let xn = x2[l].sqrt();
                residual[l] = (r2[l].sqrt() / (scale * xn.max(bnorm[l] / scale)))
                    .max(orth[l].abs() / xn.max(1e-300));
            }
            if residual.iter().all(|&r| r <= params.tolerance * 10.0) {
                break;
            }
        }
        let worst = residual.iter().copied().fold(0.0, f64::max);
        if !residual.iter().all(|&r| r <= 1e-10) {
            return Err(SparseError::NotConverged {
                what: "deflated conjugate gradients (bordered solve)",
                iterations: iterations.iter().sum(),
                residual: if worst.is_nan() { f64::INFINITY } else { worst },
            });
        }
        Ok((0..N)
            .map(|l| BorderedSolution {
                x: lane(&x, l),
                iterations: iterations[l],
                residual: residual[l],
            })
            .collect())
    }
}
