//! Bad, defective and ill-conditioned inputs: typed errors or documented results, never a panic,
//! NaN or silent garbage.

mod common;

use common::*;
use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors, LinalgError, RankTolerance};

/// Every operation refuses NaN and infinity with the position of the first bad entry.
fn non_finite_rejected<B: Backend>(b: B) {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut a = DMatrix::from_element(3, 3, 1.0);
        a[(2, 1)] = bad;
        let c = complexify(&a);
        let mut c_im = DMatrix::from_element(3, 3, C64::new(1.0, 0.0));
        c_im[(0, 2)] = C64::new(0.0, bad);
        let non_finite = |r: Result<(), LinalgError>, row: usize, col: usize| match r {
            Err(LinalgError::NonFinite {
                row: r0, col: c0, ..
            }) => {
                assert_eq!((r0, c0), (row, col));
            }
            other => panic!("expected NonFinite at ({row}, {col}), got {other:?}"),
        };
        non_finite(b.eigen(&a, EigenVectors::Both).map(drop), 2, 1);
        non_finite(b.symmetric_eigen(&a, true).map(drop), 2, 1);
        non_finite(b.svd(&a).map(drop), 2, 1);
        non_finite(b.svd_complex(&c).map(drop), 2, 1);
        non_finite(b.singular_values(&c_im).map(drop), 0, 2);
        non_finite(b.lu(&a).map(drop), 2, 1);
        non_finite(b.lu_complex(&c_im).map(drop), 0, 2);
        non_finite(b.qr(&a).map(drop), 2, 1);
        non_finite(b.qr_complex(&c).map(drop), 2, 1);
        non_finite(b.schur(&a).map(drop), 2, 1);
        non_finite(b.null_space(&c_im, RankTolerance::Default).map(drop), 0, 2);
        non_finite(b.solve(&a, &DMatrix::zeros(3, 1)).map(drop), 2, 1);
        let msg = b.lu(&a).expect_err("bad input").to_string();
        assert!(
            msg.contains("(3, 2)") && msg.contains("not finite"),
            "{msg}"
        );
    }
}

/// Shape errors: square operations on rectangles, empty matrices, mismatched right-hand sides.
fn shapes_rejected<B: Backend>(b: B) {
    let rect = DMatrix::from_element(2, 3, 1.0);
    assert!(matches!(
        b.eigen(&rect, EigenVectors::None),
        Err(LinalgError::NotSquare {
            rows: 2,
            cols: 3,
            ..
        })
    ));
    assert!(matches!(
        b.symmetric_eigen(&rect, false),
        Err(LinalgError::NotSquare { .. })
    ));
    assert!(matches!(b.lu(&rect), Err(LinalgError::NotSquare { .. })));
    assert!(matches!(b.schur(&rect), Err(LinalgError::NotSquare { .. })));
    let empty = DMatrix::<f64>::zeros(0, 0);
    assert!(matches!(
        b.eigen(&empty, EigenVectors::Both),
        Err(LinalgError::Empty { .. })
    ));
    assert!(matches!(
        b.svd(&DMatrix::zeros(0, 4)),
        Err(LinalgError::Empty { .. })
    ));
    assert!(matches!(
        b.qr(&DMatrix::zeros(3, 0)),
        Err(LinalgError::Empty { .. })
    ));
    let a = DMatrix::<f64>::identity(3, 3);
    assert!(matches!(
        b.solve(&a, &DMatrix::zeros(2, 1)),
        Err(LinalgError::DimensionMismatch { .. })
    ));
}

/// A Jordan block is defective: the documented result is eigenvalues within `O(eps^(1/n))` of the
/// true one, every returned pair with a small residual, and an eigenvector matrix that is
/// numerically singular (so callers must check its conditioning before inverting it).
fn jordan_block_documented<B: Backend>(b: B) {
    for n in [2, 4, 8] {
        let a = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                3.0
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        let eig = eigen_checked(b, &a);
        let spread = EPS.powf(1.0 / n as f64) * 10.0;
        assert!(
            eig.values
                .iter()
                .all(|z| (z - C64::new(3.0, 0.0)).norm() <= spread),
            "{}",
            eig.values
        );
        let s = b
            .singular_values(eig.right.as_ref().expect("right"))
            .expect("sv");
        assert!(
            s[n - 1] / s[0] < 1e-6,
            "defective V should be near singular: {s}"
        );
    }
    // The zero matrix: every vector is an eigenvector; V must still be well formed.
    let z = DMatrix::<f64>::zeros(5, 5);
    let eig = eigen_checked(b, &z);
    assert!(eig.values.iter().all(|v| v.norm() == 0.0));
}

/// Grcar's matrix has highly sensitive eigenvalues; the decomposition is still backward stable.
fn grcar_backward_stable<B: Backend>(b: B) {
    let n = 40;
    let a = DMatrix::from_fn(n, n, |i, j| match j as isize - i as isize {
        -1 => -1.0,
        0..=3 => 1.0,
        _ => 0.0,
    });
    let eig = eigen_checked(b, &a);
    // Real matrix: the spectrum is closed under conjugation.
    let conj = eig.values.map(|z| z.conj());
    assert!(eigenvalue_distance(&eig.values, &conj) < 1e-8);
    let s = b.schur(&a).expect("schur");
    let r = (&a - &s.q * &s.t * s.q.transpose()).norm();
    assert_small("Grcar ||A - Q T Q^T||", r, n, a.norm());
}

