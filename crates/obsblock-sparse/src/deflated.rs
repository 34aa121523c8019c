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

use nalgebra::{DMatrix, DVector};

use crate::plant::{axpy, dot, norm};
use crate::{SparseError, SparsePlant};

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
    small: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl<'a> Deflation<'a> {
    /// Prepare the deflation for eigenvalue `values[p]` with accurate eigenvectors `vectors`
    /// (n x k): the modes up to `p + 2` are split off (those below `lambda_p` must be, for
    /// definiteness; conjugate gradients resolve the remaining isolated low modes in a few steps
    /// each, for less than the cost of projecting them out in every step). Vectors only
    /// converged to a window tolerance must not be passed: the block Gauss–Seidel coupling is
    /// their eigen-residual.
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
            small: m.lu(),
        })
    }

    /// `y -= V (V^T y)` (one classical Gram–Schmidt pass; `passes` of them).
    fn project_out(&self, y: &mut [f64], passes: usize) {
        use faer::linalg::matmul::matmul;
        use faer::{Accum, MatMut, MatRef, Par};
        let (n, k) = self.vectors.shape();
        let v = MatRef::from_column_major_slice(self.vectors.as_slice(), n, k);
        let par = if n >= 1 << 15 {
            Par::rayon(0)
        } else {
            Par::Seq
        };
        for _pass in 0..passes {
            let mut h = vec![0.0; k];
            matmul(
                MatMut::from_column_major_slice_mut(&mut h, k, 1),
                Accum::Replace,
                v.transpose(),
                MatRef::from_column_major_slice(y, n, 1),
                1.0,
                par,
            );
            matmul(
                MatMut::from_column_major_slice_mut(y, n, 1),
                Accum::Add,
                v,
                MatRef::from_column_major_slice(&h, k, 1),
                -1.0,
                par,
            );
        }
    }

    /// `out = (L - lambda I) x`.
    fn shifted(&self, x: &[f64], out: &mut [f64]) {
        let lambda = self.lambda;
        self.plant.update(x, out, |lx, xr, _| lx - lambda * xr);
    }

    /// Solve the bordered system for `b` (which should satisfy `v_p^T b ~ 0`).
    pub(crate) fn solve(
        &self,
        b: &[f64],
        params: &CgParams,
    ) -> Result<BorderedSolution, SparseError> {
        let n = b.len();
        let k = self.vectors.ncols();
        let scale = self.plant.scale().max(f64::MIN_POSITIVE);
        let mut y = vec![0.0; n];
        let mut x = vec![0.0; n];
        let mut tmp = vec![0.0; n];
        let mut iterations = 0;
        let mut residual = f64::INFINITY;
        let bnorm = norm(b).max(f64::MIN_POSITIVE);
        for _sweep in 0..params.max_sweeps {
            // Small part: V_k^T (L - lambda I) V_k c + e_p mu = V_k^T (b - (L - lambda I) y), c_p = 0.
            self.shifted(&y, &mut tmp);
            let mut rhs = DVector::<f64>::zeros(k + 1);
            for c in 0..k {
                let v = self.vectors.column(c);
                rhs[c] = dot(v.as_slice(), b) - dot(v.as_slice(), &tmp);
            }
            let sol = self.small.solve(&rhs).ok_or_else(|| SparseError::Factorization {
                reason: "the deflated bordered system is singular (lambda_p not simple among the computed modes)".into(),
            })?;
            let mu = sol[k];
            let mut vc = vec![0.0; n];
            for c in 0..k {
                axpy(sol[c], self.vectors.column(c).as_slice(), &mut vc);
            }
            // Complement: P (L - lambda I) P y = P (b - (L - lambda I) V_k c - v_p mu).
            self.shifted(&vc, &mut tmp);
            let mut g: Vec<f64> = b.iter().zip(&tmp).map(|(a, t)| a - t).collect();
            self.project_out(&mut g, 2);
            iterations += self.cg(&g, &mut y, params)?;
            // True bordered residual.
            x.iter_mut()
                .zip(vc.iter().zip(&y))
                .for_each(|(xi, (a, c))| *xi = a + c);
            self.shifted(&x, &mut tmp);
            axpy(mu, self.vectors.column(self.p).as_slice(), &mut tmp);
            let r: f64 = tmp
                .iter()
                .zip(b)
                .map(|(a, c)| (a - c).powi(2))
                .sum::<f64>()
                .sqrt();
            let orth = dot(self.vectors.column(self.p).as_slice(), &x).abs();
            residual = (r / (scale * norm(&x).max(bnorm / scale))).max(orth / norm(&x).max(1e-300));
            if residual <= params.tolerance * 10.0 {
                break;
            }
        }
        if residual > 1e-10 {
            return Err(SparseError::NotConverged {
                what: "deflated conjugate gradients (bordered solve)",
                iterations,
                residual,
            });
        }
        Ok(BorderedSolution {
            x,
            iterations,
            residual,
        })
    }

    /// Conjugate gradients on `P (L - lambda I) P` from the warm start `y`; returns iterations.
    fn cg(&self, g: &[f64], y: &mut [f64], params: &CgParams) -> Result<usize, SparseError> {
        let n = g.len();
        let mut ay = vec![0.0; n];
        self.shifted(y, &mut ay);
        self.project_out(&mut ay, 2);
        let mut r: Vec<f64> = g.iter().zip(&ay).map(|(a, b)| a - b).collect();
        let gnorm = norm(g).max(f64::MIN_POSITIVE);
        let mut p = r.clone();
        let mut rr = dot(&r, &r);
        let mut ap = vec![0.0; n];
        let goal = (params.tolerance * gnorm).powi(2);
        let mut it = 0;
        while rr > goal && it < params.max_iterations {
            self.shifted(&p, &mut ap);
            self.project_out(&mut ap, 1);
            let pap = dot(&p, &ap);
            if pap <= 0.0 {
                return Err(SparseError::Unsupported {
                    reason: format!(
                        "P (L - lambda_p I) P is not positive definite (p^T A p = {pap:.2e}): an eigenvalue \
                         below lambda_p was not among the computed modes; compute more modes"
                    ),
                });
            }
            let alpha = rr / pap;
            axpy(alpha, &p, y);
            axpy(-alpha, &ap, &mut r);
            let rr_new = dot(&r, &r);
            let beta = rr_new / rr;
            rr = rr_new;
            p.iter_mut()
                .zip(&r)
                .for_each(|(pi, ri)| *pi = ri + beta * *pi);
            it += 1;
        }
        self.project_out(y, 2);
        Ok(it)
    }
}
