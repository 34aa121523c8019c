//! The state-feedback gain `F2` in low-rank form, never formed densely: `F2 = left * right` with
//! `left` q x r and `right` r x n (r = 1 for a real `lambda_p`, 2 for a complex pair), applied
//! in `O(r n)`. The factors come from `obsblock_assign::low_rank_factors`, the formula both
//! engines share: `F2 = g w_p^T / (w_p^T vhat)` for a real mode, `G (W_S Vhat_S)^{-1} W_S` for a pair.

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
    /// The gain for the blocked mode with left eigenvector `w` (of `L`, `w^T L = lambda w^T`),
    /// by the formula both engines share ([`obsblock_assign::low_rank_factors`]).
    pub fn new(w: &DVector<C64>, step: &SparseNullSpace, real: bool) -> Result<Self, SparseError> {
        let (left, right) =
            obsblock_assign::low_rank_factors(w, &step.vhat, &step.g, step.lambda, real)?;
        Ok(Self {
            left,
            right,
            imaginary_residual: 0.0,
        })
    }

    /// The output-feedback gain `F1 C_O` (q x n) as the factors `F1` (q x h) and `C_O` (h x n,
    /// one unit row per sensor of `sensors`), for what takes any state-space gain (the leak
    /// Jacobian, [`crate::SparseDesign::leak`]).
    pub fn output_feedback(f1: &DMatrix<f64>, sensors: &[usize], n: usize) -> Self {
        let mut right = DMatrix::<f64>::zeros(sensors.len(), n);
        for (row, &s) in sensors.iter().enumerate() {
            right[(row, s)] = 1.0;
        }
        Self {
            left: f1.clone(),
            right,
            imaginary_residual: 0.0,
        }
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
        obsblock_assign::factors_norm(&self.left, &self.right)
    }

    /// The dense `F2` (q x n): for reports of small networks and for tests.
    pub fn to_dense(&self) -> DMatrix<f64> {
        &self.left * &self.right
    }
}
