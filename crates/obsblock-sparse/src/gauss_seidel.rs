//! The symmetric Gauss–Seidel preconditioner of `A - lambda I`, `A = L` or `L^T`, for the bordered
//! GMRES solves of a directed `L` ([`crate::gmres::BorderedOperator`]).
//!
//! With `L - lambda I = D + E + F` (`D` diagonal, `E` and `F` strictly lower and upper in node
//! order), `M = (D + E) D^{-1} (D + F)`, applied by a forward and a backward sweep over `L`'s rows;
//! `M^T`, the preconditioner of `L^T - lambda I`, by the same rows read column-wise. So `L`'s CSR
//! serves both, and `K^T` is preconditioned by exactly the transpose of `K`'s preconditioner.
//!
//! Why: Jacobi (`D` alone) sees nothing of the localized modes of a random directed network, which
//! crowd near `lambda_p` and make its bordered systems hard. On the 10^5-node directed
//! Erdős–Rényi scenario of BENCHMARKS.md, plain GMRES(50) took 1833 and 1913 iterations for the
//! null-space solves at its third mode with Jacobi, 550 and 575 with a forward sweep alone, 294
//! and 318 with this `M` (a SciPy prototype).
//!
//! Cost per application: every entry of `L` read once (the lower part forward, the upper part
//! backward) with a random read of `x` each, on one core: sweeps are sequential. In the
//! 10^6-node directed design's GMRES phase they took 30% of the samples, the orthogonalisation
//! about half. They wait on the random reads, not on the entries: a copy of the triangles with
//! 32-bit columns and no stored values (4 bytes per entry instead of 16) was no faster there.

use obsblock_graph::CsrMatrix;

use crate::basis::Scalar;

/// `L`'s CSR with the end of each row's strictly lower part: the structure of the sweeps, for
/// any `lambda`.
pub(crate) struct GaussSeidel<'a> {
    matrix: &'a CsrMatrix,
    /// Per row, the position in the row's entries of its first entry on or above the diagonal.
    lower_end: Vec<usize>,
}

impl<'a> GaussSeidel<'a> {
    pub(crate) fn new(matrix: &'a CsrMatrix) -> Self {
        let (offsets, cols) = (matrix.row_offsets(), matrix.col_indices());
        let lower_end = (0..matrix.nrows())
            .map(|r| {
                let row = &cols[offsets[r]..offsets[r + 1]];
                offsets[r] + row.partition_point(|&c| c < r)
            })
            .collect();
        Self { matrix, lower_end }
    }

