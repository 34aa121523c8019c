//! Pole placement on classic test systems from the literature and every typed error.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a failed unwrap is a failed test

#[path = "observer_common.rs"]
mod common;

use common::max_nearest_error;
use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, Faer, Nalgebra};
use obsblock_observer::{
    PlaceError, PlaceMethod, PlaceParams, PlaceWarning, pbh, place, place_partial, slowest_modes,
};

fn c(re: f64, im: f64) -> C64 {
    C64::new(re, im)
}
fn reals(v: &[f64]) -> Vec<C64> {
    v.iter().map(|&x| c(x, 0.0)).collect()
}

/// The batch reactor of Kautsky, Nichols and Van Dooren (1985), also in SciPy's `place_poles` docs.
fn batch_reactor() -> (DMatrix<f64>, DMatrix<f64>) {
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            1.380, -0.2077, 6.715, -5.676, -0.5814, -4.290, 0.0, 0.6750, 1.067, 4.273, -6.654,
            5.893, 0.0480, 4.273, 1.343, -2.104,
        ],
    );
    let b = DMatrix::from_row_slice(4, 2, &[0.0, 5.679, 1.136, 1.136, 0.0, 0.0, -3.146, 0.0]);
    (a, b)
}

fn check<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[C64],
    tol: f64,
) -> obsblock_observer::Placement {
    let p = place(backend, a, b, poles, &PlaceParams::default()).unwrap();
    assert!(
        p.max_rel_error < tol,
        "{}: error {:e} for {poles:?}: {p:?}",
        B::NAME,
        p.max_rel_error
    );
    let indep = max_nearest_error(backend, &(a - b * &p.gain), poles);
    assert!(indep < tol, "{}: independent error {indep:e}", B::NAME);
    assert!(p.is_accurate(), "{:?}", p.warnings);
    p
}

