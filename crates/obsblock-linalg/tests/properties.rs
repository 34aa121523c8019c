//! Every operation of every backend on seeded random matrices, checked by residuals and
//! orthogonality scaled by norm, size and eps.

mod common;

use common::*;
use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors, RankTolerance};

const SIZES: [usize; 7] = [1, 2, 3, 5, 10, 31, 80];

fn eigen_random<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(1);
    for n in SIZES {
        let a = rng.real(n, n);
        eigen_checked(b, &a);
        // Values only and right only agree with the full run.
        let full = b.eigen(&a, EigenVectors::Both).expect("eigen");
        let none = b.eigen(&a, EigenVectors::None).expect("eigen values");
        let right = b.eigen(&a, EigenVectors::Right).expect("eigen right");
        assert!(none.right.is_none() && none.left.is_none());
        assert!(right.right.is_some() && right.left.is_none());
        assert!(eigenvalue_distance(&full.values, &none.values) < 1e-10);
    }
}

fn eigen_laplacians<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(2);
    for (n, p) in [(4, 0.5), (12, 0.3), (40, 0.1), (60, 0.05)] {
        eigen_checked(b, &rng.laplacian(n, p, true));
        eigen_checked(b, &rng.laplacian(n, p, false));
    }
}

fn symmetric_random<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(3);
    for n in SIZES {
        let a = rng.symmetric(n);
        check_symmetric(b, &a);
    }
}

/// Laplacians with repeated eigenvalues: a complete graph (n - 1 fold), a disconnected union
/// (repeated zero), a cycle (pairs).
fn symmetric_repeated<B: Backend>(b: B) {
    let n = 9;
    let complete = DMatrix::from_fn(n, n, |i, j| if i == j { (n - 1) as f64 } else { -1.0 });
    let e = check_symmetric(b, &complete);
    assert!(e[0].abs() < 1e-12);
    assert!(e.iter().skip(1).all(|x| (x - n as f64).abs() < 1e-12));
    let mut union = DMatrix::zeros(6, 6);
    for base in [0, 3] {
        for i in 0..3 {
            for j in 0..3 {
                union[(base + i, base + j)] = if i == j { 2.0 } else { -1.0 };
            }
        }
    }
    let e = check_symmetric(b, &union);
    assert!(e[0].abs() < 1e-12 && e[1].abs() < 1e-12 && (e[5] - 3.0).abs() < 1e-12);
    let cycle = DMatrix::from_fn(8, 8, |i, j| match (i + 8 - j) % 8 {
        0 => 2.0,
        1 | 7 => -1.0,
        _ => 0.0,
    });
    check_symmetric(b, &cycle);
    eigen_checked(b, &cycle);
    eigen_checked(b, &union);
}

fn check_symmetric<B: Backend>(b: B, a: &DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let e = b.symmetric_eigen(a, true).expect("symmetric eigen");
    let v = e.vectors.as_ref().expect("vectors");
    for i in 1..n {
        assert!(
            e.values[i - 1] <= e.values[i],
            "not ascending: {}",
            e.values
        );
    }
    assert_small("||V^T V - I||", orthogonality_real(v), n, 1.0);
    let r = (a * v - v * DMatrix::from_diagonal(&e.values)).norm();
    assert_small("||A V - V Lambda||", r, n, a.norm());
    let only = b.symmetric_eigen(a, false).expect("symmetric values");
    assert!(only.vectors.is_none());
    assert!((only.values - &e.values).amax() <= SLACK * n as f64 * EPS * a.norm().max(1e-300));
    e.values.iter().copied().collect()
}

fn svd_shapes<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(4);
    for (m, n) in [
        (1, 1),
        (1, 4),
        (4, 1),
        (3, 3),
        (5, 8),
        (8, 5),
        (20, 35),
        (35, 20),
        (40, 40),
    ] {
        let a = rng.real(m, n);
        let svd = b.svd(&a).expect("svd");
        check_svd(&complexify(&a), &svd, complexify);
        let c = rng.complex(m, n);
        let svd = b.svd_complex(&c).expect("complex svd");
        check_svd(&c, &svd, |x| x.clone());
        let s = b.singular_values(&c).expect("singular values");
        assert!((s - &svd.s).amax() <= SLACK * (m + n) as f64 * EPS * fro(&c));
    }
}

