//! One-sided Jacobi polishing of a square SVD (Hestenes): rotate the columns of `W = A V` in pairs
//! until every pair is orthogonal to working precision; then `sigma_k = ||w_k||` and
//! `u_k = w_k / sigma_k`. Started from nalgebra's bidiagonal SVD it converges in one or two sweeps;
//! from any unitary start it still converges (quadratically once near). Used because nalgebra's
//! SVD alone can be inaccurate (seen: a 2 x 2 triangular matrix with relative residual 1e-2).
//! `O(n^3)` per sweep.

use nalgebra::{ComplexField, DMatrix, DVector};

use crate::householder::qr_full;

/// Sweeps before giving up (convergence is usually reached in a handful).
const MAX_SWEEPS: usize = 60;

/// Polish `(A, V)`: returns `(U, s, V)` with `A V = U diag(s)` to rounding, `U` and `V` unitary,
/// or `None` when the sweeps did not converge.
pub(super) fn polish<T: ComplexField<RealField = f64> + Copy>(
    a: &DMatrix<T>,
    v: DMatrix<T>,
) -> Option<(DMatrix<T>, DVector<f64>, DMatrix<T>)> {
    let n = a.ncols();
    let mut w = a * &v;
    let mut v = v;
    let tol = (n as f64).max(1.0) * f64::EPSILON;
    // A column this small is rounding noise of the others: A v_j is zero to working precision, and
    // rotating it against the others would never make the pair orthogonal in relative terms.
    let negligible = (f64::EPSILON * w.norm()).powi(2);
    let mut converged = false;
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for i in 0..n {
            for j in i + 1..n {
                let a_ii = w.column(i).norm_squared();
                let a_jj = w.column(j).norm_squared();
                let c = w.column(i).dotc(&w.column(j));
                let c_abs = c.modulus();
                if c_abs == 0.0
                    || c_abs <= tol * (a_ii * a_jj).sqrt()
                    || a_ii.min(a_jj) <= negligible
                {
                    continue;
                }
                rotated = true;
                let phase = c.unscale(c_abs);
                let zeta = (a_jj - a_ii) / (2.0 * c_abs);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let cs = 1.0 / (1.0 + t * t).sqrt();
                let sn = cs * t;
                rotate(&mut w, i, j, cs, sn, phase);
                rotate(&mut v, i, j, cs, sn, phase);
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    let s = DVector::from_fn(n, |k, _| w.column(k).norm());
    let s_max = s.iter().copied().fold(0.0, f64::max);
    let threshold = tol * s_max;
    // Columns of reliable direction; the rest of U is their orthonormal complement.
    let good: Vec<usize> = (0..n).filter(|&k| s[k] > threshold).collect();
    let mut u = DMatrix::<T>::zeros(n, n);
    for &k in &good {
        let col = w.column(k).unscale(s[k]);
        u.set_column(k, &col);
    }
    if good.len() < n {
        let basis = DMatrix::from_fn(n, good.len(), |r, c| u[(r, good[c])]);
        let q = if good.is_empty() {
            DMatrix::identity(n, n)
        } else {
            qr_full(&basis).q
        };
        let bad = (0..n).filter(|k| !good.contains(k));
        for (extra, k) in bad.enumerate() {
            u.set_column(k, &q.column(good.len() + extra));
        }
    }
    Some((u, s, v))
}

/// `x_i <- cs x_i - sn conj(phase) x_j`, `x_j <- sn phase x_i + cs x_j` ... applied so that the
/// new pair of columns of `W` is orthogonal (see the module docs for the derivation).
fn rotate<T: ComplexField<RealField = f64> + Copy>(
    x: &mut DMatrix<T>,
    i: usize,
    j: usize,
    cs: f64,
    sn: f64,
    phase: T,
) {
    // With x_j' = x_j * conj(phase) the pair has a real inner product |c|; rotate by (cs, sn).
    let conj_phase = phase.conjugate();
    for r in 0..x.nrows() {
        let xi = x[(r, i)];
        let xj = x[(r, j)] * conj_phase;
        x[(r, i)] = xi.scale(cs) - xj.scale(sn);
        x[(r, j)] = (xi.scale(sn) + xj.scale(cs)) * phase;
    }
}
