//! Choice of the closed-loop eigenvectors inside their admissible subspaces.
//!
//! KNV method 0 (Kautsky, Nichols, Van Dooren 1985): repeatedly replace each eigenvector `x_j`
//! by the unit vector of `S_j` closest to the normal `y_j` of the hyperplane spanned by the other
//! eigenvectors. Each such step maximises `|det X|` over `x_j` (unit columns), and a large
//! `|det X|` with unit columns means well-separated, well-conditioned eigenvectors.
//!
//! Implementation notes:
//! * `y_j` is the conjugated row `j` of `X^{-1}` (it is orthogonal to every other column), so a
//!   sweep keeps `X^{-1}` up to date with Sherman–Morrison rank-one updates, `O(n^2)` per
//!   column instead of a QR per column; the inverse is refactored at the start of every sweep and
//!   whenever an update would divide by a small number.
//! * Complex-conjugate poles keep conjugate eigenvectors: `x_j` is updated, `x_{j+1} = conj(x_j)`;
//!   real poles keep real eigenvectors. The closed loop is therefore real.
//! * The best `X` seen (largest `|det X|`) is returned.

use nalgebra::{DMatrix, DVector};
use obsblock_graph::Rng;
use obsblock_linalg::{Backend, C64, LinalgError};

use crate::PlaceError;

/// Below this modulus of a Sherman–Morrison denominator the inverse is refactored instead.
const SM_GUARD: f64 = 1e-6;

/// The outcome of the eigenvector selection.
#[derive(Debug, Clone)]
pub(crate) struct Eigenvectors {
    /// Unit columns, conjugate-closed.
    pub x: DMatrix<C64>,
    /// Sweeps done.
    pub iterations: usize,
    /// The last sweep improved `log |det X|` by less than the tolerance.
    pub converged: bool,
}

/// Pseudo-random starting eigenvectors `x_j = S_j c_j / |S_j c_j|` (real for real poles,
/// conjugates for pairs), deterministic: the entries of `c_j` are uniform in `[-1, 1)` from the
/// graph crate's seeded [`Rng`].
pub(crate) fn initial(subspaces: &[&DMatrix<C64>], poles: &[C64]) -> DMatrix<C64> {
    let n = poles.len();
    let mut rng = Rng::seed_from_u64(0x5EED_0B5B);
    let mut x = DMatrix::<C64>::zeros(n, n);
    let mut j = 0;
    while j < n {
        let s = subspaces[j];
        let real = poles[j].im == 0.0;
        let c = DVector::from_fn(s.ncols(), |_, _| {
            let re = rng.uniform(-1.0, 1.0);
            let im = if real { 0.0 } else { rng.uniform(-1.0, 1.0) };
            C64::new(re, im)
        });
        let mut v = s * c;
        if real {
            v.iter_mut().for_each(|z| z.im = 0.0);
        }
        let nv = v.norm();
        x.set_column(j, &(v / C64::new(nv, 0.0)));
        if !real {
            let col = x.column(j).map(|z| z.conj());
            x.set_column(j + 1, &col);
            j += 2;
        } else {
            j += 1;
        }
    }
    x
}

fn inverse<B: Backend>(backend: &B, x: &DMatrix<C64>) -> Result<(DMatrix<C64>, f64), LinalgError> {
    let lu = backend.lu_complex(x)?;
    let n = x.nrows();
    let logdet = (0..n).map(|i| lu.factors[(i, i)].norm().ln()).sum::<f64>();
    Ok((lu.solve(&DMatrix::identity(n, n))?, logdet))
}

/// Replace column `j` of `x` by `v`, updating `xinv` (Sherman–Morrison) or refactoring.
fn replace_column<B: Backend>(
    backend: &B,
    x: &mut DMatrix<C64>,
    xinv: &mut DMatrix<C64>,
    j: usize,
    v: &DVector<C64>,
) -> Result<(), LinalgError> {
    let row = xinv.row(j).into_owned();
    let denom = (&row * v)[(0, 0)];
    let u = v - x.column(j);
    x.set_column(j, v);
    if denom.norm() > SM_GUARD {
        let xu = &*xinv * &u;
        let update = (&xu * &row) / denom;
        *xinv -= update;
    } else {
        *xinv = inverse(backend, x)?.0;
    }
    Ok(())
}

