//! Backend-independent Householder QR with the full square `Q`, for real and complex matrices,
//! and the completion of orthonormal columns to a full unitary basis.
//!
//! nalgebra's QR yields only the thin `Q` and does not guard a zero column; the full SVD and the
//! null space of a wide matrix need the orthogonal complement, so it is built here: reflectors
//! `H_k = I - 2 u u^H` (unit `u`; `H_k = I` for a zero column), `Q = H_0 H_1 ... H_{p-1}`.

use nalgebra::{ComplexField, DMatrix};

use crate::Qr;

/// `x / |x|`, or one for zero.
fn phase<T: ComplexField<RealField = f64> + Copy>(x: T) -> T {
    let m = x.modulus();
    if m == 0.0 { T::one() } else { x.unscale(m) }
}

/// Reflect `a[k.., j]` for every `j` in `cols` by `I - 2 u u^H`.
fn reflect<T: ComplexField<RealField = f64> + Copy>(
    a: &mut DMatrix<T>,
    u: &[T],
    k: usize,
    cols: std::ops::Range<usize>,
) {
    let m = a.nrows();
    let data = a.as_mut_slice();
    for j in cols {
        let col = &mut data[j * m + k..(j + 1) * m];
        let mut dot = T::zero();
        for (ui, ci) in u.iter().zip(col.iter()) {
            dot += ui.conjugate() * *ci;
        }
        let f = dot * T::from_real(2.0);
        for (ui, ci) in u.iter().zip(col.iter_mut()) {
            *ci -= *ui * f;
        }
    }
}

/// Householder QR `A = Q R` with full `m x m` `Q` and `m x n` upper trapezoidal `R`.
/// `O(m n min(m, n))` for `R` plus `O(m^2 min(m, n))` for `Q`.
pub(crate) fn qr_full<T: ComplexField<RealField = f64> + Copy>(a: &DMatrix<T>) -> Qr<T> {
    let (m, n) = a.shape();
    let mut r = a.clone();
    let p = m.min(n);
    let mut reflectors: Vec<Option<Vec<T>>> = Vec::with_capacity(p);
    for k in 0..p {
        let x: Vec<T> = r.as_slice()[k * m + k..(k + 1) * m].to_vec();
        let norm = x.iter().map(|z| z.modulus_squared()).sum::<f64>().sqrt();
        if norm == 0.0 {
            reflectors.push(None);
            continue;
        }
        let alpha = -phase(x[0]).scale(norm);
        let mut u = x;
        u[0] -= alpha;
        let unorm = u.iter().map(|z| z.modulus_squared()).sum::<f64>().sqrt();
        if unorm == 0.0 {
            reflectors.push(None);
            continue;
        }
        for z in &mut u {
            *z = z.unscale(unorm);
        }
        reflect(&mut r, &u, k, k + 1..n);
        r[(k, k)] = alpha;
        for i in k + 1..m {
            r[(i, k)] = T::zero();
        }
        reflectors.push(Some(u));
    }
    let mut q = DMatrix::<T>::identity(m, m);
    for (k, u) in reflectors.iter().enumerate().rev() {
        if let Some(u) = u {
            reflect(&mut q, u, k, k..m);
        }
    }
    Qr { q, r }
}

/// The `m x m` unitary `[C, C_perp]` extending the `m x k` orthonormal columns `c` (k <= m):
/// the first `k` columns are `c` itself, the rest an orthonormal basis of its complement, taken
/// from the full `Q` of `c`'s QR. `O(m^2 k)`.
pub(crate) fn complete_basis<T: ComplexField<RealField = f64> + Copy>(
    c: &DMatrix<T>,
) -> DMatrix<T> {
    let (m, k) = c.shape();
    if k >= m {
        return c.clone();
    }
    let q = if k == 0 {
        DMatrix::identity(m, m)
    } else {
        qr_full(c).q
    };
    let mut out = DMatrix::zeros(m, m);
    out.columns_mut(0, k).copy_from(c);
    out.columns_mut(k, m - k).copy_from(&q.columns(k, m - k));
    out
}
