//! The product `y = L x` that every Krylov method here spends its time in, in a compact form:
//! 32-bit column indices, and for networks whose edges all carry the same weight (the common
//! unweighted case) no stored off-diagonal values at all: `(L x)_r = d_r x_r + w sum_{c ~ r} x_c`.
//! That is 4 bytes per off-diagonal entry instead of 16 in the general CSR, and the product is
//! bound by memory traffic, so it is what makes a million-node design take seconds per thousand
//! products instead of tens.
//!
//! [`Kernel::update`] fuses an elementwise update into the product (`y_r = f((L x)_r, x_r, y_r)`),
//! so that a Chebyshev step or a shifted product does not stream the vectors a second time.

use obsblock_graph::CsrMatrix;
use rayon::prelude::*;

use crate::SparseError;

/// Rows per rayon task in the parallel products (below this a product runs serially).
pub(crate) const PAR_CHUNK: usize = 1 << 14;

/// How the stored entries carry their values.
#[derive(Debug, Clone)]
enum Values {
    /// One value per stored entry (diagonal included).
    General(Vec<f64>),
    /// Off-diagonal entries all equal `weight` and are not stored; the diagonal apart.
    Uniform { diagonal: Vec<f64>, weight: f64 },
}

/// A compact copy of `L` for the products.
#[derive(Debug, Clone)]
pub(crate) struct Kernel {
    offsets: Vec<usize>,
    cols: Vec<u32>,
    values: Values,
}

impl Kernel {
    /// The compact form of `a` (square); the uniform form when every off-diagonal entry has the
    /// same value.
    pub(crate) fn new(a: &CsrMatrix) -> Result<Self, SparseError> {
        let n = a.nrows();
        if u32::try_from(a.ncols()).is_err() {
            return Err(SparseError::InvalidPlant {
                reason: "at most 2^32 nodes".into(),
            });
        }
        let weight = (0..n)
            .flat_map(|r| {
                let (c, v) = a.row(r);
                c.iter()
                    .zip(v)
                    .filter(move |(c, _)| **c != r)
                    .map(|(_, v)| *v)
            })
            .next();
        let uniform = weight.is_some_and(|w| {
            (0..n).all(|r| {
                let (c, v) = a.row(r);
                c.iter().zip(v).all(|(&c, &v)| c == r || v == w)
            })
        });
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

    /// `(L x)_r`.
    #[inline]
    fn row<T>(&self, r: usize, x: &[T]) -> T
    where
        T: Copy + Default + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
    {
        let range = self.offsets[r]..self.offsets[r + 1];
        let cols = &self.cols[range.clone()];
        match &self.values {
            Values::General(v) => cols
                .iter()
                .zip(&v[range])
                .fold(T::default(), |s, (&c, &a)| s + x[c as usize] * a),
            Values::Uniform { diagonal, weight } => {
                let s = cols.iter().fold(T::default(), |s, &c| s + x[c as usize]);
                x[r] * diagonal[r] + s * *weight
            }
        }
    }

    /// `y_r = f((L x)_r, x_r, y_r)` for every row, parallel over row blocks for large `n`.
    #[inline]
    pub(crate) fn update<T, F>(&self, x: &[T], y: &mut [T], f: F)
    where
        T: Copy + Default + Send + Sync,
        T: std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
        F: Fn(T, T, T) -> T + Sync,
    {
        let block = |start: usize, ys: &mut [T]| {
            for (i, yr) in ys.iter_mut().enumerate() {
                let r = start + i;
                *yr = f(self.row(r, x), x[r], *yr);
            }
        };
        if y.len() >= PAR_CHUNK {
            y.par_chunks_mut(PAR_CHUNK)
                .enumerate()
                .for_each(|(b, ys)| block(b * PAR_CHUNK, ys));
        } else {
            block(0, y);
        }
    }

    /// `y = L x`.
    pub(crate) fn apply<T>(&self, x: &[T], y: &mut [T])
    where
        T: Copy + Default + Send + Sync,
        T: std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
    {
        self.update(x, y, |lx, _, _| lx);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use obsblock_graph::{Edge, Network};

    fn both_forms() -> (CsrMatrix, CsrMatrix) {
        let edges = |w: &[f64]| {
            [(0, 1), (1, 2), (2, 0), (2, 3)]
                .iter()
                .zip(w)
                .map(|(&(a, b), &w)| Edge::new(a, b, w))
                .collect::<Vec<_>>()
        };
        let uniform = Network::from_edges(4, false, edges(&[2.0; 4])).unwrap();
        let general = Network::from_edges(4, false, edges(&[1.0, 2.0, 0.5, 3.0])).unwrap();
        (uniform.laplacian_csr(), general.laplacian_csr())
    }

    #[test]
    fn both_forms_match_the_csr_product() {
        let x = [0.3, -1.0, 2.5, 0.7];
        for (a, uniform) in [(both_forms().0, true), (both_forms().1, false)] {
            let k = Kernel::new(&a).unwrap();
            assert_eq!(matches!(k.values, Values::Uniform { .. }), uniform);
            let mut want = [0.0; 4];
            a.mul_vec_into(&x, &mut want);
            let mut got = [0.0; 4];
            k.apply(&x, &mut got);
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() <= 1e-15 * w.abs().max(1.0),
                    "{got:?} vs {want:?}"
                );
            }
            // The fused form: y = L x - 2 x + y.
            let mut y = [1.0; 4];
            k.update(&x, &mut y, |lx, xr, yr| lx - 2.0 * xr + yr);
            for r in 0..4 {
                assert!((y[r] - (want[r] - 2.0 * x[r] + 1.0)).abs() <= 1e-14);
            }
        }
    }
}
