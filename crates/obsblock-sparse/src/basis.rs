//! A block of long orthonormal vectors stored column-major (`n x len`), with the two dense
//! operations Krylov methods spend their non-matvec time on: classical Gram–Schmidt against
//! the block (a second pass only when the first cancelled much of the norm), and
//! recombination `V S`, in real arithmetic (the eigensolvers, GMRES at a real `lambda`) or
//! complex (GMRES at a complex one). The products with many columns run through faer's
//! parallel matrix products; `w -= V h` and `V s` with one column through an own kernel over
//! row blocks ([`Basis::accumulate`]'s note says why).

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use obsblock_graph::KernelScalar;

/// The scalars of the Krylov solvers: `f64`, or `C64` where a shift is complex.
pub(crate) trait Scalar:
    faer::traits::ComplexField + nalgebra::ComplexField<RealField = f64> + KernelScalar
{
}

impl<T> Scalar for T where
    T: faer::traits::ComplexField + nalgebra::ComplexField<RealField = f64> + KernelScalar
{
}

/// Euclidean norm, parallel for long vectors ([`crate::kernel::sum_blocks`]).
pub(crate) fn norm_of<T: Scalar>(a: &[T]) -> f64 {
    let squares = |r: std::ops::Range<usize>| a[r].iter().map(|z| z.modulus_squared()).sum::<f64>();
    crate::kernel::sum_blocks(a.len(), squares, |x, y| x + y).sqrt()
}

/// Orthonormal columns `v_0..v_{len-1}` of length `n`.
#[derive(Debug, Clone)]
pub(crate) struct Basis<T = f64> {
    n: usize,
    data: Vec<T>,
}

fn par(n: usize) -> Par {
    if n >= 1 << 15 {
        Par::rayon(0)
    } else {
        Par::Seq
    }
}

impl<T: Scalar> Basis<T> {
    /// An empty basis for vectors of length `n` with room for `capacity` columns, allocated
    /// up front (an error naming `what` and the size when the system refuses it).
    pub(crate) fn with_capacity(
        n: usize,
        capacity: usize,
        what: &str,
    ) -> Result<Self, crate::SparseError> {
        Ok(Self {
            n,
            data: reserve(n, capacity, what)?,
        })
    }

    /// Number of columns.
    pub(crate) fn len(&self) -> usize {
        self.data.len() / self.n.max(1)
    }

    /// Remove every column, keeping the allocation.
    pub(crate) fn clear(&mut self) {
        self.data.clear();
    }

    /// Column `j`.
    pub(crate) fn column(&self, j: usize) -> &[T] {
        &self.data[j * self.n..(j + 1) * self.n]
    }

    /// Append a column (assumed normalised and orthogonal to the others); parallel for long
    /// columns, because the first write to a fresh column is where its pages fault in (at 10^7
    /// nodes 20 000 faults per column, a fifth of a design's faults when taken serially).
    pub(crate) fn push(&mut self, v: &[T]) {
        if v.len() >= crate::kernel::PAR_CHUNK {
            use rayon::prelude::*;
            self.data.par_extend(v.par_iter().copied());
        } else {
            self.data.extend_from_slice(v);
        }
    }