/// Rank-deficient products `X Y` (rank r) and the zero matrix.
fn svd_rank_deficient<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(5);
    for (m, n, r) in [(6, 6, 3), (10, 4, 2), (4, 10, 1), (12, 12, 11)] {
        let a = rng.complex(m, r) * rng.complex(r, n);
        let svd = b.svd_complex(&a).expect("svd");
        check_svd(&a, &svd, |x| x.clone());
        null_checked(b, &a, n - r);
        let ar = rng.real(m, r) * rng.real(r, n);
        let svd = b.svd(&ar).expect("svd");
        check_svd(&complexify(&ar), &svd, complexify);
        let ns = b
            .null_space_real(&ar, RankTolerance::Default)
            .expect("real null space");
        assert_eq!(ns.basis.shape(), (n, n - r));
        assert_small("||A N||", (&ar * &ns.basis).norm(), m.max(n), ar.norm());
    }
    let zero = DMatrix::<C64>::zeros(3, 5);
    let svd = b.svd_complex(&zero).expect("svd of zero");
    check_svd(&zero, &svd, |x| x.clone());
    null_checked(b, &zero, 5);
}

/// Many small exactly rank-deficient products, where nalgebra 0.35's own SVD returned wrong
/// vectors for about a fifth of the 4 x 4 rank-one cases: full SVDs, null spaces and singular
/// values must all hold.
fn svd_rank_deficient_stress<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(12);
    for (m, n, r) in [
        (2, 4, 1),
        (4, 2, 1),
        (4, 4, 1),
        (6, 6, 3),
        (10, 10, 5),
        (5, 9, 2),
    ] {
        for _ in 0..60 {
            let a = rng.complex(m, r) * rng.complex(r, n);
            let svd = b.svd_complex(&a).expect("svd");
            check_svd(&a, &svd, |x| x.clone());
            let s = b.singular_values(&a).expect("singular values");
            assert!((s - &svd.s).amax() <= SLACK * (m + n) as f64 * EPS * fro(&a));
            null_checked(b, &a, n - r);
        }
    }
}

/// The null space of `[L - lambda I, B]` (n x (n+q)) at an eigenvalue of a Laplacian: q columns.
fn null_space_of_pencil<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(6);
    for (n, q) in [(5, 1), (11, 3), (30, 4)] {
        let l = rng.laplacian(n, 0.4, false);
        let lambda = b.symmetric_eigen(&l, false).expect("eig").values[n / 2];
        let mut s = DMatrix::<C64>::zeros(n, n + q);
        for i in 0..n {
            for j in 0..n {
                s[(i, j)] = C64::new(l[(i, j)] - if i == j { lambda } else { 0.0 }, 0.0);
            }
        }
        for (k, node) in (0..q).map(|k| (k, (k * 7) % n)) {
            s[(node, n + k)] = C64::new(1.0, 0.0);
        }
        // Controllable for these seeds; dimension exactly q.
        null_checked(b, &s, q);
        // Complex lambda: a directed Laplacian's complex mode.
        let ld = rng.laplacian(n, 0.4, true);
        let eig = b.eigen(&ld, EigenVectors::None).expect("eig");
        let lam = eig
            .values
            .iter()
            .copied()
            .find(|z| z.im > 1e-3)
            .unwrap_or(eig.values[0]);
        let mut sc = DMatrix::<C64>::zeros(n, n + q);
        for i in 0..n {
            for j in 0..n {
                sc[(i, j)] =
                    C64::new(ld[(i, j)], 0.0) - if i == j { lam } else { C64::new(0.0, 0.0) };
            }
        }
        for k in 0..q {
            sc[((k * 7) % n, n + k)] = C64::new(1.0, 0.0);
        }
        let ns = b
            .null_space(&sc, RankTolerance::Default)
            .expect("null space");
        assert!(ns.basis.ncols() >= q);
        check_null(&sc, &ns, ns.basis.ncols());
    }
}

