//! The input compression `B = U0 Sigma V^T` and the admissible eigenvector subspaces
//! `S(lambda) = null(U1^T (A - lambda I))`: a closed-loop eigenvector for `lambda` can be any
//! vector of `S(lambda)`, and only those (Kautsky, Nichols, Van Dooren 1985, Section 2).

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, RankTolerance};

use crate::PlaceError;
use crate::util::to_complex;

/// `B = U0 Sigma_r V_r^T` with rank `r`, and what the gain formula needs from it.
#[derive(Debug, Clone)]
pub(crate) struct InputCompression {
    /// Numerical rank of B.
    pub rank: usize,
    /// `U0^T` (r x n), the range of B.
    pub u0t: DMatrix<f64>,
    /// `U1^T A` ((n - r) x n).
    pub u1t_a: DMatrix<f64>,
    /// `U1^T` ((n - r) x n), the left null space of B.
    pub u1t: DMatrix<f64>,
    /// `V_r Sigma_r^{-1}` (m x r): `K = V_r Sigma_r^{-1} U0^T (A - M)`.
    pub v_sinv: DMatrix<f64>,
}

impl InputCompression {
    /// Compress B by a full SVD (so that rank-deficient B is handled: the gain is the
    /// minimum-norm one and the multiplicity bound is rank(B)).
    pub(crate) fn new<B: Backend>(
        backend: &B,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
    ) -> Result<Self, PlaceError> {
        let n = b.nrows();
        let svd = backend.svd(b)?;
        let smax = svd.s.iter().copied().fold(0.0, f64::max);
        let thr = RankTolerance::Default.threshold(b.nrows(), b.ncols(), smax);
        let rank = svd.s.iter().filter(|&&s| s > thr).count();
        let u0t = svd.u.columns(0, rank).transpose();
        let u1t = svd.u.columns(rank, n - rank).transpose();
        let u1t_a = &u1t * a;
        let v_sinv = DMatrix::from_fn(b.ncols(), rank, |i, j| svd.v[(i, j)] / svd.s[j]);
        // Independent check of the factorisation the gain formula relies on.
        let rebuilt = svd.u.columns(0, rank)
            * DMatrix::from_fn(rank, b.ncols(), |i, j| svd.s[i] * svd.v[(j, i)]);
        let residual = (rebuilt - b).norm() / b.norm().max(f64::MIN_POSITIVE);
        let orth = (&u1t * b).norm() / b.norm().max(f64::MIN_POSITIVE);
        let tol = 1e3 * (n + b.ncols()) as f64 * f64::EPSILON;
        if !(residual <= tol && orth <= tol) {
            return Err(PlaceError::BackendInconsistent {
                what: format!(
                    "SVD of B: relative reconstruction residual {residual:.1e}, |U1^T B| {orth:.1e}"
                ),
            });
        }
        Ok(Self {
            rank,
            u0t,
            u1t_a,
            u1t,
            v_sinv,
        })
    }

    /// Orthonormal basis (n x r) of `S(lambda)`.
    pub(crate) fn admissible<B: Backend>(
        &self,
        backend: &B,
        lambda: C64,
    ) -> Result<DMatrix<C64>, PlaceError> {
        let n = self.u1t.ncols();
        let r = self.rank;
        if r == n {
            return Ok(DMatrix::identity(n, n));
        }
        if lambda.im == 0.0 {
            // N = U1^T (A - lambda I); null(N) = range(N^T)^perp = trailing columns of Q in N^T = Q R.
            let nt = (&self.u1t_a - &self.u1t * lambda.re).transpose();
            let q = backend.qr(&nt)?.q;
            Ok(to_complex(&q.columns(n - r, r).into_owned()))
        } else {
            let nmat = to_complex(&self.u1t_a) - to_complex(&self.u1t) * lambda;
            let q = backend.qr_complex(&nmat.adjoint())?.q;
            Ok(q.columns(n - r, r).into_owned())
        }
    }
}
