//! Unit tests of the Schur clean-up and the substitutions on hand-made quasi triangular matrices.

use nalgebra::DMatrix;

use super::standardize::{Block, eigenvalues, standardize};
use super::vectors::upper_eigvec;
use crate::C64;

/// Standardising any 2x2 keeps `Q T Q^T` and gives either a triangle or `[a b; c a]`, `b c < 0`.
#[test]
fn two_by_two_blocks_standardise() {
    let cases = [
        [1.0, 2.0, -3.0, 0.5],     // complex pair
        [1.0, 2.0, 0.5, 3.0],      // real, distinct
        [2.0, 0.0, 1.0, 2.0],      // b = 0: swap
        [1.0, 1e-20, -1e-20, 1.0], // tiny pair
        [0.0, 1.0, -1.0, 0.0],     // already standard
        [3.0, 1.0, 1.0, 3.0],      // symmetric, real
    ];
    for [a, b, c, d] in cases {
        let t0 = DMatrix::from_row_slice(2, 2, &[a, b, c, d]);
        let mut q = DMatrix::identity(2, 2);
        let mut t = t0.clone();
        let blocks = standardize(&mut q, &mut t, "test").expect("quasi triangular");
        let back = &q * &t * q.transpose();
        assert!((back - &t0).norm() <= 1e-15 * t0.norm(), "{t0} -> {t}");
        assert!((q.transpose() * &q - DMatrix::identity(2, 2)).norm() < 1e-15);
        if t[(1, 0)] == 0.0 {
            assert_eq!(blocks.len(), 2);
        } else {
            assert_eq!(blocks, vec![Block { start: 0, size: 2 }]);
            assert_eq!(t[(0, 0)], t[(1, 1)]);
            assert!(t[(0, 1)] * t[(1, 0)] < 0.0);
            let ev = eigenvalues(&t, &blocks);
            assert!(ev[0].im > 0.0 && ev[1] == ev[0].conj());
            // Same trace and determinant as the input.
            assert!(((ev[0] + ev[1]).re - (a + d)).abs() < 1e-14 * (a.abs() + d.abs() + 1.0));
            assert!(
                ((ev[0] * ev[1]).re - (a * d - b * c)).abs()
                    < 1e-14 * (a * d).abs().max(1e-30) + 1e-30
            );
        }
    }
}

/// A 3x3 unreduced Hessenberg "Schur form" is refused, not misread.
#[test]
fn unreduced_hessenberg_is_rejected() {
    let mut t = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 1.0, 1.0, 2.0, 0.0, 1.0, 1.0]);
    let mut q = DMatrix::identity(3, 3);
    assert!(standardize(&mut q, &mut t, "test").is_err());
}

/// A Jordan block (repeated eigenvalue, one eigenvector) hits the perturbed pivot: the vectors
/// stay finite and still satisfy the residual.
#[test]
fn jordan_block_gives_finite_vectors() {
    let n = 6;
    let t = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            2.0
        } else if j == i + 1 {
            1.0
        } else {
            0.0
        }
    });
    let blocks: Vec<Block> = (0..n).map(|k| Block { start: k, size: 1 }).collect();
    let smin = f64::EPSILON * t.norm();
    for bi in 0..n {
        let y = upper_eigvec(&t, &blocks, bi, C64::new(2.0, 0.0), smin);
        assert!(y.iter().all(|z| z.re.is_finite() && z.im == 0.0));
        let yv = nalgebra::DVector::from_vec(y);
        let tc = t.map(|x| C64::new(x, 0.0));
        let r = (&tc * &yv - yv.clone() * C64::new(2.0, 0.0)).norm() / yv.norm();
        assert!(r <= 10.0 * smin, "residual {r:.2e} for block {bi}");
    }
}
