//! Linear operators `y = A x`: what the adaptive integrator needs of a system matrix.
//!
//! A [`LinearOperator`] only has to multiply a vector; the Laplacian of a large network is a
//! [`CompactCsr`] (the graph crate's compact layout: `u32` column indices and, for unweighted
//! networks, no stored off-diagonal values, because a sparse product is limited by memory
//! traffic) or the graph crate's [`obsblock_graph::CsrMatrix`], a small one a dense
//! [`DMatrix`]. Closed loops ([`crate::ClosedLoop`]) are operators too: one
//! application costs one Laplacian product per block plus the low-rank controller and observer
//! terms.

use nalgebra::DMatrix;
use obsblock_graph::CompactMatrix;
use rayon::prelude::*;

use crate::SimError;

use crate::vector::{CHUNK as ROW_BLOCK, PARALLEL_LEN as PARALLEL_ROWS};

/// A square linear map `x -> A x` on `R^dim`.
pub trait LinearOperator {
    /// The dimension (number of rows and columns).
    fn dim(&self) -> usize;

    /// `y = A x`; both slices have length [`dim`](Self::dim).
    fn apply(&self, x: &[f64], y: &mut [f64]);

    /// `y = alpha A x` (one pass for sparse matrices; by default `apply` then a scaling pass).
    fn apply_scaled(&self, alpha: f64, x: &[f64], y: &mut [f64]) {
        self.apply(x, y);
        if alpha != 1.0 {
            y.iter_mut().for_each(|v| *v *= alpha);
        }
    }

    /// Bytes of matrix data one application reads (for throughput reports); 0 when unknown.
    fn bytes_per_apply(&self) -> usize {
        0
    }

    /// The operator as a dense matrix (by default from its action on the unit vectors).
    fn to_dense(&self) -> DMatrix<f64> {
        let n = self.dim();
        let mut a = DMatrix::zeros(n, n);
        let mut e = vec![0.0; n];
        let mut col = vec![0.0; n];
        for j in 0..n {
            e[j] = 1.0;
            self.apply(&e, &mut col);
            a.column_mut(j).copy_from_slice(&col);
            e[j] = 0.0;
        }
        a
    }
}

impl LinearOperator for DMatrix<f64> {
    fn dim(&self) -> usize {
        self.nrows()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for (j, &xj) in x.iter().enumerate() {
            if xj != 0.0 {
                for (yi, aij) in y.iter_mut().zip(self.column(j).iter()) {
                    *yi += aij * xj;
                }
            }
        }
    }

    fn bytes_per_apply(&self) -> usize {
        8 * self.nrows() * self.ncols()
    }

    fn to_dense(&self) -> DMatrix<f64> {
        self.clone()
    }
}

/// A square sparse matrix in the graph crate's compact product layout ([`CompactMatrix`]:
/// `u32` column indices, no stored off-diagonal values when they are all equal, as in the
/// Laplacian of an unweighted network), with products parallel over row blocks for large sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct CompactCsr {
    matrix: CompactMatrix,
}

