//! [`CompactMatrix`]: a square sparse matrix laid out for fast products `y = A x`, which every
//! Krylov method and every time step of a large network spends its time in.
//!
//! Column indices are 32-bit, and when every off-diagonal entry has the same value (the
//! Laplacian of an unweighted network) the off-diagonal values are not stored at all:
//! `(A x)_r = d_r x_r + w sum_{c ~ r} x_c`, 4 bytes per off-diagonal entry instead of 16 in a
//! general CSR. A product is bound by memory traffic and, on a million-node small-world
//! network, by the latency of the gathers along rewired edges, so the smaller layout pays twice.
//!
//! The kernel is serial over a range of rows ([`CompactMatrix::update_rows`]), generic over the
//! scalar (real or complex vectors), and fuses an elementwise update into the product
//! (`y_r = f((A x)_r, x_r, y_r)`), so that a Chebyshev step or a shifted product streams the
//! vectors once. Callers split the rows over threads (obsblock-sparse and obsblock-sim do with
//! rayon); this crate stays free of a thread pool.

use std::ops::{Add, Mul};

use crate::CsrMatrix;

/// How the stored entries carry their values.
#[derive(Debug, Clone, PartialEq)]
enum Values {
    /// One value per stored entry (diagonal included).
    General(Vec<f64>),
    /// Off-diagonal entries all equal `weight` and are not stored; the diagonal apart.
    Uniform { diagonal: Vec<f64>, weight: f64 },
}

/// A square sparse matrix in a compact row layout for products (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct CompactMatrix {
    offsets: Vec<usize>,
    cols: Vec<u32>,
    values: Values,
}

/// Scalars the kernel multiplies: `f64` and complex numbers (anything that adds and scales by
/// a real).
pub trait KernelScalar:
    Copy + Default + Send + Sync + Add<Output = Self> + Mul<f64, Output = Self>
{
}

impl<T> KernelScalar for T where
    T: Copy + Default + Send + Sync + Add<Output = T> + Mul<f64, Output = T>
{
}