fn lu_solves<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(7);
    for n in SIZES {
        let a = rng.real(n, n);
        let rhs = rng.real(n, 3);
        let x = b.solve(&a, &rhs).expect("solve");
        let be = solve_backward_error(&complexify(&a), &complexify(&x), &complexify(&rhs));
        assert_small("real LU backward error", be, n, 1.0);
        let lu = b.lu(&a).expect("lu");
        let xt = lu.solve_transpose(&rhs).expect("transpose solve");
        let be = solve_backward_error(
            &complexify(&a.transpose()),
            &complexify(&xt),
            &complexify(&rhs),
        );
        assert_small("real LU^T backward error", be, n, 1.0);
        let c = rng.complex(n, n);
        let rc = rng.complex(n, 2);
        let xc = b.solve_complex(&c, &rc).expect("complex solve");
        assert_small(
            "complex LU backward error",
            solve_backward_error(&c, &xc, &rc),
            n,
            1.0,
        );
    }
}

fn qr_shapes<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(8);
    for (m, n) in [(1, 1), (3, 1), (1, 3), (6, 4), (4, 6), (30, 30), (40, 12)] {
        let a = rng.real(m, n);
        let qr = b.qr(&a).expect("qr");
        let qc = obsblock_linalg::Qr {
            q: complexify(&qr.q),
            r: complexify(&qr.r),
        };
        check_qr(&complexify(&a), &qc);
        let c = rng.complex(m, n);
        check_qr(&c, &b.qr_complex(&c).expect("complex qr"));
    }
    // A zero column and a zero matrix.
    let mut z = rng.real(5, 3);
    z.column_mut(1).fill(0.0);
    let qr = b.qr(&z).expect("qr");
    check_qr(
        &complexify(&z),
        &obsblock_linalg::Qr {
            q: complexify(&qr.q),
            r: complexify(&qr.r),
        },
    );
    let zero = DMatrix::<C64>::zeros(4, 4);
    check_qr(&zero, &b.qr_complex(&zero).expect("qr of zero"));
}

fn schur_structure<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(9);
    for n in SIZES {
        let a = rng.real(n, n);
        let s = b.schur(&a).expect("schur");
        assert_small("||Q^T Q - I||", orthogonality_real(&s.q), n, 1.0);
        let r = (&a - &s.q * &s.t * s.q.transpose()).norm();
        assert_small("||A - Q T Q^T||", r, n, a.norm());
        let t = &s.t;
        for j in 0..n {
            for i in j + 2..n {
                assert_eq!(t[(i, j)], 0.0, "T({i}, {j}) below the subdiagonal");
            }
        }
        for k in 0..n.saturating_sub(1) {
            if t[(k + 1, k)] != 0.0 {
                assert!(
                    k + 2 >= n || t[(k + 2, k + 1)] == 0.0,
                    "two nonzero subdiagonals at {k}"
                );
                assert_eq!(
                    t[(k, k)],
                    t[(k + 1, k + 1)],
                    "2x2 block at {k} not standardised"
                );
                assert!(
                    t[(k, k + 1)] * t[(k + 1, k)] < 0.0,
                    "2x2 block at {k} has real eigenvalues"
                );
            }
        }
    }
}

macro_rules! backend_tests {
    ($module:ident, $backend:expr) => {
        mod $module {
            #[test]
            fn eigen_random() {
                super::eigen_random($backend);
            }
            #[test]
            fn eigen_laplacians() {
                super::eigen_laplacians($backend);
            }
            #[test]
            fn symmetric_random() {
                super::symmetric_random($backend);
            }
            #[test]
            fn symmetric_repeated() {
                super::symmetric_repeated($backend);
            }
            #[test]
            fn svd_shapes() {
                super::svd_shapes($backend);
            }
            #[test]
            fn svd_rank_deficient() {
                super::svd_rank_deficient($backend);
            }
            #[test]
            fn svd_rank_deficient_stress() {
                super::svd_rank_deficient_stress($backend);
            }
            #[test]
            fn null_space_of_pencil() {
                super::null_space_of_pencil($backend);
            }
            #[test]
            fn lu_solves() {
                super::lu_solves($backend);
            }
            #[test]
            fn qr_shapes() {
                super::qr_shapes($backend);
            }
            #[test]
            fn schur_structure() {
                super::schur_structure($backend);
            }
        }
    };
}

backend_tests!(on_nalgebra, obsblock_linalg::Nalgebra);
#[cfg(feature = "faer")]
backend_tests!(on_faer, obsblock_linalg::Faer);
