//! Backend-independent Householder QR with the full square `Q`, for real and complex matrices,
//! used to reduce rectangular SVDs to a square core.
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
