//! Sparse LU factorizations (faer, column approximate minimum degree ordering, partial pivoting)
//! of `L - sigma I` and of the bordered matrix `[[L - lambda I, conj(w)], [v^H, 0]]`.
//!
//! Why these and not Cholesky/LDL^T: `L - sigma I` is indefinite for `sigma` inside the spectrum
//! and unsymmetric for directed networks. Why the bordered matrix is factored as it stands rather
//! than through Sherman–Morrison–Woodbury around `L - sigma I`: the border is one dense row and
//! one dense column, which the ordering places last, so the factors gain only `O(n)` entries;
//! and the bordered matrix is nonsingular exactly when `lambda` is simple, whereas the Woodbury
//! route would need the singular `L - lambda I` itself or a shift that spoils the accuracy.
//!
//! Fill-in is the limit: a network without small vertex separators (random long-range links, as
//! in a Watts–Strogatz network) fills the factors almost densely (a 10^4-node Watts–Strogatz
//! Laplacian of mean degree 6 gives about 1.1e7 factor entries from 7e4). The design therefore
//! takes this path only up to [`crate::LU_NODE_LIMIT`] nodes, and only when [`LuCost`], a
//! symbolic estimate costing milliseconds, stays within [`crate::SparseParams::lu_flop_limit`]:
//! a directed random network of 2 * 10^4 nodes would otherwise factor for many minutes in 6 GB
//! where a 10^6-node grid factors in seconds.

use faer::Side;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::cholesky::{
    SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::traits::ComplexField;
use faer::{MatMut, c64};

use crate::{SparseError, SparsePlant};

/// A sparse LU factorization of a square matrix.
pub(crate) struct SparseLu<T: ComplexField> {
    n: usize,
    lu: faer::sparse::linalg::solvers::Lu<usize, T>,
}

impl<T: ComplexField + Copy> SparseLu<T> {
    /// Factor the matrix given by its entries (duplicates are summed).
    pub(crate) fn new(n: usize, entries: &[Triplet<usize, usize, T>]) -> Result<Self, SparseError> {
        let fail = |what: String| SparseError::Factorization { reason: what };
        let a = SparseColMat::<usize, T>::try_new_from_triplets(n, n, entries)
            .map_err(|e| fail(format!("cannot assemble the matrix: {}", faer_reason(&e))))?;
        let lu = a.sp_lu().map_err(|e| {
            fail(format!(
                "sparse LU of an order-{n} matrix failed: {}",
                faer_reason(&e)
            ))
        })?;
        Ok(Self { n, lu })
    }

    /// Solve `A X = B` in place (`b` column-major, n x cols); `transpose` solves `A^T X = B`.
    pub(crate) fn solve_in_place(
        &self,
        b: &mut [T],
        cols: usize,
        transpose: bool,
    ) -> Result<(), SparseError> {
        let view = MatMut::from_column_major_slice_mut(b, self.n, cols);
        if transpose {
            self.lu.solve_transpose_in_place(view);
        } else {
            self.lu.solve_in_place(view);
        }
        Ok(())
    }
}

/// What the LU factorizations of `L - sigma I` (and of the bordered matrix) would cost,
/// estimated before any numeric work.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuCost {
    /// Entries of the `L` and `U` factors together.
    pub entries: f64,
    /// Floating-point operations of one real factorization.
    pub flops: f64,
}

