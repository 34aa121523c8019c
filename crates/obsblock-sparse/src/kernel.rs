//! The parallel driver of the product `y = L x`: the graph crate's [`CompactMatrix`] kernel
//! (32-bit indices, no stored values for unweighted networks, fused elementwise updates) split
//! over row blocks on rayon's pool for large networks; and [`alongside`], two independent runs
//! at once (Arnoldi's right and left runs, two bordered solves).

use obsblock_graph::{CompactMatrix, CsrMatrix, KernelScalar};
use rayon::prelude::*;

use crate::SparseError;

/// Rows per rayon task in the parallel products (below this a product runs serially).
pub(crate) const PAR_CHUNK: usize = 1 << 14;

/// `L` in the compact layout, with parallel products.
#[derive(Debug, Clone)]
pub(crate) struct Kernel(CompactMatrix);

impl Kernel {
    pub(crate) fn new(a: &CsrMatrix) -> Result<Self, SparseError> {
        CompactMatrix::from_csr(a)
            .map(Self)
            .map_err(|reason| SparseError::InvalidPlant { reason })
    }

    /// Whether [`Kernel::to_csr`] gives `a` (the matrix it was built from) back: when it implies
    /// as many entries as `a` stores. The general layout stores `a`'s own; the uniform one
    /// implies every diagonal entry, so it holds `a` exactly when `a` stores every diagonal
    /// entry (as a Laplacian's rows do). O(1).
    pub(crate) fn holds(&self, a: &CsrMatrix) -> bool {
        self.0.nnz() == a.nnz()
    }

    /// `L` in CSR again.
    pub(crate) fn to_csr(&self) -> CsrMatrix {
        self.0.to_csr()
    }

    /// Number of rows.
    pub(crate) fn dim(&self) -> usize {
        self.0.dim()
    }

    /// Number of entries (stored or implied), as in the CSR it was built from when it
    /// [holds](Kernel::holds) it.
    pub(crate) fn nnz(&self) -> usize {
        self.0.nnz()
    }

    /// `y_r = f((L x)_r, x_r, y_r)` for every row, parallel over row blocks for large `n`.
    #[inline]
    pub(crate) fn update<T: KernelScalar>(
        &self,
        x: &[T],
        y: &mut [T],
        f: impl Fn(T, T, T) -> T + Sync,
    ) {
        row_blocks(y, |first, ys| self.0.update_rows(first, x, ys, &f));
    }

    /// `y = L x`.
    pub(crate) fn apply<T: KernelScalar>(&self, x: &[T], y: &mut [T]) {
        self.update(x, y, |lx, _, _| lx);
    }
}

/// `f(first, block)` over consecutive blocks of `PAR_CHUNK` rows of `y` (`first`: the block's
/// first row) on rayon's pool, or over all of `y` at once when it is shorter.
pub(crate) fn row_blocks<T: Send>(y: &mut [T], f: impl Fn(usize, &mut [T]) + Sync) {
    sum_row_blocks(y, f, |(), ()| ());
}

/// [`row_blocks`], the blocks' results added by `add` in row order (as [`sum_blocks`]).
pub(crate) fn sum_row_blocks<T: Send, S: Send>(
    y: &mut [T],
    f: impl Fn(usize, &mut [T]) -> S + Sync,
    add: impl Fn(S, S) -> S,
) -> S {
    if y.len() < PAR_CHUNK {
        return f(0, y);
    }
    let parts: Vec<S> = y
        .par_chunks_mut(PAR_CHUNK)
        .enumerate()
        .map(|(b, ys)| f(b * PAR_CHUNK, ys))
        .collect();
    in_order(parts, add).unwrap_or_else(|| f(0, &mut []))
}

/// The parts added left to right (`None` for none).
fn in_order<S>(parts: Vec<S>, add: impl Fn(S, S) -> S) -> Option<S> {
    parts.into_iter().reduce(add)
}

/// `f` over consecutive blocks of `PAR_CHUNK` rows of `0..n` on rayon's pool (or over all of
/// them at once when shorter), the blocks' results added by `add` in row order, so a run repeats
/// exactly: rayon's own `sum` and `reduce` combine along its work-splitting tree, which follows
/// the stealing, and made two runs of one 10^6-node design differ (850 and 851 CG steps). The
/// tidy test `parallel_reductions_in_order` keeps every parallel reduction in order.
pub(crate) fn sum_blocks<S: Send>(
    n: usize,
    f: impl Fn(std::ops::Range<usize>) -> S + Sync,
    add: impl Fn(S, S) -> S,
) -> S {
    if n < PAR_CHUNK {
        return f(0..n);
    }
    let parts: Vec<S> = (0..n.div_ceil(PAR_CHUNK))
        .into_par_iter()
        .map(|b| f(b * PAR_CHUNK..((b + 1) * PAR_CHUNK).min(n)))
        .collect();
    in_order(parts, add).unwrap_or_else(|| f(0..0))
}

/// `first()` on this thread (whose progress lines reach the caller's listener; a pool thread's
/// would reach nobody) and `second()` on another, at the same time. A panic in either goes on
/// in the caller.
pub(crate) fn alongside<A: Send, B: Send>(
    first: impl FnOnce() -> A,
    second: impl FnOnce() -> B + Send,
) -> (A, B) {
    std::thread::scope(|scope| {
        let second = scope.spawn(second);
        let first = first();
        let second = second
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (first, second)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_sums_visit_every_row_once_and_add_in_row_order() {
        // A non-commutative `add` (concatenation) shows the order.
        let n = 3 * PAR_CHUNK + 5;
        let firsts = sum_blocks(
            n,
            |r| vec![r.start],
            |mut a, b| {
                a.extend(b);
                a
            },
        );
        assert_eq!(firsts, vec![0, PAR_CHUNK, 2 * PAR_CHUNK, 3 * PAR_CHUNK]);
        let mut y = vec![0_u8; n];
        let seen = sum_row_blocks(
            &mut y,
            |first, block| {
                block.iter_mut().for_each(|v| *v += 1);
                vec![(first, block.len())]
            },
            |mut a, b| {
                a.extend(b);
                a
            },
        );
        assert_eq!(seen.len(), 4);
        assert!(seen.windows(2).all(|w| w[0].0 + w[0].1 == w[1].0));
        assert!(y.iter().all(|&v| v == 1));
        assert_eq!(sum_blocks(7, |r| r.len(), |a, b| a + b), 7);
    }
}
