//! Linear operators `y = A x`: what the adaptive integrator needs of a system matrix.
//!
//! A [`LinearOperator`] only has to multiply a vector; the Laplacian of a large network is a
//! [`CompactCsr`] (compressed sparse rows with `u32` column indices: 12 bytes per entry instead
//! of 16, which matters because a sparse product is limited by memory traffic) or the graph
//! crate's [`obsblock_graph::CsrMatrix`], a small one a dense [`DMatrix`]. Closed loops ([`crate::ClosedLoop`]) are operators too: one
//! application costs one Laplacian product per block plus the low-rank controller and observer
//! terms.

use nalgebra::DMatrix;
use rayon::prelude::*;

use crate::SimError;

/// Sparse products of at least this many rows run on rayon's thread pool.
const PARALLEL_ROWS: usize = 32_768;
/// Rows per parallel task.
const ROW_BLOCK: usize = 8192;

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

/// A square sparse matrix in compressed sparse row form.
#[derive(Debug, Clone, PartialEq)]
pub struct CompactCsr {
    n: usize,
    row_start: Vec<usize>,
    cols: Vec<u32>,
    values: Vec<f64>,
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
        let mut row_start = vec![0usize; n + 1];
        let mut cols = Vec::with_capacity(sorted.len());
        let mut values: Vec<f64> = Vec::with_capacity(sorted.len());
        let mut last: Option<(usize, usize)> = None;
        for (i, j, v) in sorted {
            if last == Some((i, j)) {
                if let Some(x) = values.last_mut() {
                    *x += v;
                }
            } else {
                cols.push(j as u32);
                values.push(v);
                row_start[i + 1] += 1;
                last = Some((i, j));
            }
        }
        for i in 0..n {
            row_start[i + 1] += row_start[i];
        }
        let mut m = Self {
            n,
            row_start,
            cols,
            values,
        };
        m.drop_zeros();
        Ok(m)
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
        let mut t = Vec::with_capacity(m.nnz());
        for i in 0..m.nrows() {
            let (cols, vals) = m.row(i);
            t.extend(cols.iter().zip(vals).map(|(&j, &v)| (i, j, v)));
        }
        Self::from_triplets(m.nrows(), &t)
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

    fn drop_zeros(&mut self) {
        let mut w = 0;
        let mut start = 0;
        for i in 0..self.n {
            let end = self.row_start[i + 1];
            for k in start..end {
                if self.values[k] != 0.0 {
                    self.cols[w] = self.cols[k];
                    self.values[w] = self.values[k];
                    w += 1;
                }
            }
            start = end;
            self.row_start[i + 1] = w;
        }
        self.cols.truncate(w);
        self.values.truncate(w);
    }

    /// `ys[r] = alpha (A x)[first + r]` for the rows of `ys`.
    fn rows_into(&self, first: usize, alpha: f64, x: &[f64], ys: &mut [f64]) {
        let starts = &self.row_start[first..first + ys.len() + 1];
        for (yi, w) in ys.iter_mut().zip(starts.windows(2)) {
            let (cols, vals) = (&self.cols[w[0]..w[1]], &self.values[w[0]..w[1]]);
            let mut s = 0.0;
            for (&j, &v) in cols.iter().zip(vals) {
                s += v * x[j as usize];
            }
            *yi = alpha * s;
        }
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// The entries of row `i`: column indices and values.
    pub fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let r = self.row_start[i]..self.row_start[i + 1];
        (&self.cols[r.clone()], &self.values[r])
    }
}

impl LinearOperator for CompactCsr {
    fn dim(&self) -> usize {
        self.n
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.apply_scaled(1.0, x, y);
    }

    fn apply_scaled(&self, alpha: f64, x: &[f64], y: &mut [f64]) {
        let x = &x[..self.n];
        let y = &mut y[..self.n];
        if self.n >= PARALLEL_ROWS {
            // Large networks: row blocks on rayon's pool (the product is bound by memory latency,
            // so both cores' outstanding loads help).
            y.par_chunks_mut(ROW_BLOCK)
                .enumerate()
                .for_each(|(b, ys)| self.rows_into(b * ROW_BLOCK, alpha, x, ys));
        } else {
            self.rows_into(0, alpha, x, y);
        }
    }

    fn bytes_per_apply(&self) -> usize {
        // values + column indices + row pointers + x gathered once + y written once.
        self.nnz() * (8 + 4) + (self.n + 1) * 8 + 2 * 8 * self.n
    }

    fn to_dense(&self) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(self.n, self.n);
        for i in 0..self.n {
            let (c, v) = self.row(i);
            for (&j, &x) in c.iter().zip(v) {
                a[(i, j as usize)] = x;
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