    /// `x = M^{-1} x` (`transpose`: `M^{-T} x`), with `M`'s diagonal `d` and its inverse.
    pub(crate) fn apply<T: Scalar>(
        &self,
        (d, inverse): (&[T], &[T]),
        x: &mut [T],
        transpose: bool,
    ) {
        let (offsets, cols, values) = (
            self.matrix.row_offsets(),
            self.matrix.col_indices(),
            self.matrix.values(),
        );
        let n = self.lower_end.len();
        // The strictly lower entries of row `r`.
        let lower = |r: usize| offsets[r]..self.lower_end[r];
        // The strictly upper entries of row `r` (its diagonal, when stored, is skipped).
        let upper = |r: usize| {
            let start = self.lower_end[r];
            let start = start + usize::from(start < offsets[r + 1] && cols[start] == r);
            start..offsets[r + 1]
        };
        if !transpose {
            // (D + E) y = x, forward; then (D + F) z = D y, backward.
            for r in 0..n {
                let mut s = x[r];
                for k in lower(r) {
                    s -= x[cols[k]] * values[k];
                }
                x[r] = s * inverse[r];
            }
            for r in (0..n).rev() {
                let mut s = x[r] * d[r];
                for k in upper(r) {
                    s -= x[cols[k]] * values[k];
                }
                x[r] = s * inverse[r];
            }
        } else {
            // (D + F)^T y = x, forward by columns, keeping u = D y; then (D + E)^T z = u,
            // backward by columns.
            for r in 0..n {
                let y = x[r] * inverse[r];
                for k in upper(r) {
                    x[cols[k]] -= y * values[k];
                }
            }
            for r in (0..n).rev() {
                let z = x[r] * inverse[r];
                x[r] = z;
                for k in lower(r) {
                    x[cols[k]] -= z * values[k];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;
    use obsblock_graph::Rng;
    use obsblock_graph::generate::erdos_renyi;
    use obsblock_linalg::C64;

    use super::*;
    use crate::gmres::{BorderedOperator, GmresParams, solve};
    use crate::plant::diagonal;

    /// `M = (D + E) D^{-1} (D + F)` of `L - lambda I`, densely.
    fn dense_m(l: &DMatrix<f64>, lambda: C64) -> DMatrix<C64> {
        let n = l.nrows();
        let a = l.map(|x| C64::new(x, 0.0)) - DMatrix::identity(n, n) * lambda;
        let lower = DMatrix::from_fn(n, n, |i, j| if j <= i { a[(i, j)] } else { 0.0.into() });
        let upper = DMatrix::from_fn(n, n, |i, j| if j >= i { a[(i, j)] } else { 0.0.into() });
        let inverse_d = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                C64::new(1.0, 0.0) / a[(i, i)]
            } else {
                0.0.into()
            }
        });
        lower * inverse_d * upper
    }

    #[test]
    fn the_sweeps_invert_m_and_its_transpose() {
        let net = erdos_renyi(&mut Rng::seed_from_u64(2), 60, 240, true, true).unwrap();
        let unit = net.laplacian_csr();
        let weighted = CsrMatrix::from_parts(
            60,
            60,
            unit.row_offsets().to_vec(),
            unit.col_indices().to_vec(),
            unit.values().iter().map(|v| v * 1.7).collect(),
        )
        .unwrap();
        let mut rng = Rng::seed_from_u64(9);
        for (l, lambda) in [
            (&unit, C64::new(0.7, 0.0)),
            (&unit, C64::new(1.3, 0.4)),
            (&weighted, C64::new(1.1, -0.2)),
        ] {
            let sweeps = GaussSeidel::new(l);
            let m = dense_m(&l.to_dense(), lambda);
            let d: Vec<C64> = diagonal(l)
                .iter()
                .map(|&x| C64::new(x, 0.0) - lambda)
                .collect();
            let inverse: Vec<C64> = d.iter().map(|z| C64::new(1.0, 0.0) / z).collect();
            for transpose in [false, true] {
                let x: Vec<C64> = (0..60)
                    .map(|_| C64::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)))
                    .collect();
                let mut y = x.clone();
                sweeps.apply((&d, &inverse), &mut y, transpose);
                let y = nalgebra::DVector::from_vec(y);
                let back = if transpose { m.transpose() * y } else { &m * y };
                let error = (back - nalgebra::DVector::from_vec(x.clone())).norm();
                assert!(
                    error < 1e-12,
                    "lambda {lambda}, transpose {transpose}: {error:e}"
                );
            }
        }
    }

    #[test]
    fn gauss_seidel_takes_fewer_iterations_than_jacobi_on_a_directed_network() {
        let n = 2000;
        let net = erdos_renyi(&mut Rng::seed_from_u64(4), n, 6 * n, true, true).unwrap();
        let l = net.laplacian_csr();
        let sweeps = GaussSeidel::new(&l);
        let d = diagonal(&l);
        let border = vec![1.0 / (n as f64).sqrt(); n];
        let lt = l.transpose();
        let mut b = vec![0.0; n + 1];
        for r in [3, 700, 1500] {
            b[r] = 1.0;
        }
        let mut taken = Vec::new();
        for transpose in [false, true] {
            let a = if transpose { &lt } else { &l };
            let product = |x: &[f64], y: &mut [f64]| a.mul_vec_into(x, y);
            for sweeps in [None, Some((&sweeps, transpose))] {
                let op =
                    BorderedOperator::new(&product, (&d, sweeps), 0.9, (&border, &border), 12.0);
                let mut x = vec![0.0; n + 1];
                let params = GmresParams::default();
                let k = solve(&op, &b, &mut x, 12.0, 0.0, &params, "a test solve").unwrap();
                taken.push(k);
            }
        }
        eprintln!("Jacobi, Gauss-Seidel (K, K^T): {taken:?}");
        assert!(
            2 * taken[1] < taken[0] && 2 * taken[3] < taken[2],
            "{taken:?}"
        );
    }
}
