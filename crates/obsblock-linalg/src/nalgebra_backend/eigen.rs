//! Eigendecompositions on nalgebra: general ones from its real Schur form, symmetric ones from
//! `SymmetricEigen` sorted ascending.

use nalgebra::DMatrix;
use nalgebra::linalg::{Schur, SymmetricEigen as NaSymmetricEigen};

use super::max_iterations;
use crate::schur::{Block, eigen_from_schur, standardize};
use crate::types::{check_square, sorted_symmetric};
use crate::{Eigen, EigenVectors, LinalgError, RealSchur, SymmetricEigen};

/// The standardised real Schur form `A = Q T Q^T` and its diagonal blocks. `O(n^3)`.
///
/// nalgebra's Francis iteration has no exceptional shifts and can stall (seen on closed-loop
/// matrices `L + B F` of networks with many repeated eigenvalues). On a stall the iteration is
/// retried on `H A H` for a fixed Householder reflector `H` (an exact orthogonal similarity that
/// changes the Hessenberg form the shifts cycle on), and `Q` becomes `H Q'`. Deterministic.
pub(super) fn real_schur(
    a: &DMatrix<f64>,
    operation: &'static str,
) -> Result<(RealSchur, Vec<Block>), LinalgError> {
    check_square(operation, a)?;
    let n = a.nrows();
    let iterations = max_iterations(n);
    let fail = LinalgError::NoConvergence {
        operation,
        iterations,
    };
    let mut found = Schur::try_new(a.clone(), f64::EPSILON, iterations).map(|s| s.unpack());
    for attempt in 1..=3 {
        if found.is_some() || n < 3 {
            break;
        }
        let h = reflector(n, attempt);
        found = Schur::try_new(&h * a * &h, f64::EPSILON, iterations).map(|s| {
            let (q, t) = s.unpack();
            (&h * q, t)
        });
    }
    let (mut q, mut t) = found.ok_or(fail.clone())?;
    if !(q.iter().all(|x| x.is_finite()) && t.iter().all(|x| x.is_finite())) {
        return Err(fail);
    }
    let blocks = standardize(&mut q, &mut t, operation)?;
    Ok((RealSchur { q, t }, blocks))
}

/// The Householder reflector `I - 2 u u^T` for a fixed, dense, attempt-dependent unit vector `u`.
fn reflector(n: usize, attempt: usize) -> DMatrix<f64> {
    let golden = 0.618_033_988_749_894_9_f64;
    let mut u: Vec<f64> = (0..n)
        .map(|i| ((i + 1) as f64 * golden * attempt as f64).fract() - 0.5)
        .collect();
    let norm = u.iter().map(|x| x * x).sum::<f64>().sqrt();
    for x in &mut u {
        *x /= norm;
    }
    DMatrix::from_fn(
        n,
        n,
        |i, j| if i == j { 1.0 } else { 0.0 } - 2.0 * u[i] * u[j],
    )
}

/// General eigendecomposition: Schur form, then eigenvectors by substitution. `O(n^3)`.
pub(super) fn eigen(a: &DMatrix<f64>, which: EigenVectors) -> Result<Eigen, LinalgError> {
    let (s, blocks) = real_schur(a, "eigen")?;
    Ok(eigen_from_schur(&s.q, &s.t, &blocks, which, |x, y| x * y))
}

/// Symmetric eigendecomposition (lower triangle read), values ascending. `O(n^3)`.
pub(super) fn symmetric_eigen(
    a: &DMatrix<f64>,
    vectors: bool,
) -> Result<SymmetricEigen, LinalgError> {
    let operation = "symmetric eigen";
    check_square(operation, a)?;
    let iterations = max_iterations(a.nrows());
    let fail = LinalgError::NoConvergence {
        operation,
        iterations,
    };
    let eig = NaSymmetricEigen::try_new(a.clone(), f64::EPSILON, iterations).ok_or(fail.clone())?;
    sorted_symmetric(eig.eigenvalues, vectors.then_some(eig.eigenvectors), fail)
}
