//! `N` long vectors stored interleaved, row by row (`Lanes<N>` per row), and the row-chunked
//! parallel passes the deflated solver runs over them. The sparse product gathers a neighbour's
//! `N` entries from one cache line and reads the matrix's indices once for all `N` vectors, so
//! `N` right-hand sides in lockstep cost little more than one.

use std::ops::{Add, Mul, Range, Sub};

use rayon::prelude::*;

use crate::kernel::PAR_CHUNK;

/// One row of `N` interleaved vectors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lanes<const N: usize>(pub [f64; N]);

impl<const N: usize> Default for Lanes<N> {
    fn default() -> Self {
        Self([0.0; N])
    }
}

impl<const N: usize> Add for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        Self(std::array::from_fn(|l| self.0[l] + other.0[l]))
    }
}

impl<const N: usize> Sub for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        Self(std::array::from_fn(|l| self.0[l] - other.0[l]))
    }
}

impl<const N: usize> Mul<f64> for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: f64) -> Self {
        Self(self.0.map(|x| x * s))
    }
}

impl<const N: usize> Lanes<N> {
    /// Lane-wise product.
    #[inline(always)]
    pub(crate) fn scale(self, s: [f64; N]) -> Self {
        Self(std::array::from_fn(|l| self.0[l] * s[l]))
    }
}

/// `sum over row chunks of f(chunk)` (element-wise over the returned vectors of equal length),
/// parallel for long vectors, in row order ([`crate::kernel::sum_blocks`]).
pub(crate) fn reduce_rows(n: usize, f: impl Fn(Range<usize>) -> Vec<f64> + Sync) -> Vec<f64> {
    crate::kernel::sum_blocks(n, f, |mut a, b| {
        a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
        a
    })
}

/// Lane-wise dot products `a_l . b_l`.
pub(crate) fn lane_dots<const N: usize>(a: &[Lanes<N>], b: &[Lanes<N>]) -> [f64; N] {
    let sums = reduce_rows(a.len(), |rows| {
        let mut s = Lanes::<N>::default();
        for (&x, y) in a[rows.clone()].iter().zip(&b[rows]) {
            s = s + x.scale(y.0);
        }
        s.0.to_vec()
    });
    std::array::from_fn(|l| sums[l])
}

/// `v . a_l` for one plain vector `v` and every lane of `a`.
pub(crate) fn column_dots<const N: usize>(v: &[f64], a: &[Lanes<N>]) -> [f64; N] {
    let sums = reduce_rows(a.len(), |rows| {
        let mut s = Lanes::<N>::default();
        for (&x, &y) in v[rows.clone()].iter().zip(&a[rows]) {
            s = s + y * x;
        }
        s.0.to_vec()
    });
    std::array::from_fn(|l| sums[l])
}

/// Interleave `N` vectors of equal length.
pub(crate) fn interleave<const N: usize>(vectors: &[&[f64]]) -> Vec<Lanes<N>> {
    debug_assert_eq!(vectors.len(), N);
    let n = vectors.first().map_or(0, |v| v.len());
    (0..n)
        .map(|r| Lanes(std::array::from_fn(|l| vectors[l][r])))
        .collect()
}

/// Lane `l` as a plain vector.
pub(crate) fn lane<const N: usize>(block: &[Lanes<N>], l: usize) -> Vec<f64> {
    block.iter().map(|x| x.0[l]).collect()
}

/// `f(r, &mut y_r)` for every row `r`, parallel for long vectors.
pub(crate) fn for_rows<const N: usize>(
    y: &mut [Lanes<N>],
    f: impl Fn(usize, &mut Lanes<N>) + Sync,
) {
    crate::kernel::row_blocks(y, |first, ys| {
        ys.iter_mut().enumerate().for_each(|(i, a)| f(first + i, a));
    });
}

/// `f(r, &mut a_r, &mut b_r)` for every row `r` in one pass (parallel for long vectors); returns
/// the sum over the rows of what `f` returns.
pub(crate) fn update_pair_rows<const N: usize>(
    a: &mut [Lanes<N>],
    b: &mut [Lanes<N>],
    f: impl Fn(usize, &mut Lanes<N>, &mut Lanes<N>) -> Lanes<N> + Sync,
) -> [f64; N] {
    let chunk = |first: usize, a: &mut [Lanes<N>], b: &mut [Lanes<N>]| {
        let mut sum = Lanes::<N>::default();
        for (i, (x, y)) in a.iter_mut().zip(b.iter_mut()).enumerate() {
            sum = sum + f(first + i, x, y);
        }
        sum
    };
    if a.len() < PAR_CHUNK {
        return chunk(0, a, b).0;
    }
    a.par_chunks_mut(PAR_CHUNK)
        .zip(b.par_chunks_mut(PAR_CHUNK))
        .enumerate()
        .map(|(k, (x, y))| chunk(k * PAR_CHUNK, x, y))
        .collect::<Vec<_>>()
        .into_iter()
        .fold(Lanes::default(), |p, q| p + q)
        .0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_dots_match_plain_dots_across_chunk_boundaries() {
        let n = PAR_CHUNK * 2 + 17;
        let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
        let block = interleave::<2>(&[&a, &b]);
        let d = lane_dots(&block, &block);
        let plain = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
        assert!((d[0] - plain(&a)).abs() <= 1e-10 * plain(&a));
        assert!((d[1] - plain(&b)).abs() <= 1e-10 * plain(&b));
        assert_eq!(lane(&block, 1), b);
    }
}
