//! Conjugate gradients on `P (L - lambda_p I) P` for `N` right-hand sides in lockstep (each lane
//! keeps its own step lengths and stops on its own). A step is the sparse product and three
//! passes over the vectors: the dots `V_k^T A p`, `V_k^T p` and `p^T A p`; the projection of
//! `A p` fused with the updates of `y` and `r` and the new `r^T r`; and `p = r + beta p`.

use super::Deflation;
use super::lanes::{Lanes, for_rows, lane_dots, reduce_rows, update_pair_rows};
use crate::{CgParams, SparseError};

impl Deflation<'_> {
    /// CG from the warm start `y` for the right-hand sides `g` (in the complement of `V_k`) of
    /// the bordered systems with right sides of norms `b_norm`, to a residual below
    /// `tolerance * max(||g||, ||b||)`: a right side (nearly) in the span of `V_k` leaves a `g`
    /// of rounding size, which needs no steps; returns each lane's iterations.
    pub(super) fn cg<const N: usize>(
        &self,
        g: &[Lanes<N>],
        b_norm: [f64; N],
        y: &mut [Lanes<N>],
        params: &CgParams,
    ) -> Result<[usize; N], SparseError> {
        let n = g.len();
        if self.vectors.ncols() >= n {
            // Every mode is deflated (a network this small has them all): the complement is {0}.
            y.iter_mut().for_each(|yi| *yi = Lanes::default());
            return Ok([0; N]);
        }
        let mut ap = vec![Lanes::<N>::default(); n];
        self.shifted(y, &mut ap);
        self.project_out(&mut ap, 2);
        let mut r = g.to_vec();
        for_rows(&mut r, |row, a| *a = *a - ap[row]);
        let gg = lane_dots(g, g);
        let goal: [f64; N] = std::array::from_fn(|l| {
            params.tolerance.powi(2) * gg[l].max(b_norm[l].powi(2)).max(f64::MIN_POSITIVE)
        });
        let mut p = r.clone();
        let mut rr = lane_dots(&r, &r);
        let mut iterations = [0; N];
        let active = |rr: &[f64; N]| -> [bool; N] { std::array::from_fn(|l| rr[l] > goal[l]) };
        let mut live = active(&rr);
        let mut steps = 0;
        while live.iter().any(|&a| a) && steps < params.max_iterations {
            self.shifted(&p, &mut ap);
            let (h, pap) = self.step_dots(&p, &ap);
            let mut alpha = [0.0; N];
            for l in 0..N {
                if !live[l] {
                    continue;
                }
                if pap[l] <= 0.0 {
                    return Err(self.indefinite(pap[l] / lane_dots(&p, &p)[l]));
                }
                alpha[l] = rr[l] / pap[l];
            }
            let rr_new = self.step_update(&h, alpha, &p, &ap, y, &mut r);
            let beta: [f64; N] =
                std::array::from_fn(|l| if live[l] { rr_new[l] / rr[l] } else { 0.0 });
            for_rows(&mut p, |row, pi| *pi = r[row] + pi.scale(beta));
            for l in 0..N {
                if live[l] {
                    iterations[l] += 1;
                    rr[l] = rr_new[l];
                }
            }
            live = active(&rr);
            steps += 1;
            if steps % 100 == 0 {
                obsblock_graph::progress::report(|| {
                    let worst = (0..N)
                        .filter(|&l| live[l])
                        .map(|l| (rr[l] / goal[l]).sqrt() * params.tolerance)
                        .fold(0.0, f64::max);
                    format!("bordered solves: {steps} CG steps, residual {worst:.1e}")
                });
            }
        }
        self.project_out(y, 2);
        Ok(iterations)
    }

    /// Why `P (L - lambda_p I) P` has a direction `p` of curvature `p^T A p / p^T p <= 0`:
    /// within the gap tolerance of zero, `p` is a second eigenvector of `lambda_p` (Lanczos from
    /// one start vector finds one vector per eigenvalue, so a repeated eigenvalue looks simple
    /// until here), and the answer is the dense engine's: `lambda_p` is not simple. Below, an
    /// eigenvalue under `lambda_p` was missed.
    fn indefinite(&self, curvature: f64) -> SparseError {
        let tolerance = crate::GAP_TOLERANCE * self.plant.scale();
        if curvature.abs() <= tolerance {
            return obsblock_assign::DesignError::ModeNotSimple {
                lambda: obsblock_linalg::C64::new(self.lambda, 0.0),
                gap: curvature.abs(),
                tolerance,
                role: "lambda_p",
            }
            .into();
        }
        SparseError::Unsupported {
            reason: format!(
                "P (L - lambda_p I) P is not positive definite (curvature {curvature:.2e}): an \
                 eigenvalue below lambda_p was not among the computed modes; compute more modes"
            ),
        }
    }

    /// `h = V_k^T A p` and `p^T P A p = p^T A p - (V_k^T p) . h` (the projected product's
    /// curvature, exact even when `p` carries rounding along `V_k`), in one pass.
    fn step_dots<const N: usize>(
        &self,
        p: &[Lanes<N>],
        ap: &[Lanes<N>],
    ) -> (Vec<[f64; N]>, [f64; N]) {
        let k = self.vectors.ncols();
        let n = p.len();
        let v = self.vectors.as_slice();
        // Layout: V^T ap (k x N), V^T p (k x N), p^T ap (N).
        let sums = reduce_rows(n, |rows| {
            let mut s = vec![0.0; (2 * k + 1) * N];
            for c in 0..k {
                let col = &v[c * n + rows.start..c * n + rows.end];
                let (mut ha, mut hp) = (Lanes::<N>::default(), Lanes::<N>::default());
                for ((&vr, &a), &q) in col.iter().zip(&ap[rows.clone()]).zip(&p[rows.clone()]) {
                    ha = ha + a * vr;
                    hp = hp + q * vr;
                }
                s[c * N..(c + 1) * N].copy_from_slice(&ha.0);
                s[(k + c) * N..(k + c + 1) * N].copy_from_slice(&hp.0);
            }
            let mut d = Lanes::<N>::default();
            for (&a, q) in ap[rows.clone()].iter().zip(&p[rows]) {
                d = d + a.scale(q.0);
            }
            s[2 * k * N..].copy_from_slice(&d.0);
            s
        });
        let h: Vec<[f64; N]> = (0..k)
            .map(|c| std::array::from_fn(|l| sums[c * N + l]))
            .collect();
        let pap = std::array::from_fn(|l| {
            let along: f64 = (0..k).map(|c| sums[(k + c) * N + l] * h[c][l]).sum();
            sums[2 * k * N + l] - along
        });
        (h, pap)
    }

    /// `y += alpha p`, `r -= alpha (A p - V_k h)`; returns the new `r^T r`, all in one pass.
    fn step_update<const N: usize>(
        &self,
        h: &[[f64; N]],
        alpha: [f64; N],
        p: &[Lanes<N>],
        ap: &[Lanes<N>],
        y: &mut [Lanes<N>],
        r: &mut [Lanes<N>],
    ) -> [f64; N] {
        let n = p.len();
        let v = self.vectors.as_slice();
        update_pair_rows(y, r, |row, yr, rr| {
            *yr = *yr + p[row].scale(alpha);
            let mut projected = ap[row];
            for (c, hc) in h.iter().enumerate() {
                projected = projected - Lanes(*hc) * v[c * n + row];
            }
            *rr = *rr - projected.scale(alpha);
            rr.scale(rr.0)
        })
    }
}
