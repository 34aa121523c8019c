//! Eigenvectors of a standardised real Schur form by substitution on the quasi triangular factor,
//! in complex arithmetic (the scheme of LAPACK's `trevc`, written afresh).
//!
//! For the block holding `lambda`, `y` solves `(T - lambda I) y = 0` with `y` zero below the block;
//! the block's own entries come from the null vector of the 2x2 (or 1x1) block, the rows above by
//! back substitution through the 1x1 and 2x2 diagonal blocks. Pivots smaller than
//! `eps * ||T||` are perturbed to that size (so repeated eigenvalues give a finite, if nearly
//! parallel, vector), and the partial vector is rescaled whenever it grows past `1e150`, so nothing
//! overflows. Left vectors use the same solver on the flipped transpose `J T^T J`, which is upper
//! quasi triangular again. Each vector costs `O(n^2)`.

use nalgebra::DMatrix;

use super::standardize::Block;
use crate::C64;

/// Rescale the partial vector when an entry grows past this.
const BIG: f64 = 1e150;

/// `a / b` by Smith's algorithm: no squares of `b`'s parts, so tiny pivots (down to the pivot
/// floor) neither underflow to `0 / 0` nor overflow.
fn cdiv(a: C64, b: C64) -> C64 {
    if b.re.abs() >= b.im.abs() {
        let r = b.im / b.re;
        let den = b.re + b.im * r;
        C64::new((a.re + a.im * r) / den, (a.im - a.re * r) / den)
    } else {
        let r = b.re / b.im;
        let den = b.re * r + b.im;
        C64::new((a.re * r + a.im) / den, (a.im * r - a.re) / den)
    }
}

/// Solve the 2x2 complex system `m x = r` by complete pivoting, perturbing pivots below `smin`.
fn solve2(m: [[C64; 2]; 2], r: [C64; 2], smin: f64) -> [C64; 2] {
    // Largest entry as first pivot.
    let mut best = (0, 0);
    for i in 0..2 {
        for j in 0..2 {
            if m[i][j].norm() > m[best.0][best.1].norm() {
                best = (i, j);
            }
        }
    }
    let (pi, pj) = best;
    let (oi, oj) = (1 - pi, 1 - pj);
    let mut u11 = m[pi][pj];
    if u11.norm() < smin {
        // The whole block is negligible: treat it as smin * I.
        return [r[0].unscale(smin), r[1].unscale(smin)];
    }
    let l21 = cdiv(m[oi][pj], u11);
    let u12 = m[pi][oj];
    let mut u22 = m[oi][oj] - l21 * u12;
    if u22.norm() < smin {
        u22 = C64::new(smin, 0.0);
    }
    if u11.norm() < smin {
        u11 = C64::new(smin, 0.0);
    }
    let y2 = cdiv(r[oi] - l21 * r[pi], u22);
    let y1 = cdiv(r[pi] - u12 * y2, u11);
    let mut x = [C64::new(0.0, 0.0); 2];
    x[pj] = y1;
    x[oj] = y2;
    x
}

/// A null vector of the (numerically) singular 2x2 matrix `m`, from its larger row.
fn null2(m: [[C64; 2]; 2]) -> [C64; 2] {
    let r1 = m[0][0].norm_sqr() + m[0][1].norm_sqr();
    let r2 = m[1][0].norm_sqr() + m[1][1].norm_sqr();
    if r1 >= r2 {
        [m[0][1], -m[0][0]]
    } else {
        [m[1][1], -m[1][0]]
    }
}

/// The vector `y` (length n) with `(T - lambda I) y = 0`, zero below block `blocks[bi]`.
/// `lambda` must be an eigenvalue of that block; `smin` the pivot floor.
pub(crate) fn upper_eigvec(
    t: &DMatrix<f64>,
    blocks: &[Block],
    bi: usize,
    lambda: C64,
    smin: f64,
) -> Vec<C64> {
    let n = t.nrows();
    let zero = C64::new(0.0, 0.0);
    let mut y = vec![zero; n];
    let own = blocks[bi];
    let end = own.start + own.size;
    let k = own.start;
    if own.size == 1 {
        y[k] = C64::new(1.0, 0.0);
    } else {
        let m = [
            [
                C64::new(t[(k, k)], 0.0) - lambda,
                C64::new(t[(k, k + 1)], 0.0),
            ],
            [
                C64::new(t[(k + 1, k)], 0.0),
                C64::new(t[(k + 1, k + 1)], 0.0) - lambda,
            ],
        ];
        let x = null2(m);
        let scale = x[0].norm().max(x[1].norm());
        y[k] = x[0] / scale;
        y[k + 1] = x[1] / scale;
    }
    for blk in blocks[..bi].iter().rev() {
        let s = blk.start;
        let mut r = [zero; 2];
        for (d, ri) in r.iter_mut().enumerate().take(blk.size) {
            let i = s + d;
            let mut acc = zero;
            for (j, yj) in y.iter().enumerate().take(end).skip(s + blk.size) {
                acc += yj * t[(i, j)];
            }
            *ri = -acc;
        }
        let x = if blk.size == 1 {
            let mut p = C64::new(t[(s, s)], 0.0) - lambda;
            if p.norm() < smin {
                p = C64::new(smin, 0.0);
            }
            [cdiv(r[0], p), zero]
        } else {
            let m = [
                [
                    C64::new(t[(s, s)], 0.0) - lambda,
                    C64::new(t[(s, s + 1)], 0.0),
                ],
                [
                    C64::new(t[(s + 1, s)], 0.0),
                    C64::new(t[(s + 1, s + 1)], 0.0) - lambda,
                ],
            ];
            solve2(m, r, smin)
        };
        y[s..s + blk.size].copy_from_slice(&x[..blk.size]);
        let grown = x[..blk.size].iter().map(|z| z.norm()).fold(0.0, f64::max);
        if grown > BIG {
            for z in &mut y[s..end] {
                *z /= grown;
            }
        }
    }
    y
}

/// `J T^T J` (J the reversal permutation) and its blocks: upper quasi triangular when `t` is,
/// with the same eigenvalues in reversed block order.
pub(crate) fn flipped_transpose(t: &DMatrix<f64>, blocks: &[Block]) -> (DMatrix<f64>, Vec<Block>) {
    let n = t.nrows();
    let tf = DMatrix::from_fn(n, n, |i, j| t[(n - 1 - j, n - 1 - i)]);
    let bf = blocks
        .iter()
        .rev()
        .map(|b| Block {
            start: n - b.start - b.size,
            size: b.size,
        })
        .collect();
    (tf, bf)
}

/// Scale a column to unit 2-norm with its largest-modulus entry real and positive.
/// Works on any complex column; a zero column is left as is.
pub(crate) fn normalize_column(col: &mut [C64]) {
    let mut best = 0;
    let mut best_mod = -1.0;
    for (i, z) in col.iter().enumerate() {
        if z.norm() > best_mod {
            best_mod = z.norm();
            best = i;
        }
    }
    if best_mod <= 0.0 || !best_mod.is_finite() {
        return;
    }
    // Divide by the largest entry first (avoids overflow in the norm), then by the norm.
    let pivot = col[best];
    for z in col.iter_mut() {
        *z = cdiv(*z, pivot);
    }
    col[best] = C64::new(1.0, 0.0);
    let norm = col.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    for z in col.iter_mut() {
        *z /= norm;
        // No negative zeros: real vectors print and compare cleanly.
        z.re += 0.0;
        z.im += 0.0;
    }
}
