//! Backend-independent clean-up of a real Schur form: every 2x2 diagonal block brought to the
//! standard shape `[a b; c a]` with `b c < 0` (LAPACK's `lanv2`), blocks with real eigenvalues
//! split, and the block structure read off so eigenvalues and eigenvectors agree on one order.

use nalgebra::DMatrix;

use crate::{C64, LinalgError};

/// One diagonal block of a quasi upper triangular matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Block {
    /// Index of the block's first row and column.
    pub start: usize,
    /// 1 (a real eigenvalue) or 2 (a complex-conjugate pair).
    pub size: usize,
}

/// A plane rotation `G = [c -s; s c]` and the standardised 2x2 block `G^T M G`.
struct Lanv2 {
    c: f64,
    s: f64,
    block: [f64; 4],
}

fn sign(x: f64, y: f64) -> f64 {
    if y.is_sign_negative() {
        -x.abs()
    } else {
        x.abs()
    }
}

/// Standardise `M = [a b; c d]` (the `lanv2` recurrence): returns the rotation and `G^T M G`,
/// which is either upper triangular (real eigenvalues) or `[p q; r p]` with `q r < 0`.
fn lanv2(a: f64, b: f64, c: f64, d: f64) -> Lanv2 {
    let eps = f64::EPSILON;
    let (mut a, mut b, mut c, mut d) = (a, b, c, d);
    let (mut cs, mut sn);
    if c == 0.0 {
        cs = 1.0;
        sn = 0.0;
    } else if b == 0.0 {
        // Swap rows and columns.
        cs = 0.0;
        sn = 1.0;
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && b.signum() != c.signum() {
        cs = 1.0;
        sn = 0.0;
    } else {
        let temp = a - d;
        let mut p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
        let scale = p.abs().max(bcmax);
        let mut z = p / scale * p + bcmax / scale * bcmis;
        if z >= 4.0 * eps {
            // Real eigenvalues: make the block upper triangular.
            z = p + sign(scale.sqrt() * z.sqrt(), p);
            a = d + z;
            d -= bcmax / z * bcmis;
            let tau = c.hypot(z);
            cs = z / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            // Complex or nearly equal real eigenvalues: make the diagonal equal.
            let sigma = b + c;
            let tau = sigma.hypot(temp);
            cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            sn = -(p / (tau * cs)) * sign(1.0, sigma);
            let aa = a * cs + b * sn;
            let bb = -a * sn + b * cs;
            let cc = c * cs + d * sn;
            let dd = -c * sn + d * cs;
            a = aa * cs + cc * sn;
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            d = -bb * sn + dd * cs;
            let mid = 0.5 * (a + d);
            a = mid;
            d = mid;
            if c != 0.0 {
                if b != 0.0 {
                    if b.signum() == c.signum() {
                        // Real eigenvalues after all: reduce to upper triangular.
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        p = sign(sab * sac, c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = mid + p;
                        d = mid - p;
                        b -= c;
                        c = 0.0;
                        let cs1 = sab * tau;
                        let sn1 = sac * tau;
                        let t = cs * cs1 - sn * sn1;
                        sn = cs * sn1 + sn * cs1;
                        cs = t;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    let t = cs;
                    cs = -sn;
                    sn = t;
                }
            }
        }
    }
    Lanv2 {
        c: cs,
        s: sn,
        block: [a, b, c, d],
    }
}

/// Apply `G = [c -s; s c]` at rows/columns `k, k+1`: `T <- G^T T G`, `Q <- Q G`.
fn rotate(q: &mut DMatrix<f64>, t: &mut DMatrix<f64>, k: usize, c: f64, s: f64) {
    let n = t.nrows();
    for j in 0..n {
        let (x, y) = (t[(k, j)], t[(k + 1, j)]);
        t[(k, j)] = c * x + s * y;
        t[(k + 1, j)] = c * y - s * x;
    }
    for i in 0..n {
        let (x, y) = (t[(i, k)], t[(i, k + 1)]);
        t[(i, k)] = c * x + s * y;
        t[(i, k + 1)] = c * y - s * x;
        let (x, y) = (q[(i, k)], q[(i, k + 1)]);
        q[(i, k)] = c * x + s * y;
        q[(i, k + 1)] = c * y - s * x;
    }
}

/// Bring a converged real Schur form `A = Q T Q^T` to standard shape in place and return its blocks.
///
/// Entries below the first subdiagonal are cleared (they are rounding noise of the QR iteration),
/// every 2x2 block is standardised, and a matrix that is not quasi triangular (two consecutive
/// nonzero subdiagonal entries) is reported as [`LinalgError::NoConvergence`]. `O(n^2)`.
pub(crate) fn standardize(
    q: &mut DMatrix<f64>,
    t: &mut DMatrix<f64>,
    operation: &'static str,
) -> Result<Vec<Block>, LinalgError> {
    let n = t.nrows();
    for j in 0..n {
        for i in j + 2..n {
            t[(i, j)] = 0.0;
        }
    }
    let mut blocks = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        if k + 1 == n || t[(k + 1, k)] == 0.0 {
            blocks.push(Block { start: k, size: 1 });
            k += 1;
            continue;
        }
        if k + 2 < n && t[(k + 2, k + 1)] != 0.0 {
            return Err(LinalgError::NoConvergence {
                operation,
                iterations: 0,
            });
        }
        let r = lanv2(t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
        rotate(q, t, k, r.c, r.s);
        t[(k, k)] = r.block[0];
        t[(k, k + 1)] = r.block[1];
        t[(k + 1, k)] = r.block[2];
        t[(k + 1, k + 1)] = r.block[3];
        if r.block[2] == 0.0 {
            blocks.push(Block { start: k, size: 1 });
            blocks.push(Block {
                start: k + 1,
                size: 1,
            });
        } else {
            blocks.push(Block { start: k, size: 2 });
        }
        k += 2;
    }
    Ok(blocks)
}

/// The eigenvalues of a standardised `t`, block by block; a pair `[a b; c a]` gives
/// `a + i sqrt(|b| |c|)` first, then its conjugate.
pub(crate) fn eigenvalues(t: &DMatrix<f64>, blocks: &[Block]) -> Vec<C64> {
    let mut out = Vec::with_capacity(t.nrows());
    for b in blocks {
        let k = b.start;
        if b.size == 1 {
            out.push(C64::new(t[(k, k)], 0.0));
        } else {
            let re = 0.5 * (t[(k, k)] + t[(k + 1, k + 1)]);
            let im = t[(k, k + 1)].abs().sqrt() * t[(k + 1, k)].abs().sqrt();
            out.push(C64::new(re, im));
            out.push(C64::new(re, -im));
        }
    }
    out
}