/// Singular and nearly singular systems are errors; an ill-conditioned but regular one solves.
fn singular_solves_rejected<B: Backend>(b: B) {
    let rhs = DMatrix::from_element(4, 1, 1.0);
    let singular = DMatrix::from_row_slice(
        4,
        4,
        &[
            1., 2., 3., 4., 2., 4., 6., 8., 0., 1., 0., 1., 1., 0., 1., 0.,
        ],
    );
    assert!(matches!(
        b.solve(&singular, &rhs),
        Err(LinalgError::Singular { .. })
    ));
    let mut nearly = singular.clone();
    nearly[(1, 3)] += 1e-17;
    assert!(matches!(
        b.solve(&nearly, &rhs),
        Err(LinalgError::Singular { .. })
    ));
    let zero = DMatrix::<C64>::zeros(3, 3);
    assert!(
        matches!(b.solve_complex(&zero, &DMatrix::zeros(3, 1)), Err(LinalgError::Singular { rcond, .. }) if rcond == 0.0)
    );
    // Kahan's matrix: upper triangular, pivots s^k, condition ~ 1/s^(n-1). At n = 90 the last
    // pivot is below n * eps relative to the first: reported as singular.
    let (s, c) = (0.6_f64, 0.8_f64);
    let kahan = |n: usize| {
        DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                s.powi(i as i32)
            } else if j > i {
                -c * s.powi(i as i32)
            } else {
                0.0
            }
        })
    };
    assert!(matches!(
        b.solve(&kahan(90), &DMatrix::from_element(90, 1, 1.0)),
        Err(LinalgError::Singular { .. })
    ));
    // At n = 20 it is ill-conditioned (~1e6) but regular: the solve is backward stable.
    let k = kahan(20);
    let r = DMatrix::from_element(20, 1, 1.0);
    let x = b.solve(&k, &r).expect("Kahan 20 is regular");
    assert_small(
        "Kahan backward error",
        solve_backward_error(&complexify(&k), &complexify(&x), &complexify(&r)),
        20,
        1.0,
    );
    // Hilbert 8 (condition ~1.5e10): regular, backward stable.
    let h = DMatrix::from_fn(8, 8, |i, j| 1.0 / (i + j + 1) as f64);
    let r = DMatrix::from_element(8, 1, 1.0);
    let x = b.solve(&h, &r).expect("Hilbert 8 is regular");
    assert_small(
        "Hilbert backward error",
        solve_backward_error(&complexify(&h), &complexify(&x), &complexify(&r)),
        8,
        1.0,
    );
}

/// A symmetric matrix with a tight cluster and exact repeats keeps orthonormal vectors.
fn symmetric_clusters<B: Backend>(b: B) {
    let mut rng = Rng::seed_from_u64(11);
    let n = 20;
    let (q, _) = {
        let qr = b.qr(&rng.real(n, n)).expect("qr");
        (qr.q, qr.r)
    };
    let d: Vec<f64> = (0..n)
        .map(|i| {
            if i < 5 {
                1.0
            } else if i < 10 {
                1.0 + 1e-13 * i as f64
            } else {
                i as f64
            }
        })
        .collect();
    let a = &q * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(d.clone())) * q.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let e = b.symmetric_eigen(&a, true).expect("symmetric");
    let v = e.vectors.expect("vectors");
    assert_small("cluster ||V^T V - I||", orthogonality_real(&v), n, 1.0);
    assert_small(
        "cluster ||A V - V L||",
        (&a * &v - &v * DMatrix::from_diagonal(&e.values)).norm(),
        n,
        a.norm(),
    );
    let mut sorted = d;
    sorted.sort_by(f64::total_cmp);
    for (x, y) in e.values.iter().zip(&sorted) {
        assert!((x - y).abs() <= SLACK * n as f64 * EPS * a.norm());
    }
}

/// Entries near the ends of the floating-point range: the singular values come out right, where
/// nalgebra's SVD once overflowed to NaN (and panicked sorting it) from entries near 1e155.
fn extreme_scales<B: Backend>(b: B) {
    for (big, small) in [(1e200, 1.0), (1e300, 1e-300), (1e-250, 1e-300)] {
        let a = DMatrix::from_row_slice(2, 2, &[big, 0.0, 0.0, small]);
        let s = b.svd(&a).expect("svd").s;
        assert!((s[0] - big).abs() <= 4.0 * EPS * big, "{s}");
        assert!((s[1] - small).abs() <= 4.0 * EPS * big.max(small), "{s}");
        let c = b.singular_values(&complexify(&a)).expect("singular values");
        assert!((c[0] - big).abs() <= 4.0 * EPS * big, "{c}");
    }
}

macro_rules! backend_tests {
    ($module:ident, $backend:expr) => {
        mod $module {
            #[test]
            fn non_finite_rejected() {
                super::non_finite_rejected($backend);
            }
            #[test]
            fn extreme_scales() {
                super::extreme_scales($backend);
            }
            #[test]
            fn shapes_rejected() {
                super::shapes_rejected($backend);
            }
            #[test]
            fn jordan_block_documented() {
                super::jordan_block_documented($backend);
            }
            #[test]
            fn grcar_backward_stable() {
                super::grcar_backward_stable($backend);
            }
            #[test]
            fn singular_solves_rejected() {
                super::singular_solves_rejected($backend);
            }
            #[test]
            fn symmetric_clusters() {
                super::symmetric_clusters($backend);
            }
        }
    };
}

backend_tests!(on_nalgebra, obsblock_linalg::Nalgebra);
#[cfg(feature = "faer")]
backend_tests!(on_faer, obsblock_linalg::Faer);