    fn view(&self) -> MatRef<'_, T> {
        MatRef::from_column_major_slice(&self.data, self.n, self.len())
    }

    /// Orthogonalise `w` against the basis; returns the accumulated coefficients `V^H w` and
    /// the norm of what is left.
    ///
    /// A Lanczos product is mostly along the newest two columns (the three-term recurrence; all
    /// kept columns only on the first step after a restart), so they are removed first; one
    /// classical Gram–Schmidt pass against the whole basis then works on the small remainder,
    /// and a second runs only when that pass cancelled more than `1 - 1/sqrt(2)` of the norm
    /// (the Daniel–Gragg–Kaufman–Stewart criterion: otherwise one pass is orthogonal to working
    /// precision). Each full pass reads the basis twice, so this halves the traffic of
    /// unconditional CGS2 on most steps.
    pub(crate) fn orthogonalize(&self, w: &mut [T]) -> (Vec<T>, f64) {
        let k = self.len();
        let mut total = vec![T::zero(); k];
        if k > 2 {
            self.gram_schmidt_pass(k - 2, w, &mut total);
        }
        let mut before = norm_of(w);
        let mut after = before;
        for _pass in 0..2 {
            self.gram_schmidt_pass(0, w, &mut total);
            after = norm_of(w);
            if after >= std::f64::consts::FRAC_1_SQRT_2 * before {
                break;
            }
            before = after;
        }
        (total, after)
    }

    /// One classical Gram–Schmidt pass against columns `first..`: `w -= V h` with `h = V^H w`,
    /// `h` added to `total`.
    fn gram_schmidt_pass(&self, first: usize, w: &mut [T], total: &mut [T]) {
        let k = self.len() - first;
        if k == 0 {
            return;
        }
        let p = par(self.n);
        let v = self.view().subcols(first, k);
        let mut h = vec![T::zero(); k];
        matmul(
            MatMut::from_column_major_slice_mut(&mut h, k, 1),
            Accum::Replace,
            v.adjoint(),
            MatRef::from_column_major_slice(w, self.n, 1),
            T::one(),
            p,
        );
        self.accumulate(first, &h, -T::one(), w);
        for (t, &x) in total[first..].iter_mut().zip(&h) {
            *t += x;
        }
    }

    /// `out += sign * V_{first..first+c} c` for the coefficients `c`, parallel over blocks of
    /// rows: each block of `out` stays in cache while the columns stream past, so the basis is
    /// read once and `out` read and written once. (faer's parallel column-major product gives
    /// each thread a copy of the whole `out` and sums them: two fresh vectors per call, whose
    /// page faults and zeroing took 10% of a 10^7-node Lanczos run.)
    fn accumulate(&self, first: usize, c: &[T], sign: T, out: &mut [T]) {
        let n = self.n;
        let scaled: Vec<T> = c.iter().map(|&x| x * sign).collect();
        crate::kernel::row_blocks(out, |start, block| {
            for (j, &a) in scaled.iter().enumerate() {
                let column = &self.data[(first + j) * n + start..][..block.len()];
                for (y, &v) in block.iter_mut().zip(column) {
                    *y += v * a;
                }
            }
        });
    }

    /// `V_k S` for `S` (k x cols, column-major, `k = s.len() / cols <= len`): the new basis of
    /// recombined columns, from the first `k` columns.
    pub(crate) fn combine(&self, s: &[T], cols: usize, capacity: usize) -> Basis<T> {
        let mut data = Vec::with_capacity(self.n * capacity.max(cols));
        self.combine_into(s, cols, &mut data);
        Basis { n: self.n, data }
    }

    /// `V_k S` into `out` (resized to `n x cols`), reusing its allocation: at a million nodes a
    /// fresh basis per restart costs more in page faults than the products it serves.
    pub(crate) fn combine_into(&self, s: &[T], cols: usize, out: &mut Vec<T>) {
        let k = s.len() / cols.max(1);
        out.clear();
        out.resize(self.n * cols, T::zero());
        if cols == 1 {
            self.accumulate(0, s, T::one(), out);
            return;
        }
        matmul(
            MatMut::from_column_major_slice_mut(out, self.n, cols),
            Accum::Replace,
            self.view().subcols(0, k),
            MatRef::from_column_major_slice(s, k, cols),
            T::one(),
            par(self.n),
        );
    }

    /// Replace the basis by its `cols` columns `V_k S` (see [`Basis::combine`]), in place: block
    /// by block of [`RECOMBINE_ROWS`] rows (in parallel), the block's old rows are copied out
    /// (they fit in cache) and the new rows written over the first `cols` columns. So a restart
    /// needs no second basis (at 10^7 nodes 3 GB, and 700 000 page faults to touch it first).
    pub(crate) fn recombine(&mut self, s: &[T], cols: usize) {
        use rayon::prelude::*;
        let n = self.n;
        let k = s.len() / cols.max(1);
        assert!(
            cols <= k && k <= self.len(),
            "recombine {k} columns into {cols}"
        );
        // The first k columns split into row blocks, regrouped block by block.
        let blocks_per_column = n.div_ceil(RECOMBINE_ROWS);
        let mut blocks: Vec<Vec<&mut [T]>> = (0..blocks_per_column)
            .map(|_| Vec::with_capacity(k))
            .collect();
        for column in self.data[..n * k].chunks_mut(n) {
            for (block, rows) in blocks.iter_mut().zip(column.chunks_mut(RECOMBINE_ROWS)) {
                block.push(rows);
            }
        }
        let s = MatRef::from_column_major_slice(s, k, cols);
        let recombine_block = |block: Vec<&mut [T]>| {
            let rows = block[0].len();
            let old: Vec<T> = block.iter().flat_map(|c| c.iter().copied()).collect();
            let mut new = vec![T::zero(); rows * cols];
            matmul(
                MatMut::from_column_major_slice_mut(&mut new, rows, cols),
                Accum::Replace,
                MatRef::from_column_major_slice(&old, rows, k),
                s,
                T::one(),
                Par::Seq,
            );
            for (column, fresh) in block.into_iter().zip(new.chunks(rows)) {
                column.copy_from_slice(fresh);
            }
        };
        if n >= crate::kernel::PAR_CHUNK {
            blocks.into_par_iter().for_each(recombine_block);
        } else {
            blocks.into_iter().for_each(recombine_block);
        }
        self.data.truncate(n * cols);
    }
}

