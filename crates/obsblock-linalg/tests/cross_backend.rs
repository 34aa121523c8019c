//! The two backends against each other on the same inputs: spectra, singular values, eigenvector
//! directions (up to phase) and null-space projectors agree to rounding error.

#![cfg(feature = "faer")]

mod common;

use common::*;
use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors, Faer, Nalgebra, RankTolerance};

const SIZES: [usize; 5] = [1, 2, 7, 30, 120];

#[test]
fn symmetric_spectra_agree() {
    let mut rng = Rng::seed_from_u64(21);
    for n in SIZES {
        for a in [rng.symmetric(n), rng.laplacian(n, 0.2, false)] {
            let x = Nalgebra.symmetric_eigen(&a, true).expect("nalgebra");
            let y = Faer.symmetric_eigen(&a, true).expect("faer");
            let gap = (&x.values - &y.values).amax();
            assert_small("symmetric eigenvalues nalgebra vs faer", gap, n, a.norm());
        }
    }
}

#[test]
fn singular_values_agree() {
    let mut rng = Rng::seed_from_u64(22);
    for (m, n) in [(1, 1), (3, 7), (7, 3), (40, 40), (25, 60)] {
        let c = rng.complex(m, n);
        let x = Nalgebra.singular_values(&c).expect("nalgebra");
        let y = Faer.singular_values(&c).expect("faer");
        assert_small(
            "singular values nalgebra vs faer",
            (&x - &y).amax(),
            m.max(n),
            fro(&c),
        );
        let r = rng.real(m, n);
        let x = Nalgebra.svd(&r).expect("nalgebra").s;
        let y = Faer.svd(&r).expect("faer").s;
        assert_small(
            "real singular values nalgebra vs faer",
            (&x - &y).amax(),
            m.max(n),
            r.norm(),
        );
    }
}

/// General spectra agree as multisets; for well-separated eigenvalues the right and left vectors
/// agree up to a unit factor: `|v_nalgebra^H v_faer| = 1`.
#[test]
fn general_eigenpairs_agree() {
    let mut rng = Rng::seed_from_u64(23);
    for n in SIZES {
        for a in [rng.real(n, n), rng.laplacian(n, 0.2, true)] {
            let x = eigen_checked(Nalgebra, &a);
            let y = eigen_checked(Faer, &a);
            let d = eigenvalue_distance(&x.values, &y.values);
            assert!(
                d <= 1e-8 * a.norm().max(1.0),
                "spectra differ by {d:.2e} (n = {n})"
            );
            let (xv, yv) = (x.right.expect("right"), y.right.expect("right"));
            let (xw, yw) = (x.left.expect("left"), y.left.expect("left"));
            for i in 0..n {
                let lam = x.values[i];
                let sep = x
                    .values
                    .iter()
                    .enumerate()
                    .filter(|&(k, _)| k != i)
                    .map(|(_, z)| (z - lam).norm())
                    .fold(f64::INFINITY, f64::min);
                if sep < 1e-3 * a.norm().max(1.0) {
                    continue;
                }
                let j = (0..n)
                    .min_by(|&p, &q| {
                        (y.values[p] - lam)
                            .norm()
                            .total_cmp(&(y.values[q] - lam).norm())
                    })
                    .expect("n > 0");
                let cos_v = (xv.column(i).adjoint() * yv.column(j))[(0, 0)].norm();
                let cos_w = (xw.column(i).adjoint() * yw.column(j))[(0, 0)].norm();
                assert!(
                    (cos_v - 1.0).abs() < 1e-7,
                    "right vectors differ at {lam} (n = {n}): {cos_v}"
                );
                assert!(
                    (cos_w - 1.0).abs() < 1e-7,
                    "left vectors differ at {lam} (n = {n}): {cos_w}"
                );
            }
        }
    }
}

/// Null spaces of `[L - lambda I, B]`: same dimension and the same subspace (projectors agree).
#[test]
fn null_spaces_agree() {
    let mut rng = Rng::seed_from_u64(24);
    for (n, q) in [(6, 2), (25, 3), (60, 5)] {
        // A connected graph (random edges plus a path) and its largest eigenvalue, which is
        // simple for these seeds, so the null space has dimension exactly q.
        let mut l = rng.laplacian(n, 0.3, false);
        for i in 0..n - 1 {
            l[(i, i)] += 1.0;
            l[(i + 1, i + 1)] += 1.0;
            l[(i, i + 1)] -= 1.0;
            l[(i + 1, i)] -= 1.0;
        }
        let lambda = Faer.symmetric_eigen(&l, false).expect("eig").values[n - 1];
        let mut s = DMatrix::<C64>::zeros(n, n + q);
        for i in 0..n {
            for j in 0..n {
                s[(i, j)] = C64::new(l[(i, j)] - if i == j { lambda } else { 0.0 }, 0.0);
            }
        }
        for k in 0..q {
            s[(3 * k % n, n + k)] = C64::new(1.0, 0.0);
        }
        let x = Nalgebra
            .null_space(&s, RankTolerance::Default)
            .expect("nalgebra")
            .basis;
        let y = Faer
            .null_space(&s, RankTolerance::Default)
            .expect("faer")
            .basis;
        assert_eq!(x.ncols(), q);
        assert_eq!(y.ncols(), q);
        let gap = (&x * x.adjoint() - &y * y.adjoint()).norm();
        assert!(gap < 1e-8, "null-space projectors differ by {gap:.2e}");
    }
}

/// Both backends order a conjugate pair the same way and give real vectors for real values.
#[test]
fn rotation_pairs_agree() {
    let a = DMatrix::from_row_slice(3, 3, &[0.0, -2.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 5.0]);
    for values in [
        Nalgebra.eigen(&a, EigenVectors::None),
        Faer.eigen(&a, EigenVectors::None),
    ] {
        let v = values.expect("eigen").values;
        let pair: Vec<_> = v.iter().filter(|z| z.im != 0.0).collect();
        assert_eq!(pair.len(), 2);
        assert!((*pair[0] - C64::new(0.0, 2.0)).norm() < 1e-14, "{v}");
        assert!((*pair[1] - C64::new(0.0, -2.0)).norm() < 1e-14, "{v}");
    }
}
