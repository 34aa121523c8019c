//! The state-feedback gain `F2` in low-rank form, never formed densely: `F2 = left * right` with
//! `left` q x r and `right` r x n (r = 1 for a real `lambda_p`, 2 for a complex pair), applied
//! in `O(r n)`. The formulas are those of `obsblock_assign::StateFeedback::low_rank`:
//! `F2 = g w_p^T / (w_p^T vhat)` for a real mode and `F2 = G (W_S Vhat_S)^{-1} W_S` for a pair.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::C64;

use crate::{SparseError, SparseNullSpace};

/// `F2 = left * right` (q x n), stored as its factors.
#[derive(Debug, Clone, PartialEq)]
pub struct LowRankGain {
    /// q x r.
    pub left: DMatrix<f64>,
    /// r x n.
    pub right: DMatrix<f64>,
    /// Imaginary part dropped forming the real factors, relative to `max |F2|`: zero, since
    /// `2 Re(g a^T)` is the exact sum of the conjugate pair (kept for parity with the dense report).
    pub imaginary_residual: f64,
}

impl LowRankGain {
    /// The gain for the blocked mode with left eigenvector `w` (of `L`, `w^T L = lambda w^T`).
    pub fn new(w: &DVector<C64>, step: &SparseNullSpace, real: bool) -> Result<Self, SparseError> {
        let n = w.len();
        let q = step.g.len();
        let overlap = w.dot(&step.vhat);
        if overlap.norm() <= 1e-12 * w.norm() * step.vhat.norm() {
            return Err(SparseError::DegenerateEigenvector {
                lambda: step.lambda,
                overlap: overlap.norm(),
            });
        }
        if real {
            let left = DMatrix::from_fn(q, 1, |j, _| step.g[j].re);
            let right = DMatrix::from_fn(1, n, |_, k| (w[k] / overlap).re);
            return Ok(Self {
                left,
                right,
                imaginary_residual: 0.0,
            });
        }
        let wc = w.conjugate();
        let vc = step.vhat.conjugate();
        let x = [
            [w.dot(&step.vhat), w.dot(&vc)],
            [wc.dot(&step.vhat), wc.dot(&vc)],
        ];
        let det = x[0][0] * x[1][1] - x[0][1] * x[1][0];
        if det.norm() <= 1e-12 * (x[0][0].norm() * x[1][1].norm()).max(f64::MIN_POSITIVE) {
            return Err(SparseError::DegenerateEigenvector {
                lambda: step.lambda,
                overlap: det.norm(),
            });
        }
        // a^T = first row of X^{-1} W_S; F2 = g a^T + conj(g a^T) = 2 Re(g a^T).
        let a: Vec<C64> = (0..n)
            .map(|k| (w[k] * x[1][1] - wc[k] * x[0][1]) / det)
            .collect();
        let left = DMatrix::from_fn(q, 2, |j, c| {
            if c == 0 {
                2.0 * step.g[j].re
            } else {
                -2.0 * step.g[j].im
            }
        });
        let right = DMatrix::from_fn(2, n, |r, k| if r == 0 { a[k].re } else { a[k].im });
        // g a^T + conj(g a^T) = 2 Re(g a^T) is real by construction: nothing is dropped.
        Ok(Self {
            left,
            right,
            imaginary_residual: 0.0,
        })
    }

    /// Number of actuators `q`.
    pub fn rows(&self) -> usize {
        self.left.nrows()
    }

    /// Number of nodes `n`.
    pub fn cols(&self) -> usize {
        self.right.ncols()
    }

    /// Rank `r` of the factorisation.
    pub fn rank(&self) -> usize {
        self.left.ncols()
    }

    /// `F2 x` (length q) in `O(r n)`.
    pub fn apply(&self, x: &[f64]) -> DVector<f64> {
        let t = DVector::from_iterator(
            self.rank(),
            (0..self.rank()).map(|r| {
                self.right
                    .row(r)
                    .iter()
                    .zip(x)
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
            }),
        );
        &self.left * t
    }

    /// `F2 x` for a complex `x`.
    pub fn apply_complex(&self, x: &[C64]) -> DVector<C64> {
        let t = DVector::from_iterator(
            self.rank(),
            (0..self.rank()).map(|r| {
                self.right
                    .row(r)
                    .iter()
                    .zip(x)
                    .map(|(a, b)| b * *a)
                    .sum::<C64>()
            }),
        );
        self.left.map(|v| C64::new(v, 0.0)) * t
    }

    /// Entry `(j, k)` of `F2`.
    pub fn entry(&self, j: usize, k: usize) -> f64 {
        (0..self.rank())
            .map(|r| self.left[(j, r)] * self.right[(r, k)])
            .sum()
    }

    /// `max |F2_jk|`, in `O(q r n)` without forming `F2`.
    pub fn max_abs_entry(&self) -> f64 {
        (0..self.rows())
            .map(|j| {
                (0..self.cols())
                    .map(|k| self.entry(j, k).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    }

    /// Frobenius norm `sqrt(trace(left^T left right right^T))`, `O(r^2 n)`.
    pub fn frobenius_norm(&self) -> f64 {
        let a = self.left.transpose() * &self.left;
        let b = &self.right * self.right.transpose();
        a.component_mul(&b).sum().max(0.0).sqrt()
    }

    /// The dense `F2` (q x n): for reports of small networks and for tests.
    pub fn to_dense(&self) -> DMatrix<f64> {
        &self.left * &self.right
    }
}
