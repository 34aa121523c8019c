//! The Laplacian `L` of a network in the paper's convention, dense and sparse (CSR), and principal
//! blocks `L[V, V]`.
//!
//! For every arc `i -> k` of weight `w`: `L[k][i] = -w`; the diagonal `L[k][k] = -sum_{i != k} L[k][i]`
//! is the weighted in-degree, so every row sums to zero. The dynamics are `xdot = -L x + B u`.

use nalgebra::{DMatrix, DVector};

use crate::network::Network;

/// A real sparse matrix in compressed sparse row form. Column indices are ascending within a row.
#[derive(Debug, Clone, PartialEq)]
pub struct CsrMatrix {
    nrows: usize,
    ncols: usize,
    row_offsets: Vec<usize>,
    col_indices: Vec<usize>,
    values: Vec<f64>,
}

impl CsrMatrix {
    /// Assemble from raw parts, checking the structure.
    ///
    /// # Errors
    /// A message when `row_offsets` does not have `nrows + 1` nondecreasing entries ending at
    /// `col_indices.len()`, the index and value arrays differ in length, or a row's column indices
    /// are not strictly ascending and below `ncols`.
    pub fn from_parts(
        nrows: usize,
        ncols: usize,
        row_offsets: Vec<usize>,
        col_indices: Vec<usize>,
        values: Vec<f64>,
    ) -> Result<Self, String> {
        if row_offsets.len() != nrows + 1
            || row_offsets[0] != 0
            || row_offsets[nrows] != col_indices.len()
        {
            return Err(format!(
                "row_offsets must have {} entries from 0 to {}",
                nrows + 1,
                col_indices.len()
            ));
        }
        if values.len() != col_indices.len() {
            return Err(format!(
                "{} values for {} column indices",
                values.len(),
                col_indices.len()
            ));
        }
        for r in 0..nrows {
            if row_offsets[r] > row_offsets[r + 1] {
                return Err(format!("row_offsets decrease at row {r}"));
            }
            let cols = &col_indices[row_offsets[r]..row_offsets[r + 1]];
            if cols.windows(2).any(|w| w[0] >= w[1]) || cols.last().is_some_and(|&c| c >= ncols) {
                return Err(format!(
                    "row {r}: column indices must be ascending and below {ncols}"
                ));
            }
        }
        Ok(Self {
            nrows,
            ncols,
            row_offsets,
            col_indices,
            values,
        })
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.nrows
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.ncols
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Row `r` occupies `col_indices[row_offsets[r]..row_offsets[r + 1]]`; `nrows + 1` entries.
    pub fn row_offsets(&self) -> &[usize] {
        &self.row_offsets
    }

    /// Column index of every stored entry.
    pub fn col_indices(&self) -> &[usize] {
        &self.col_indices
    }

    /// Value of every stored entry.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The column indices and values of row `r`.
    ///
    /// # Panics
    /// If `r >= nrows()`.
    pub fn row(&self, r: usize) -> (&[usize], &[f64]) {
        let range = self.row_offsets[r]..self.row_offsets[r + 1];
        (&self.col_indices[range.clone()], &self.values[range])
    }

    /// Entry `(r, c)` (zero when not stored); binary search within the row.
    ///
    /// # Panics
    /// If `r >= nrows()`.
    pub fn get(&self, r: usize, c: usize) -> f64 {
        let (cols, vals) = self.row(r);
        cols.binary_search(&c).map_or(0.0, |p| vals[p])
    }

    /// `y = A x` into a caller-provided buffer.
    ///
    /// # Panics
    /// If `x.len() != ncols()` or `y.len() != nrows()`.
    pub fn mul_vec_into(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.ncols, "x must have ncols entries");
        assert_eq!(y.len(), self.nrows, "y must have nrows entries");
        for (r, yr) in y.iter_mut().enumerate() {
            let range = self.row_offsets[r]..self.row_offsets[r + 1];
            *yr = self.col_indices[range.clone()]
                .iter()
                .zip(&self.values[range])
                .map(|(&c, &v)| v * x[c])
                .sum();
        }
    }

    /// `A x`.
    ///
    /// # Panics
    /// If `x.len() != ncols()`.
    pub fn mul_vec(&self, x: &DVector<f64>) -> DVector<f64> {
        let mut y = DVector::zeros(self.nrows);
        self.mul_vec_into(x.as_slice(), y.as_mut_slice());
        y
    }

    /// Whether `A = A^T` exactly (pattern and values), without building the transpose: every
    /// stored `(r, c, v)` above the diagonal has its mirror `(c, r, v)` stored (a binary search
    /// in row `c`), and there are as many entries below the diagonal as above, so the mirrors
    /// are all of them. O(nnz log d) for rows of at most `d` entries, no allocation.
    pub fn is_symmetric(&self) -> bool {
        if self.nrows != self.ncols {
            return false;
        }
        let (mut above, mut below) = (0usize, 0usize);
        for r in 0..self.nrows {
            let (cols, vals) = self.row(r);
            for (&c, &v) in cols.iter().zip(vals) {
                if c < r {
                    below += 1;
                    continue;
                }
                if c == r {
                    continue;
                }
                above += 1;
                let (mirror_cols, mirror_vals) = self.row(c);
                if !mirror_cols
                    .binary_search(&r)
                    .is_ok_and(|p| mirror_vals[p] == v)
                {
                    return false;
                }
            }
        }
        above == below
    }

