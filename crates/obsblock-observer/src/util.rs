//! Small numerical helpers shared by the placement and observer modules: complex conversion,
//! cheap norm bounds, input checks.

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64};

use crate::PlaceError;

/// `A` as a complex matrix.
pub(crate) fn to_complex(a: &DMatrix<f64>) -> DMatrix<C64> {
    a.map(|x| C64::new(x, 0.0))
}

/// A cheap upper bound of the spectral norm: `sqrt(||A||_1 ||A||_inf) >= ||A||_2`.
///
/// Used wherever a scale is needed (margins, tolerances): it costs one pass over the entries,
/// which matters for partial placement on large networks, and is within a factor `sqrt(n)` of
/// the spectral norm.
pub(crate) fn norm_bound(a: &DMatrix<f64>) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    let col = a
        .column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let row = a
        .row_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    (col * row).sqrt()
}

/// The exact spectral norm of a matrix with few rows or few columns, from the smaller Gram matrix.
pub(crate) fn thin_norm2<B: Backend>(backend: &B, a: &DMatrix<f64>) -> Result<f64, PlaceError> {
    if a.is_empty() {
        return Ok(0.0);
    }
    if a.iter().all(|&x| x == 0.0) {
        return Ok(0.0);
    }
    let g = if a.nrows() <= a.ncols() {
        a * a.transpose()
    } else {
        a.transpose() * a
    };
    let e = backend.symmetric_eigen(&g, false)?;
    Ok(e.values.iter().copied().fold(0.0, f64::max).max(0.0).sqrt())
}

/// Reject NaN or infinite entries, naming the matrix and the (1-based) entry.
pub(crate) fn check_finite(matrix: &'static str, a: &DMatrix<f64>) -> Result<(), PlaceError> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if !a[(i, j)].is_finite() {
                return Err(PlaceError::NonFinite {
                    matrix,
                    row: i + 1,
                    col: j + 1,
                });
            }
        }
    }
    Ok(())
}

/// Check that `a` is square and non-empty and that `b` has as many rows as `a`.
pub(crate) fn check_pair(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    b_name: &'static str,
) -> Result<(), PlaceError> {
    if a.nrows() != a.ncols() {
        return Err(PlaceError::DimensionMismatch {
            what: format!(
                "A is {} x {}; the state matrix must be square",
                a.nrows(),
                a.ncols()
            ),
        });
    }
    if a.nrows() == 0 {
        return Err(PlaceError::DimensionMismatch {
            what: "A is empty (0 x 0)".into(),
        });
    }
    if b.nrows() != a.nrows() || b.ncols() == 0 {
        return Err(PlaceError::DimensionMismatch {
            what: format!(
                "{b_name} is {} x {}; it needs {} rows (one per state) and at least one column",
                b.nrows(),
                b.ncols(),
                a.nrows()
            ),
        });
    }
    check_finite("A", a)?;
    check_finite(b_name, b)
}

/// `x > tol`, or `x` is NaN: the test every acceptance check needs (a NaN error never passes).
pub(crate) fn exceeds(x: f64, tol: f64) -> bool {
    !matches!(
        x.partial_cmp(&tol),
        Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
    )
}

/// Rotate a vector that should be real (the eigenvector of a real eigenvalue) to real.
pub(crate) fn real_phase(w: nalgebra::DVector<C64>) -> nalgebra::DVector<C64> {
    let big = w
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(C64::new(1.0, 0.0));
    let phase = if big.norm() > 0.0 {
        big.conj() / big.norm()
    } else {
        C64::new(1.0, 0.0)
    };
    w.map(|z| C64::new((z * phase).re, 0.0))
}