fn literature<B: Backend>(backend: B) {
    let (a, b) = batch_reactor();
    // Real poles: SciPy's KNV0 and YT reach cond(X) = 2.527.
    let p = check(
        &backend,
        &a,
        &b,
        &reals(&[-0.2, -0.5, -5.0566, -8.6659]),
        1e-12,
    );
    assert!(p.method == PlaceMethod::RobustKnv0 && p.iterations >= 1);
    assert!(
        p.eigenvector_condition < 2.53 * 1.05,
        "cond {}",
        p.eigenvector_condition
    );
    // Complex pair: SciPy's YT reaches 2.252.
    let p = check(
        &backend,
        &a,
        &b,
        &[
            c(-0.5, 1.0),
            c(-0.5, -1.0),
            c(-5.0566, 0.0),
            c(-8.6659, 0.0),
        ],
        1e-12,
    );
    assert!(
        p.eigenvector_condition < 2.2524 * 1.1,
        "cond {}",
        p.eigenvector_condition
    );
    // Each complex pole's partner is its exact conjugate in the result.
    assert_eq!(p.poles[1], p.poles[0].conj());
    // Repeated poles up to rank(B) = 2: the eigenvector matrix is determined, cond 25.88.
    let p = check(&backend, &a, &b, &reals(&[-1.0, -1.0, -2.0, -2.0]), 1e-10);
    assert!(
        (p.eigenvector_condition - 25.88).abs() < 0.1,
        "cond {}",
        p.eigenvector_condition
    );

    // Single input, companion form: (s+3)(s+4) = s^2 + 7 s + 12 from s^2 + 3 s + 2, K = [10, 4].
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let p = check(&backend, &a, &b, &reals(&[-3.0, -4.0]), 1e-13);
    assert_eq!(p.method, PlaceMethod::Direct);
    assert!(
        (p.gain[(0, 0)] - 10.0).abs() < 1e-12 && (p.gain[(0, 1)] - 4.0).abs() < 1e-12,
        "{}",
        p.gain
    );
    // A chain of four integrators: K = coefficients of (s+1)(s+2)(s+3)(s+4) = [24, 50, 35, 10].
    let mut a = DMatrix::zeros(4, 4);
    for i in 0..3 {
        a[(i, i + 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(4, 1);
    b[(3, 0)] = 1.0;
    let p = check(&backend, &a, &b, &reals(&[-1.0, -2.0, -3.0, -4.0]), 1e-12);
    for (j, want) in [24.0, 50.0, 35.0, 10.0].into_iter().enumerate() {
        assert!((p.gain[(0, j)] - want).abs() < 1e-10 * want, "{}", p.gain);
    }
    // A two-input example where a requested pole is an open-loop eigenvalue (-4).
    let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -1.0, -2.0, 0.0, 0.0, 0.0, -4.0]);
    let b = DMatrix::from_row_slice(3, 2, &[0.0, -1.0, 1.0, 0.0, 0.0, 1.0]);
    check(&backend, &a, &b, &reals(&[-1.0, -3.0, -4.0]), 1e-12);
}

/// Rank-deficient B (two equal columns) behaves as one input.
fn rank_deficient_input<B: Backend>(backend: B) {
    let (a, b1) = batch_reactor();
    let b = DMatrix::from_columns(&[b1.column(0).into_owned(), b1.column(0).into_owned()]);
    let poles = reals(&[-1.0, -2.0, -3.0, -4.0]);
    match place(&backend, &a, &b, &poles, &PlaceParams::default()) {
        Ok(p) => {
            assert!(p.max_rel_error < 1e-9, "{}: {:e}", B::NAME, p.max_rel_error);
            assert_eq!(p.method, PlaceMethod::Direct);
            // Minimum-norm gain: the two identical inputs share the work equally.
            assert!((p.gain.row(0) - p.gain.row(1)).norm() < 1e-12 * p.gain.norm());
        }
        // The nalgebra backend's full SVD of a rank-deficient matrix was wrong when this was written
        // (singular value 5.0008 instead of 4.7303, reconstruction residual 1.6); the placement
        // catches it instead of returning a wrong gain.
        Err(e) => assert!(
            matches!(e, PlaceError::BackendInconsistent { .. }) && B::NAME == "nalgebra",
            "{e}"
        ),
    }
}

fn errors<B: Backend>(backend: B) {
    let (a, b) = batch_reactor();
    let pp = PlaceParams::default();
    let e = place(&backend, &a, &b, &reals(&[-1.0, -2.0, -3.0]), &pp).unwrap_err();
    assert_eq!(
        e,
        PlaceError::PoleCount {
            expected: 4,
            found: 3
        }
    );
    let e = place(
        &backend,
        &a,
        &b,
        &[c(-1.0, 1.0), c(-1.0, 2.0), c(-2.0, 0.0), c(-3.0, 0.0)],
        &pp,
    )
    .unwrap_err();
    assert!(matches!(e, PlaceError::NotSelfConjugate { .. }), "{e}");
    let e = place(&backend, &a, &b, &reals(&[-1.0, -1.0, -1.0, -2.0]), &pp).unwrap_err();
    assert!(
        matches!(
            e,
            PlaceError::Multiplicity {
                multiplicity: 3,
                rank: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = place(
        &backend,
        &a,
        &b,
        &[c(f64::NAN, 0.0), c(-1.0, 0.0), c(-2.0, 0.0), c(-3.0, 0.0)],
        &pp,
    )
    .unwrap_err();
    assert_eq!(e, PlaceError::NonFinitePole { index: 1 });
    let mut bad = a.clone();
    bad[(2, 1)] = f64::INFINITY;
    let e = place(&backend, &bad, &b, &reals(&[-1.0, -2.0, -3.0, -4.0]), &pp).unwrap_err();
    assert_eq!(
        e,
        PlaceError::NonFinite {
            matrix: "A",
            row: 3,
            col: 2
        }
    );
    let e = place(
        &backend,
        &a,
        &DMatrix::zeros(3, 2),
        &reals(&[-1.0, -2.0, -3.0, -4.0]),
        &pp,
    )
    .unwrap_err();
    assert!(matches!(e, PlaceError::DimensionMismatch { .. }), "{e}");
    let e = place(&backend, &DMatrix::zeros(3, 4), &b, &reals(&[-1.0; 4]), &pp).unwrap_err();
    assert!(matches!(e, PlaceError::DimensionMismatch { .. }), "{e}");
    // Mode 3 of diag(1, 2, 3) is not reached by B = [1, 1, 0]^T.
    let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0, 3.0]));
    let b = DMatrix::from_row_slice(3, 1, &[1.0, 1.0, 0.0]);
    let e = place(&backend, &a, &b, &reals(&[-1.0, -2.0, -3.0]), &pp).unwrap_err();
    match e {
        PlaceError::Uncontrollable { mode, margin, .. } => {
            assert!(
                (mode - c(3.0, 0.0)).norm() < 1e-12 && margin < 1e-15,
                "{mode} {margin}"
            );
        }
        other => panic!("{other}"),
    }
    assert!(
        e.to_string().contains("the mode at 3 cannot be moved"),
        "{e}"
    );
    // ... but partial placement can move the reachable modes and keep mode 3.
    let modes = slowest_modes(&backend, &-&a, 2).unwrap(); // modes -1 and -2 of -A
    let p = place_partial(&backend, &-&a, &b, &modes, &reals(&[-5.0, -6.0]), &pp).unwrap();
    assert!(p.placement.max_rel_error < 1e-12 && p.kept_max_error.unwrap() < 1e-12);
    // Strict mode turns warnings into errors.
    let (a, b) = batch_reactor();
    let strict = PlaceParams {
        strict: true,
        gain_ratio: 1e-3,
        ..pp
    };
    let e = place(&backend, &a, &b, &reals(&[-1.0, -2.0, -3.0, -4.0]), &strict).unwrap_err();
    assert!(
        matches!(
            e,
            PlaceError::Inaccurate {
                warning: PlaceWarning::LargeGain { .. }
            }
        ),
        "{e}"
    );
}

fn pbh_margins<B: Backend>(backend: B) {
    let (a, b) = batch_reactor();
    let r = pbh::controllability_margins(&backend, &a, &b).unwrap();
    assert!(r.passed && r.modes.len() == 4 && r.worst.margin > 1e-3);
    let r = pbh::observability_margins(&backend, &a, &b.transpose()).unwrap();
    assert!(r.passed);
    // A symmetric star observed at a leaf cannot tell the other two leaves apart.
    let l = common::laplacian(4, &[(1, 2), (1, 3), (1, 4)]);
    let r = pbh::observability_margins(&backend, &-&l, &common::sensors(4, &[2])).unwrap();
    assert!(!r.passed);
    assert!(
        (r.worst.mode - c(-1.0, 0.0)).norm() < 1e-10,
        "{}",
        r.worst.mode
    );
    assert_eq!(r.failing().count(), 2); // the double eigenvalue -1 of -L appears twice
}

#[test]
fn literature_nalgebra() {
    literature(Nalgebra);
}
#[test]
fn literature_faer() {
    literature(Faer);
}
#[test]
fn rank_deficient_nalgebra() {
    rank_deficient_input(Nalgebra);
}
#[test]
fn rank_deficient_faer() {
    rank_deficient_input(Faer);
}
#[test]
fn errors_nalgebra() {
    errors(Nalgebra);
}
#[test]
fn errors_faer() {
    errors(Faer);
}
#[test]
fn pbh_nalgebra() {
    pbh_margins(Nalgebra);
}
#[test]
fn pbh_faer() {
    pbh_margins(Faer);
}
