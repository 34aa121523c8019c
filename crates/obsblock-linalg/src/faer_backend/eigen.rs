//! Eigendecompositions on faer: `evd_real` for general matrices (left and right vectors from one
//! Schur form, so all three share its order) and `self_adjoint_evd` for symmetric ones.

use faer::diag::DiagMut;
use faer::dyn_stack::MemStack;
use faer::linalg::evd::{self, ComputeEigenvectors};
use nalgebra::{DMatrix, DVector};

use super::view::{buffer, no_convergence, par, view, view_mut};
use crate::schur::normalize_column;
use crate::types::{check_square, sorted_symmetric};
use crate::{C64, Eigen, EigenVectors, LinalgError, SymmetricEigen};

fn compute(yes: bool) -> ComputeEigenvectors {
    if yes {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    }
}

/// General eigendecomposition. `O(n^3)`; the vectors add the substitution and one product.
pub(super) fn eigen(a: &DMatrix<f64>, which: EigenVectors) -> Result<Eigen, LinalgError> {
    let operation = "eigen";
    check_square(operation, a)?;
    let n = a.nrows();
    let (want_left, want_right) = match which {
        EigenVectors::None => (false, false),
        EigenVectors::Right => (false, true),
        EigenVectors::Both => (true, true),
    };
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    let mut left = want_left.then(|| DMatrix::<f64>::zeros(n, n));
    let mut right = want_right.then(|| DMatrix::<f64>::zeros(n, n));
    let p = par(n);
    let req = evd::evd_scratch::<f64>(
        n,
        compute(want_left),
        compute(want_right),
        p,
        Default::default(),
    );
    let mut mem = buffer(req);
    evd::evd_real(
        view(a),
        DiagMut::from_slice_mut(&mut re),
        DiagMut::from_slice_mut(&mut im),
        left.as_mut().map(view_mut),
        right.as_mut().map(view_mut),
        p,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| no_convergence(operation))?;
    let fail = no_convergence(operation);
    let values = pair_values(&re, &im).ok_or(fail.clone())?;
    let right = right.map(|v| unpack(&v, &im, false));
    // faer's left vectors are LAPACK's `u^H A = lambda u^H`; ours are `w = conj(u)`.
    let left = left.map(|w| unpack(&w, &im, true));
    if right
        .as_ref()
        .is_some_and(|v| !probe_residual(a, &values, v))
    {
        return Err(fail);
    }
    Ok(Eigen {
        values,
        right,
        left,
    })
}

/// Eigenvalues from LAPACK-style `(re, im)`, pairs reordered to positive imaginary part first;
/// `None` if the pairing is broken (a sign of non-convergence) or a value is not finite.
fn pair_values(re: &[f64], im: &[f64]) -> Option<DVector<C64>> {
    let n = re.len();
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    while j < n {
        if !(re[j].is_finite() && im[j].is_finite()) {
            return None;
        }
        if im[j] == 0.0 {
            out.push(C64::new(re[j], 0.0));
            j += 1;
        } else {
            if j + 1 >= n || im[j + 1] != -im[j] || re[j + 1] != re[j] {
                return None;
            }
            out.push(C64::new(re[j], im[j].abs()));
            out.push(C64::new(re[j], -im[j].abs()));
            j += 2;
        }
    }
    Some(DVector::from_vec(out))
}

/// Complex unit columns from faer's packed real vectors: a pair `(j, j+1)` stores `x +- i y` in
/// columns `x`, `y` for the value `re + i im[j]`; the positive-imaginary value goes first, and
/// `conjugate` conjugates every column.
fn unpack(v: &DMatrix<f64>, im: &[f64], conjugate: bool) -> DMatrix<C64> {
    let n = v.nrows();
    let mut out = DMatrix::from_element(n, n, C64::new(0.0, 0.0));
    let mut j = 0;
    while j < n {
        if im[j] == 0.0 {
            for i in 0..n {
                out[(i, j)] = C64::new(v[(i, j)], 0.0);
            }
            j += 1;
        } else {
            let s = if conjugate {
                -im[j].signum()
            } else {
                im[j].signum()
            };
            for i in 0..n {
                out[(i, j)] = C64::new(v[(i, j)], s * v[(i, j + 1)]);
                out[(i, j + 1)] = C64::new(v[(i, j)], -s * v[(i, j + 1)]);
            }
            j += 2;
        }
    }
    for mut col in out.column_iter_mut() {
        normalize_column(col.as_mut_slice());
    }
    out
}

/// A cheap `O(n^2)` check that the right eigenvectors belong to the values: for a fixed
/// pseudo-random combination `x`, `||A V x - V (Lambda x)||` must be a rounding-error multiple of
/// `||A||_F ||x||_1`. Catches a silently unconverged QR iteration (faer does not report one).
fn probe_residual(a: &DMatrix<f64>, values: &DVector<C64>, v: &DMatrix<C64>) -> bool {
    let n = a.nrows();
    let x = DVector::from_fn(n, |i, _| {
        C64::new(1.0 + ((i * 7919) % 13) as f64 / 13.0, 0.0)
    });
    let vx = v * &x;
    let lx = DVector::from_fn(n, |i, _| values[i] * x[i]);
    let ac = a.map(|z| C64::new(z, 0.0));
    let r = (&ac * vx - v * lx).norm();
    let bound = 1e3 * n as f64 * f64::EPSILON * a.norm() * x.iter().map(|z| z.norm()).sum::<f64>();
    r <= bound.max(f64::MIN_POSITIVE)
}

/// Symmetric eigendecomposition (lower triangle read), values ascending. `O(n^3)`.
pub(super) fn symmetric_eigen(
    a: &DMatrix<f64>,
    vectors: bool,
) -> Result<SymmetricEigen, LinalgError> {
    let operation = "symmetric eigen";
    check_square(operation, a)?;
    let n = a.nrows();
    let mut s = vec![0.0; n];
    let mut u = vectors.then(|| DMatrix::<f64>::zeros(n, n));
    let p = par(n);
    let req = evd::self_adjoint_evd_scratch::<f64>(n, compute(vectors), p, Default::default());
    let mut mem = buffer(req);
    evd::self_adjoint_evd(
        view(a),
        DiagMut::from_slice_mut(&mut s),
        u.as_mut().map(view_mut),
        p,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| no_convergence(operation))?;
    sorted_symmetric(DVector::from_vec(s), u, no_convergence(operation))
}