impl CompactMatrix {
    /// The compact form of a square CSR matrix; the uniform layout when every off-diagonal entry
    /// has the same value.
    ///
    /// # Errors
    /// A message when `a` is not square, has more than `u32::MAX` columns, or stores a column
    /// index out of range (the kernels rely on every column being an entry of `x`).
    pub fn from_csr(a: &CsrMatrix) -> Result<Self, String> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(format!("a {} x {} matrix is not square", n, a.ncols()));
        }
        if u32::try_from(n).is_err() {
            return Err(format!(
                "{n} rows exceed the 2^32 limit of the compact layout"
            ));
        }
        // The kernels gather `x[col]` unchecked: every column must be a row of `x`.
        if let Some(&c) = a.col_indices().iter().find(|&&c| c >= n) {
            return Err(format!("column index {c} is out of range for {n} columns"));
        }
        let off_diagonal = |r: usize| {
            let (c, v) = a.row(r);
            c.iter()
                .zip(v)
                .filter(move |(c, _)| **c != r)
                .map(|(_, v)| *v)
        };
        let weight = (0..n).flat_map(off_diagonal).next();
        let uniform = weight.is_some_and(|w| (0..n).all(|r| off_diagonal(r).all(|v| v == w)));
        if let (true, Some(weight)) = (uniform, weight) {
            let mut offsets = Vec::with_capacity(n + 1);
            let mut cols = Vec::with_capacity(a.nnz());
            let mut diagonal = vec![0.0; n];
            offsets.push(0);
            for (r, d) in diagonal.iter_mut().enumerate() {
                let (c, v) = a.row(r);
                for (&c, &v) in c.iter().zip(v) {
                    if c == r {
                        *d = v;
                    } else {
                        cols.push(c as u32);
                    }
                }
                offsets.push(cols.len());
            }
            return Ok(Self {
                offsets,
                cols,
                values: Values::Uniform { diagonal, weight },
            });
        }
        Ok(Self {
            offsets: a.row_offsets().to_vec(),
            cols: a.col_indices().iter().map(|&c| c as u32).collect(),
            values: Values::General(a.values().to_vec()),
        })
    }

    /// The CSR form: `from_csr`'s input again whenever that stored every diagonal entry (the
    /// uniform layout keeps the diagonal as values, so a row without a stored diagonal comes
    /// back with an explicit zero there). O(nnz).
    pub fn to_csr(&self) -> CsrMatrix {
        let n = self.dim();
        let mut offsets = Vec::with_capacity(n + 1);
        let mut cols = Vec::with_capacity(self.nnz());
        let mut values = Vec::with_capacity(self.nnz());
        offsets.push(0);
        for r in 0..n {
            let mut entries = self.row(r);
            // The uniform layout yields the diagonal first: merge it into column order.
            let mut diagonal = if self.is_uniform() {
                entries.next()
            } else {
                None
            };
            for (c, v) in entries {
                if let Some((d, dv)) = diagonal.filter(|_| c > r) {
                    cols.push(d);
                    values.push(dv);
                    diagonal = None;
                }
                cols.push(c);
                values.push(v);
            }
            if let Some((d, dv)) = diagonal {
                cols.push(d);
                values.push(dv);
            }
            offsets.push(cols.len());
        }
        CsrMatrix::from_parts(n, n, offsets, cols, values)
            .expect("a compact matrix's rows are ascending and in range")
    }

    /// Number of rows (and columns).
    pub fn dim(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Whether the off-diagonal values are one shared weight (not stored).
    pub fn is_uniform(&self) -> bool {
        matches!(self.values, Values::Uniform { .. })
    }

    /// Number of entries of the matrix that may be nonzero (stored or implied).
    pub fn nnz(&self) -> usize {
        match &self.values {
            Values::General(v) => v.len(),
            Values::Uniform { diagonal, .. } => self.cols.len() + diagonal.len(),
        }
    }

    /// Bytes one product reads and writes: the layout, one read of `x` and one write of `y`
    /// (for throughput reports).
    pub fn bytes_per_apply(&self) -> usize {
        let values = match &self.values {
            Values::General(v) => 8 * v.len(),
            Values::Uniform { diagonal, .. } => 8 * diagonal.len(),
        };
        4 * self.cols.len() + 8 * self.offsets.len() + values + 2 * 8 * self.dim()
    }

    /// Row `r` as `(column, value)` pairs, ascending by column except that the diagonal comes
    /// first in the uniform layout.
    ///
    /// # Panics
    /// If `r >= dim()`.
    pub fn row(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let range = self.offsets[r]..self.offsets[r + 1];
        let cols = self.cols[range.clone()].iter().map(|&c| c as usize);
        let (diag, vals): (Option<(usize, f64)>, Box<dyn Iterator<Item = f64>>) = match &self.values
        {
            Values::General(v) => (None, Box::new(v[range].iter().copied())),
            Values::Uniform { diagonal, weight } => {
                (Some((r, diagonal[r])), Box::new(std::iter::repeat(*weight)))
            }
        };
        diag.into_iter().chain(cols.zip(vals))
    }

    /// `ys[i] = f((A x)_r, x_r, ys[i])` for the rows `r = first + i` of the slice `ys`.
    ///
    /// # Panics
    /// If `x.len() < dim()` or the rows run past `dim()`.
    #[inline]
    pub fn update_rows<T: KernelScalar>(
        &self,
        first: usize,
        x: &[T],
        ys: &mut [T],
        f: impl Fn(T, T, T) -> T,
    ) {
        // The gathers below are unchecked: `x` must hold every column.
        assert!(x.len() >= self.dim(), "x must have dim entries");
        let offsets = &self.offsets[first..first + ys.len() + 1];
        match &self.values {
            Values::General(v) => {
                for (i, (yr, w)) in ys.iter_mut().zip(offsets.windows(2)).enumerate() {
                    let (cols, vals) = (&self.cols[w[0]..w[1]], &v[w[0]..w[1]]);
                    // SAFETY: stored columns are below `dim()` (`from_csr` checks them), and
                    // `dim() <= x.len()` (asserted above).
                    let s = sum_pairs(cols.len(), |k| unsafe {
                        *x.get_unchecked(cols[k] as usize) * vals[k]
                    });
                    *yr = f(s, x[first + i], *yr);
                }
            }
            Values::Uniform { diagonal, weight } => {
                let diagonal = &diagonal[first..first + ys.len()];
                if self.dim() >= PREFETCH_MIN_DIM {
                    self.uniform_rows::<T, true>(first, x, ys, diagonal, *weight, f);
                } else {
                    self.uniform_rows::<T, false>(first, x, ys, diagonal, *weight, f);
                }
            }
        }
    }

    /// The uniform layout's rows; with `PREFETCH`, each row first asks for the entries of `x`
    /// that a row some [`PREFETCH_DISTANCE`] entries ahead will gather.
    #[inline(always)]
    fn uniform_rows<T: KernelScalar, const PREFETCH: bool>(
        &self,
        first: usize,
        x: &[T],
        ys: &mut [T],
        diagonal: &[f64],
        weight: f64,
        f: impl Fn(T, T, T) -> T,
    ) {
        let offsets = &self.offsets[first..first + ys.len() + 1];
        let xs = &x[first..first + ys.len()];
        let rows = ys
            .iter_mut()
            .zip(offsets.windows(2))
            .zip(diagonal.iter().zip(xs));
        for ((yr, w), (&d, &xr)) in rows {
            if PREFETCH {
                let ahead = (w[0] + PREFETCH_DISTANCE).min(self.cols.len());
                let ahead_end = (w[1] + PREFETCH_DISTANCE).min(self.cols.len());
                for &c in &self.cols[ahead..ahead_end] {
                    prefetch(x, c as usize);
                }
            }
            let cols = &self.cols[w[0]..w[1]];
            // SAFETY: every stored column is below `dim()` (`from_csr` checks them), and `x` has
            // at least `dim()` entries (asserted in `update_rows`, the only caller). Checked gathers made a 10^6-node
            // Watts–Strogatz product 8.0 ms instead of 5.3 (`csr_matvec` benchmark).
            let s = sum_pairs(cols.len(), |k| unsafe {
                *x.get_unchecked(cols[k] as usize)
            });
            *yr = f(xr * d + s * weight, xr, *yr);
        }
    }

    /// `y = A x`, serially (callers with a thread pool split [`CompactMatrix::update_rows`]).
    ///
    /// # Panics
    /// If `x.len()` or `y.len()` differs from `dim()`.
    pub fn mul_vec_into<T: KernelScalar>(&self, x: &[T], y: &mut [T]) {
        assert_eq!(x.len(), self.dim(), "x must have dim entries");
        assert_eq!(y.len(), self.dim(), "y must have dim entries");
        self.update_rows(0, x, y, |ax, _, _| ax);
    }
}

