//! Backend-independent eigen-analysis of a real Schur form `A = Q T Q^T`: standardising the 2x2
//! blocks, reading eigenvalues off them, and right and left eigenvectors by substitution on `T`.
//!
//! Both backends end here for what their library lacks (nalgebra: all eigenvectors; faer: left
//! eigenvectors), so values, right and left columns share one order by construction.

mod standardize;
mod vectors;

#[cfg(test)]
mod tests;

use nalgebra::DMatrix;

pub(crate) use standardize::{Block, eigenvalues, standardize};
pub(crate) use vectors::normalize_column;
use vectors::{flipped_transpose, upper_eigvec};

use crate::{C64, Eigen, EigenVectors};

/// A product of two real matrices, supplied by the backend (nalgebra or faer matmul).
pub(crate) type MatMul = fn(&DMatrix<f64>, &DMatrix<f64>) -> DMatrix<f64>;

/// The pivot floor of the substitutions: `eps * ||T||_F` (at least a tiny normal number).
fn pivot_floor(t: &DMatrix<f64>) -> f64 {
    (f64::EPSILON * t.norm()).max(f64::MIN_POSITIVE / f64::EPSILON)
}

/// `Q Y` for real `Q` and complex `Y`, as two real products; then unit-norm columns.
fn back_transform(
    q: &DMatrix<f64>,
    y: &DMatrix<C64>,
    real: &[bool],
    matmul: MatMul,
) -> DMatrix<C64> {
    let re = matmul(q, &y.map(|z| z.re));
    let im = matmul(q, &y.map(|z| z.im));
    let mut v = DMatrix::from_fn(re.nrows(), re.ncols(), |i, j| {
        C64::new(re[(i, j)], if real[j] { 0.0 } else { im[(i, j)] })
    });
    for mut col in v.column_iter_mut() {
        normalize_column(col.as_mut_slice());
    }
    v
}

/// Solutions of `T y = lambda y` (or, with `left`, `T^T y = lambda y`) for every eigenvalue, as
/// columns in the order of `values`; conjugate pairs get conjugate columns.
fn schur_vectors(t: &DMatrix<f64>, blocks: &[Block], values: &[C64], left: bool) -> DMatrix<C64> {
    let n = t.nrows();
    let smin = pivot_floor(t);
    let flipped = left.then(|| flipped_transpose(t, blocks));
    let mut y = DMatrix::from_element(n, n, C64::new(0.0, 0.0));
    let mut e = 0;
    for (bi, blk) in blocks.iter().enumerate() {
        let col = match &flipped {
            None => upper_eigvec(t, blocks, bi, values[e], smin),
            Some((tf, bf)) => {
                let mut z = upper_eigvec(tf, bf, blocks.len() - 1 - bi, values[e], smin);
                z.reverse();
                z
            }
        };
        for (i, z) in col.iter().enumerate() {
            y[(i, e)] = *z;
            if blk.size == 2 {
                y[(i, e + 1)] = z.conj();
            }
        }
        e += blk.size;
    }
    y
}

/// The eigendecomposition of `A = Q T Q^T` from a standardised Schur form with blocks `blocks`.
///
/// Values follow the blocks (pairs: positive imaginary part first); right vectors are `Q y` with
/// `(T - lambda I) y = 0`, left vectors `Q z` with `T^T z = lambda z`, so `w^T A = lambda w^T`.
/// Real eigenvalues get real columns. `O(n^3)` for the vectors (substitution plus `Q Y`).
pub(crate) fn eigen_from_schur(
    q: &DMatrix<f64>,
    t: &DMatrix<f64>,
    blocks: &[Block],
    which: EigenVectors,
    matmul: MatMul,
) -> Eigen {
    let values = eigenvalues(t, blocks);
    let real: Vec<bool> = values.iter().map(|z| z.im == 0.0).collect();
    let right = matches!(which, EigenVectors::Right | EigenVectors::Both)
        .then(|| back_transform(q, &schur_vectors(t, blocks, &values, false), &real, matmul));
    let left = matches!(which, EigenVectors::Both)
        .then(|| back_transform(q, &schur_vectors(t, blocks, &values, true), &real, matmul));
    Eigen {
        values: nalgebra::DVector::from_vec(values),
        right,
        left,
    }
}