/// QR sweeps allowed to escape a numerically singular start.
const QR_SWEEPS: usize = 3;

/// One KNV sweep with the normal `y_j` of the other columns from a QR factorisation of `X`
/// without column `j` (the textbook form; `O(n^4)`, used only while `X` is singular).
fn qr_sweep<B: Backend>(
    backend: &B,
    subspaces: &[&DMatrix<C64>],
    poles: &[C64],
    x: &mut DMatrix<C64>,
) -> Result<(), PlaceError> {
    let n = poles.len();
    if n < 2 {
        return Ok(());
    }
    let mut j = 0;
    while j < n {
        let real = poles[j].im == 0.0;
        let others = x.clone().remove_column(j);
        let q = backend.qr_complex(&others)?.q;
        let mut y: DVector<C64> = q.column(n - 1).into_owned();
        if real {
            // The complement of a conjugate-closed set is conjugate-closed: rotate y to real.
            y = crate::util::real_phase(y);
        }
        let s = subspaces[j];
        let mut v = s * (s.adjoint() * &y);
        if real {
            v.iter_mut().for_each(|z| z.im = 0.0);
        }
        let nv = v.norm();
        if nv > f64::EPSILON {
            v /= C64::new(nv, 0.0);
            x.set_column(j, &v);
            if !real {
                x.set_column(j + 1, &v.map(|z| z.conj()));
            }
        }
        j += if real { 1 } else { 2 };
    }
    Ok(())
}

/// KNV method 0 sweeps from `x0`.
pub(crate) fn knv0<B: Backend>(
    backend: &B,
    subspaces: &[&DMatrix<C64>],
    poles: &[C64],
    x0: DMatrix<C64>,
    max_iterations: usize,
    tolerance: f64,
) -> Result<Eigenvectors, PlaceError> {
    let n = poles.len();
    let mut x = x0;
    // A numerically singular start (many poles through few inputs): orthogonal-complement sweeps
    // by QR, which need no inverse, until X can be factored.
    let mut qr_sweeps = 0;
    let (mut xinv, mut logdet) = loop {
        match inverse(backend, &x) {
            Ok(v) => break v,
            Err(LinalgError::Singular { rcond, .. }) if qr_sweeps >= QR_SWEEPS => {
                return Err(PlaceError::IllConditioned {
                    eigenvector_condition: 1.0 / rcond.max(f64::MIN_POSITIVE),
                });
            }
            Err(LinalgError::Singular { .. }) => {
                qr_sweep(backend, subspaces, poles, &mut x)?;
                qr_sweeps += 1;
            }
            Err(e) => return Err(e.into()),
        }
    };
    let mut best = (logdet, x.clone());
    let mut iterations = 0;
    let mut converged = false;
    while iterations < max_iterations {
        iterations += 1;
        let mut j = 0;
        while j < n {
            let real = poles[j].im == 0.0;
            let s = subspaces[j];
            let mut y: DVector<C64> = xinv.row(j).transpose().map(|z| z.conj());
            if real {
                y.iter_mut().for_each(|z| z.im = 0.0);
            }
            let mut v = s * (s.adjoint() * &y);
            if real {
                v.iter_mut().for_each(|z| z.im = 0.0);
            }
            let nv = v.norm();
            // y orthogonal to S_j: the current vector is as good as any.
            if nv > f64::EPSILON * y.norm() {
                v /= C64::new(nv, 0.0);
                replace_column(backend, &mut x, &mut xinv, j, &v)?;
                if !real {
                    replace_column(backend, &mut x, &mut xinv, j + 1, &v.map(|z| z.conj()))?;
                }
            }
            j += if real { 1 } else { 2 };
        }
        let (inv, new_logdet) = inverse(backend, &x)?;
        xinv = inv;
        let gain = new_logdet - logdet;
        logdet = new_logdet;
        if logdet > best.0 {
            best = (logdet, x.clone());
        }
        if gain.abs() < tolerance {
            converged = true;
            break;
        }
    }
    Ok(Eigenvectors {
        x: best.1,
        iterations,
        converged,
    })
}