/// How many entries ahead the uniform kernel asks for `x[col]` (see [`prefetch`]).
const PREFETCH_DISTANCE: usize = 256;
/// Prefetch from this many rows on: below, `x` stays in cache and the hints only cost (at 10^5
/// nodes they made the product twice slower; at 10^6 a third faster, 28 -> 18 ms serially on a
/// Watts–Strogatz network).
const PREFETCH_MIN_DIM: usize = 1 << 19;

/// Hint the processor to load `x[i]` into cache (a no-op where there is no such instruction).
/// The gathers along a small-world network's random long edges miss every cache at a million
/// nodes; asking for them some rows ahead overlaps the misses instead of serving them in turn.
#[inline(always)]
fn prefetch<T>(x: &[T], i: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(p) = x.get(i) {
        // SAFETY: a prefetch never faults and has no architectural effect (only the cache
        // changes), and SSE is part of the x86_64 baseline; the address is that of an element.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                (p as *const T).cast::<i8>(),
            );
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (x, i);
}

/// `sum_{k < len} term(k)` with two interleaved accumulators: a row of a network Laplacian has a
/// handful of entries, and a single running sum would make each addition wait for the previous
/// one (the product is then bound by the adder's latency, not by memory).
#[inline(always)]
fn sum_pairs<T: KernelScalar>(len: usize, term: impl Fn(usize) -> T) -> T {
    let (mut s0, mut s1) = (T::default(), T::default());
    let mut k = 0;
    while k + 1 < len {
        s0 = s0 + term(k);
        s1 = s1 + term(k + 1);
        k += 2;
    }
    if k < len {
        s0 = s0 + term(k);
    }
    s0 + s1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Edge, Network};

    fn laplacian(weights: &[f64]) -> CsrMatrix {
        let edges = [(0, 1), (1, 2), (2, 0), (2, 3)]
            .iter()
            .zip(weights)
            .map(|(&(a, b), &w)| Edge::new(a, b, w));
        Network::from_edges(4, false, edges)
            .unwrap()
            .laplacian_csr()
    }

    #[test]
    fn both_layouts_match_the_csr_product_and_fuse_updates() {
        let x = [0.3, -1.0, 2.5, 0.7];
        for (a, uniform) in [
            (laplacian(&[2.0; 4]), true),
            (laplacian(&[1.0, 2.0, 0.5, 3.0]), false),
        ] {
            let k = CompactMatrix::from_csr(&a).unwrap();
            assert_eq!(k.is_uniform(), uniform);
            assert_eq!(k.nnz(), a.nnz());
            let mut want = [0.0; 4];
            a.mul_vec_into(&x, &mut want);
            let mut got = [0.0; 4];
            k.mul_vec_into(&x, &mut got);
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() <= 1e-15 * w.abs().max(1.0),
                    "{got:?} vs {want:?}"
                );
            }
            let mut y = [1.0; 2];
            k.update_rows(2, &x, &mut y, |ax, xr, yr| ax - 2.0 * xr + yr);
            for (i, yi) in y.iter().enumerate() {
                assert!((yi - (want[2 + i] - 2.0 * x[2 + i] + 1.0)).abs() <= 1e-14);
            }
            for (r, w) in want.iter().enumerate() {
                let s: f64 = k.row(r).map(|(c, v)| v * x[c]).sum();
                assert!((s - w).abs() <= 1e-14);
            }
            assert_eq!(k.to_csr(), a);
        }
        // Directed, weighted and unweighted: the CSR comes back entry for entry (Laplacians
        // store every diagonal entry, the diagonal lands in column order).
        for seed in 0..20 {
            let mut rng = crate::Rng::seed_from_u64(seed);
            let n = 2 + (seed as usize % 9);
            let edges = (0..3 * n).filter_map(|_| {
                let (a, b) = (rng.index(n), rng.index(n));
                let w = if seed % 2 == 0 {
                    1.0
                } else {
                    rng.uniform(0.5, 2.0)
                };
                (a != b).then(|| Edge::new(a, b, w))
            });
            let mut seen = std::collections::BTreeSet::new();
            let edges: Vec<Edge> = edges.filter(|e| seen.insert((e.from, e.to))).collect();
            let a = Network::from_edges(n, true, edges).unwrap().laplacian_csr();
            let k = CompactMatrix::from_csr(&a).unwrap();
            assert_eq!(k.is_uniform(), seed % 2 == 0 && a.nnz() > n, "seed {seed}");
            assert_eq!(k.to_csr(), a, "seed {seed}");
        }
    }

    #[test]
    fn the_prefetching_path_computes_the_same_product() {
        // A ring just above the prefetch threshold, so the hinted loop runs.
        let n = PREFETCH_MIN_DIM + 3;
        let edges = (0..n).map(|i| Edge::unit(i, (i + 1) % n));
        let a = Network::from_edges(n, false, edges)
            .unwrap()
            .laplacian_csr();
        let k = CompactMatrix::from_csr(&a).unwrap();
        assert!(k.is_uniform());
        let x: Vec<f64> = (0..n)
            .map(|i| ((i * 7919) % 1000) as f64 / 1000.0)
            .collect();
        let (mut want, mut got) = (vec![0.0; n], vec![0.0; n]);
        a.mul_vec_into(&x, &mut want);
        k.mul_vec_into(&x, &mut got);
        assert!(got.iter().zip(&want).all(|(g, w)| (g - w).abs() <= 1e-14));
    }

    #[test]
    fn non_square_is_refused() {
        let a = CsrMatrix::from_parts(1, 2, vec![0, 1], vec![1], vec![1.0]).unwrap();
        assert!(
            CompactMatrix::from_csr(&a)
                .unwrap_err()
                .contains("not square")
        );
    }
}