    /// `||A||_inf`: the largest absolute row sum. O(nnz).
    pub fn norm_inf(&self) -> f64 {
        (0..self.nrows)
            .map(|r| self.row(r).1.iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    /// `||A||_1`: the largest absolute column sum. O(nnz) and one vector of `ncols` sums.
    pub fn norm_one(&self) -> f64 {
        let mut sums = vec![0.0; self.ncols];
        for (&c, &v) in self.col_indices.iter().zip(&self.values) {
            sums[c] += v.abs();
        }
        sums.into_iter().fold(0.0, f64::max)
    }

    /// The transpose, in O(nnz) by a counting sort on columns.
    pub fn transpose(&self) -> CsrMatrix {
        let mut offsets = vec![0usize; self.ncols + 1];
        for &c in &self.col_indices {
            offsets[c + 1] += 1;
        }
        for c in 0..self.ncols {
            offsets[c + 1] += offsets[c];
        }
        let mut next = offsets.clone();
        let mut cols = vec![0usize; self.nnz()];
        let mut vals = vec![0.0; self.nnz()];
        for r in 0..self.nrows {
            for p in self.row_offsets[r]..self.row_offsets[r + 1] {
                let c = self.col_indices[p];
                cols[next[c]] = r;
                vals[next[c]] = self.values[p];
                next[c] += 1;
            }
        }
        CsrMatrix {
            nrows: self.ncols,
            ncols: self.nrows,
            row_offsets: offsets,
            col_indices: cols,
            values: vals,
        }
    }

    /// The dense matrix (for small sizes and tests).
    pub fn to_dense(&self) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.nrows, self.ncols);
        for r in 0..self.nrows {
            let (cols, vals) = self.row(r);
            for (&c, &v) in cols.iter().zip(vals) {
                m[(r, c)] = v;
            }
        }
        m
    }
}

impl Network {
    /// `max(||L||_1, ||L||_inf)` in O(n + arcs), without building `L`: row `k` of `L` sums to
    /// `2 in_k` in absolute value and column `i` to `in_i + out_i` (weighted degrees). Every
    /// eigenvalue of `L` lies within this distance of 0 (Gershgorin).
    pub fn laplacian_scale(&self) -> f64 {
        (0..self.node_count())
            .map(|k| {
                let inward = self.in_strength(k);
                let outward: f64 = self.out_weights(k).iter().sum();
                (2.0 * inward).max(inward + outward)
            })
            .fold(0.0, f64::max)
    }

    /// The dense Laplacian `L` (n x n): `L[k][i] = -w` for each arc `i -> k`, `L[k][k]` = weighted
    /// in-degree. O(n^2) memory: use [`Network::laplacian_csr`] for large networks.
    pub fn laplacian(&self) -> DMatrix<f64> {
        let n = self.node_count();
        let mut l = DMatrix::zeros(n, n);
        for k in 0..n {
            for (&i, &w) in self.in_neighbours(k).iter().zip(self.in_weights(k)) {
                l[(k, i)] = -w;
                l[(k, k)] += w;
            }
        }
        l
    }

    /// The Laplacian in CSR form, built in O(n + arcs): row `k` holds the in-neighbours of `k` and
    /// the diagonal, columns ascending. `nnz = n + arc_count()`.
    pub fn laplacian_csr(&self) -> CsrMatrix {
        let n = self.node_count();
        let nnz = n + self.arc_count();
        let mut row_offsets = Vec::with_capacity(n + 1);
        let mut col_indices = Vec::with_capacity(nnz);
        let mut values = Vec::with_capacity(nnz);
        row_offsets.push(0);
        for k in 0..n {
            let (nbrs, ws) = (self.in_neighbours(k), self.in_weights(k));
            let split = nbrs.partition_point(|&i| i < k);
            let degree: f64 = ws.iter().sum();
            col_indices.extend_from_slice(&nbrs[..split]);
            values.extend(ws[..split].iter().map(|w| -w));
            col_indices.push(k);
            values.push(degree);
            col_indices.extend_from_slice(&nbrs[split..]);
            values.extend(ws[split..].iter().map(|w| -w));
            row_offsets.push(col_indices.len());
        }
        CsrMatrix {
            nrows: n,
            ncols: n,
            row_offsets,
            col_indices,
            values,
        }
    }

    /// The principal block `L[V, V]` (rows and columns in the order of `nodes`), e.g. `L[V_2, V_2]`
    /// of Corollary 1. The diagonal keeps the full weighted in-degree (arcs from outside `V` count).
    ///
    /// # Panics
    /// If a node is out of range.
    pub fn induced_laplacian_block(&self, nodes: &[usize]) -> DMatrix<f64> {
        let n = self.node_count();
        let mut position = vec![usize::MAX; n];
        for (p, &v) in nodes.iter().enumerate() {
            position[v] = p;
        }
        let mut block = DMatrix::zeros(nodes.len(), nodes.len());
        for (pk, &k) in nodes.iter().enumerate() {
            for (&i, &w) in self.in_neighbours(k).iter().zip(self.in_weights(k)) {
                block[(pk, pk)] += w;
                if position[i] != usize::MAX {
                    block[(pk, position[i])] = -w;
                }
            }
        }
        block
    }
}