impl LuCost {
    /// The estimate: from the Cholesky factor of the symmetrised pattern `|L| + |L^T|` under an
    /// approximate minimum degree ordering (faer's symbolic analysis, `O(nnz)` time and memory),
    /// doubled for `L` and `U`. Exact in structure for an undirected network; for a directed one,
    /// column ordering and pivoting move the true cost by small factors either way.
    ///
    /// # Errors
    /// [`SparseError::Factorization`] when the symbolic analysis fails.
    pub fn estimate(plant: &SparsePlant) -> Result<Self, SparseError> {
        let l = plant.laplacian();
        let n = plant.node_count();
        let mut pattern = Vec::with_capacity(l.nnz() + n);
        for r in 0..n {
            pattern.push(Triplet::new(r, r, 1.0));
            for &c in l.row(r).0 {
                if c != r {
                    pattern.push(Triplet::new(r.max(c), r.min(c), 1.0));
                }
            }
        }
        let fail = |what: String| SparseError::Factorization { reason: what };
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &pattern)
            .map_err(|e| fail(format!("cannot assemble the pattern: {}", faer_reason(&e))))?;
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| {
            fail(format!(
                "symbolic analysis of an order-{n} matrix failed: {}",
                faer_reason(&e)
            ))
        })?;
        // Cholesky flops: a column with c entries below the diagonal costs about c^2; a
        // supernode of w columns and h rows below its diagonal block w^3/3 + w^2 h + w h^2.
        let cholesky_flops: f64 = match symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => s
                .col_ptr()
                .windows(2)
                .map(|w| ((w[1] - w[0]) as f64).powi(2))
                .sum(),
            SymbolicCholeskyRaw::Supernodal(s) => (0..s.n_supernodes())
                .map(|k| {
                    let w = (s.supernode_end()[k] - s.supernode_begin()[k]) as f64;
                    let h = s.supernode(k).pattern().len() as f64;
                    w * w * w / 3.0 + w * w * h + w * h * h
                })
                .sum(),
        };
        Ok(Self {
            entries: 2.0 * symbolic.len_val() as f64,
            flops: 2.0 * cholesky_flops,
        })
    }
}

/// The entries of `L - sigma I` (real shift).
pub(crate) fn shifted_entries(plant: &SparsePlant, sigma: f64) -> Vec<Triplet<usize, usize, f64>> {
    let l = plant.laplacian();
    let n = plant.node_count();
    let mut out = Vec::with_capacity(l.nnz() + n);
    for r in 0..n {
        let (cols, vals) = l.row(r);
        for (&c, &v) in cols.iter().zip(vals) {
            out.push(Triplet::new(r, c, v));
        }
        out.push(Triplet::new(r, r, -sigma));
    }
    out
}

/// The entries of `[[L - lambda I, conj(w)], [v^H, 0]]` (order n + 1), complex.
pub(crate) fn bordered_entries_complex(
    plant: &SparsePlant,
    lambda: c64,
    v: &[c64],
    w: &[c64],
) -> Vec<Triplet<usize, usize, c64>> {
    let l = plant.laplacian();
    let n = plant.node_count();
    let mut out = Vec::with_capacity(l.nnz() + 3 * n);
    for r in 0..n {
        let (cols, vals) = l.row(r);
        for (&c, &x) in cols.iter().zip(vals) {
            out.push(Triplet::new(r, c, c64::new(x, 0.0)));
        }
        out.push(Triplet::new(r, r, -lambda));
        if w[r] != c64::new(0.0, 0.0) {
            out.push(Triplet::new(r, n, w[r].conj()));
        }
        if v[r] != c64::new(0.0, 0.0) {
            out.push(Triplet::new(n, r, v[r].conj()));
        }
    }
    out
}

/// The entries of `[[L - lambda I, w], [v^T, 0]]` (order n + 1), real.
pub(crate) fn bordered_entries_real(
    plant: &SparsePlant,
    lambda: f64,
    v: &[f64],
    w: &[f64],
) -> Vec<Triplet<usize, usize, f64>> {
    let l = plant.laplacian();
    let n = plant.node_count();
    let mut out = Vec::with_capacity(l.nnz() + 3 * n);
    for r in 0..n {
        let (cols, vals) = l.row(r);
        for (&c, &x) in cols.iter().zip(vals) {
            out.push(Triplet::new(r, c, x));
        }
        out.push(Triplet::new(r, r, -lambda));
        if w[r] != 0.0 {
            out.push(Triplet::new(r, n, w[r]));
        }
        if v[r] != 0.0 {
            out.push(Triplet::new(n, r, v[r]));
        }
    }
    out
}

/// faer's sparse errors in words (they have no `Display`; their variant names say what failed).
fn faer_reason(e: &dyn std::fmt::Debug) -> &'static str {
    let name = format!("{e:?}");
    if name.contains("OutOfMemory") {
        "out of memory"
    } else if name.contains("IndexOverflow") {
        "the matrix is too large for the solver's indices"
    } else if name.contains("Singular") {
        "the matrix is structurally singular"
    } else if name.contains("OutOfBounds") {
        "an entry lies outside the matrix"
    } else {
        "the solver reported an internal error"
    }
}