impl CompactCsr {
    /// Build an `n x n` matrix from `(row, col, value)` triplets (0-based); duplicates are summed,
    /// explicit zeros dropped.
    pub fn from_triplets(n: usize, triplets: &[(usize, usize, f64)]) -> Result<Self, SimError> {
        if n > u32::MAX as usize {
            return Err(SimError::InvalidOption {
                what: "sparse matrix size",
                reason: format!("{n} rows exceed 2^32"),
            });
        }
        let mut sorted: Vec<(usize, usize, f64)> = Vec::with_capacity(triplets.len());
        for (k, &(i, j, v)) in triplets.iter().enumerate() {
            if i >= n || j >= n {
                return Err(SimError::DimensionMismatch {
                    what: format!("sparse matrix entry {}", k + 1),
                    expected: format!("row and column in 1..={n}"),
                    found: format!("row {}, column {}", i + 1, j + 1),
                });
            }
            if !v.is_finite() {
                return Err(SimError::NonFinite {
                    what: "sparse matrix".into(),
                    at: format!("row {}, column {}", i + 1, j + 1),
                });
            }
            sorted.push((i, j, v));
        }
        sorted.sort_unstable_by_key(|&(i, j, _)| (i, j));
        // Sum duplicates, then drop the entries that are (or summed to) zero.
        let mut merged: Vec<(usize, usize, f64)> = Vec::with_capacity(sorted.len());
        for (i, j, v) in sorted {
            match merged.last_mut() {
                Some(last) if (last.0, last.1) == (i, j) => last.2 += v,
                _ => merged.push((i, j, v)),
            }
        }
        merged.retain(|e| e.2 != 0.0);
        let mut offsets = vec![0usize; n + 1];
        for &(i, _, _) in &merged {
            offsets[i + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let cols = merged.iter().map(|e| e.1).collect();
        let values = merged.iter().map(|e| e.2).collect();
        let csr = obsblock_graph::CsrMatrix::from_parts(n, n, offsets, cols, values).map_err(
            |reason| SimError::InvalidOption {
                what: "sparse matrix",
                reason,
            },
        )?;
        Self::from_graph(&csr)
    }

    /// The compact form of the graph crate's CSR matrix (e.g. `Network::laplacian_csr()`).
    pub fn from_graph(m: &obsblock_graph::CsrMatrix) -> Result<Self, SimError> {
        if m.nrows() != m.ncols() {
            return Err(SimError::DimensionMismatch {
                what: "sparse Laplacian".into(),
                expected: "a square matrix".into(),
                found: format!("{} x {}", m.nrows(), m.ncols()),
            });
        }
        if let Some((i, j)) = (0..m.nrows()).find_map(|i| {
            let (c, v) = m.row(i);
            c.iter()
                .zip(v)
                .find(|(_, v)| !v.is_finite())
                .map(|(&j, _)| (i, j))
        }) {
            return Err(SimError::NonFinite {
                what: "sparse matrix".into(),
                at: format!("row {}, column {}", i + 1, j + 1),
            });
        }
        let matrix = CompactMatrix::from_csr(m).map_err(|reason| SimError::InvalidOption {
            what: "sparse matrix",
            reason,
        })?;
        Ok(Self { matrix })
    }

    /// The sparse form of a dense square matrix (exact zeros dropped).
    pub fn from_dense(a: &DMatrix<f64>) -> Result<Self, SimError> {
        crate::error::check_shape("dense matrix to convert", a, a.nrows(), a.nrows())?;
        let mut t = Vec::new();
        for i in 0..a.nrows() {
            for j in 0..a.ncols() {
                if a[(i, j)] != 0.0 {
                    t.push((i, j, a[(i, j)]));
                }
            }
        }
        Self::from_triplets(a.nrows(), &t)
    }

    /// Number of entries that may be nonzero.
    pub fn nnz(&self) -> usize {
        self.matrix.nnz()
    }

    /// `max_i sum_j |A_ij|`, the infinity norm: a bound on the spectral radius (for a Laplacian
    /// `2 max_i L_ii`, and its spectrum lies in the disc through 0 and that bound, Gershgorin).
    pub fn max_abs_row_sum(&self) -> f64 {
        (0..self.matrix.dim())
            .map(|i| self.row(i).map(|(_, v)| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    /// The entries of row `i` as `(column, value)` pairs.
    pub fn row(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.matrix.row(i)
    }
}

impl LinearOperator for CompactCsr {
    fn dim(&self) -> usize {
        self.matrix.dim()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.apply_scaled(1.0, x, y);
    }

    fn apply_scaled(&self, alpha: f64, x: &[f64], y: &mut [f64]) {
        let n = self.matrix.dim();
        let x = &x[..n];
        let y = &mut y[..n];
        let scaled = |ax: f64, _: f64, _: f64| alpha * ax;
        if n >= PARALLEL_ROWS {
            // Large networks: row blocks on rayon's pool (the product is bound by memory latency,
            // so both cores' outstanding loads help).
            y.par_chunks_mut(ROW_BLOCK)
                .enumerate()
                .for_each(|(b, ys)| self.matrix.update_rows(b * ROW_BLOCK, x, ys, scaled));
        } else {
            self.matrix.update_rows(0, x, y, scaled);
        }
    }

    fn bytes_per_apply(&self) -> usize {
        self.matrix.bytes_per_apply()
    }

    fn to_dense(&self) -> DMatrix<f64> {
        let n = self.matrix.dim();
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n {
            for (j, x) in self.row(i) {
                a[(i, j)] = x;
            }
        }
        a
    }
}

impl LinearOperator for obsblock_graph::CsrMatrix {
    fn dim(&self) -> usize {
        self.nrows()
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.mul_vec_into(x, y);
    }

    fn bytes_per_apply(&self) -> usize {
        self.nnz() * (8 + 8) + (self.nrows() + 1) * 8 + 2 * 8 * self.nrows()
    }

    fn to_dense(&self) -> DMatrix<f64> {
        obsblock_graph::CsrMatrix::to_dense(self)
    }
}