/// Rows per block of the in-place recombination ([`Basis::recombine`]): a block of a 40-column
/// basis is 320 KB, within a core's L2 cache.
const RECOMBINE_ROWS: usize = 1024;

/// An empty vector with room for `columns` vectors of `n` entries, or an error naming `what`
/// and the size: the Krylov bases are the largest arrays of a large design (gigabytes at 10^7
/// nodes), and an allocation failure must be a message, not an abort.
pub(crate) fn reserve<T>(
    n: usize,
    columns: usize,
    what: &str,
) -> Result<Vec<T>, crate::SparseError> {
    let len = n.saturating_mul(columns);
    let mut data = Vec::new();
    data.try_reserve_exact(len)
        .map_err(|_| crate::SparseError::OutOfMemory {
            what: format!("{what} ({columns} vectors of {n} entries)"),
            bytes: len as f64 * std::mem::size_of::<T>() as f64,
        })?;
    Ok(data)
}

#[cfg(test)]
mod tests {
    use super::Basis;

    #[test]
    fn recombining_in_place_equals_the_product_into_a_fresh_basis() {
        // Serial (one partial block) and parallel sizes, the last block partial in both.
        for n in [300, crate::kernel::PAR_CHUNK + 1037] {
            let (k, cols) = (7, 4);
            let mut basis = Basis::<f64>::with_capacity(n, k, "test").unwrap();
            for j in 0..k {
                let v: Vec<f64> = (0..n)
                    .map(|r| ((r * (j + 3)) as f64 * 0.37).sin())
                    .collect();
                basis.push(&v);
            }
            let s: Vec<f64> = (0..k * cols).map(|i| (i as f64 * 1.3).cos()).collect();
            let expected = basis.combine(&s, cols, cols);
            basis.recombine(&s, cols);
            assert_eq!(basis.len(), cols);
            for j in 0..cols {
                let worst = basis
                    .column(j)
                    .iter()
                    .zip(expected.column(j))
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(worst <= 1e-14, "n {n}, column {j}: {worst:e}");
            }
        }
    }

    #[test]
    fn an_allocation_beyond_any_machine_is_an_error_naming_its_size() {
        let err = super::reserve::<f64>(1 << 50, 40, "the Lanczos basis").unwrap_err();
        let message = err.to_string();
        assert!(
            message.starts_with(
                "the Lanczos basis (40 vectors of 1125899906842624 entries) needs 335544320.00 GiB"
            ),
            "{message}"
        );
        assert_eq!(
            super::reserve::<f64>(1000, 3, "x").unwrap().capacity(),
            3000
        );
    }
}
