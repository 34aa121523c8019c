//! Partial pole placement on network observers: the slow modes (including the zero mode) move,
//! every other mode stays; full placement of the same network is detected as hopeless.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a failed unwrap is a failed test

#[path = "observer_common.rs"]
mod common;

use common::*;
use nalgebra::DMatrix;
use obsblock_graph::Rng;
use obsblock_graph::generate::watts_strogatz;
use obsblock_linalg::{Backend, C64, EigenVectors, Faer, Nalgebra};
use obsblock_observer::{
    ModalSet, ObserverPoles, PlaceError, PlaceParams, PlaceWarning, observer_gain,
    observer_gain_partial, place_partial, slowest_modes,
};

/// A Watts–Strogatz network (degree 4, rewiring 0.2) and `h` evenly spread sensors.
fn ws_observer(n: usize, h: usize, seed: u64) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut rng = Rng::seed_from_u64(seed);
    let l = watts_strogatz(&mut rng, n, 4, 0.2)
        .expect("network")
        .laplacian();
    let nodes: Vec<usize> = (0..h).map(|j| j * n / h + 1).collect();
    (l, sensors(n, &nodes))
}

fn spread(k: usize, lo: f64, hi: f64) -> Vec<C64> {
    (0..k)
        .map(|j| C64::new(-(lo + (hi - lo) * j as f64 / (k - 1).max(1) as f64), 0.0))
        .collect()
}

fn full_placement_is_flagged_and_partial_works<B: Backend>(backend: B) {
    // The cases: SciPy's YT misses n = 40 / 5 sensors by 0.10 and n = 100 / 10 sensors by
    // 20 (on its own Watts–Strogatz draws). Whatever the outcome here, a miss is never silent.
    let params = PlaceParams::default();
    for (n, h) in [(40, 5), (100, 10)] {
        let (l, c) = ws_observer(n, h, 7);
        match observer_gain(&backend, &l, &c, Some(&spread(n, 1.0, 3.0)), &params) {
            Ok(obs) => {
                let flagged = obs
                    .warnings
                    .iter()
                    .any(|w| matches!(w, PlaceWarning::PolesMissed { .. }));
                assert_eq!(
                    flagged,
                    obs.max_rel_error > params.accuracy,
                    "{}: n {n}: {:e}",
                    B::NAME,
                    obs.max_rel_error
                );
                println!(
                    "{}: full placement n = {n}, {h} sensors: error {:.1e}, cond {:.1e}, ||K|| {:.1e}",
                    B::NAME,
                    obs.max_rel_error,
                    obs.eigenvector_condition,
                    obs.gain_norm
                );
            }
            Err(e) => assert!(e.to_string().contains("partial placement"), "{e}"),
        }
    }
    // One sensor for 40 poles is hopeless for certain: an error or a flagged miss, both
    // pointing to partial placement.
    let (l, c) = ws_observer(40, 1, 7);
    match observer_gain(&backend, &l, &c, Some(&spread(40, 1.0, 3.0)), &params) {
        Ok(obs) => {
            let w = obs
                .warnings
                .iter()
                .find(|w| matches!(w, PlaceWarning::PolesMissed { .. }));
            assert!(
                w.is_some_and(|w| w.to_string().contains("partial placement")),
                "{:e}",
                obs.max_rel_error
            );
        }
        Err(e) => {
            assert!(
                matches!(
                    e,
                    obsblock_observer::ObserverError::Place(PlaceError::IllConditioned { .. })
                ),
                "{e}"
            );
            assert!(e.to_string().contains("partial placement"), "{e}");
        }
    }
    let (l, c) = ws_observer(40, 5, 7);
    // Partial: the 5 slowest modes of -L (the zero mode first) move to [-3, -1].
    let a = -l.transpose();
    let modes = slowest_modes(&backend, &a, 5).unwrap();
    assert!(
        modes.values()[0].norm() < 1e-12,
        "zero mode first: {}",
        modes.values()[0]
    );
    let obs =
        observer_gain_partial(&backend, &l, &c, &modes, &spread(5, 1.0, 3.0), &params).unwrap();
    assert!(
        obs.max_rel_error < 1e-8,
        "{}: {:e}",
        B::NAME,
        obs.max_rel_error
    );
    let ObserverPoles::Partial {
        kept_max_error: Some(kept),
        ..
    } = obs.placement
    else {
        panic!("partial expected")
    };
    assert!(kept < 1e-8, "{kept:e}");
    // Independent check: the spectrum of -(L + K C) is the new poles plus the 35 kept modes.
    let open = backend.symmetric_eigen(&l, false).unwrap().values; // ascending
    let mut expected: Vec<C64> = spread(5, 1.0, 3.0);
    expected.extend(open.iter().skip(5).map(|&x| C64::new(-x, 0.0)));
    let err = max_nearest_error(&backend, &-(&l + &obs.k * &c), &expected);
    assert!(err < 1e-8, "{err:e}");
}

fn supplied_eigenpairs<B: Backend>(backend: B) {
    // The caller supplies the modes (as a sparse solver would): eigenpairs of the symmetric L.
    let (l, c) = ws_observer(60, 6, 11);
    let e = backend.symmetric_eigen(&l, true).unwrap();
    let v = e.vectors.unwrap();
    let k = 8;
    let values: Vec<C64> = (0..k).map(|i| C64::new(-e.values[i], 0.0)).collect();
    let vectors = DMatrix::from_fn(60, k, |i, j| C64::new(v[(i, j)], 0.0));
    let modes = ModalSet::new(values.clone(), vectors.clone()).unwrap();
    let poles = spread(k, 1.5, 2.5);
    let params = PlaceParams {
        full_check_limit: 0,
        ..PlaceParams::default()
    };
    let obs = observer_gain_partial(&backend, &l, &c, &modes, &poles, &params).unwrap();
    // Without the dense check the small problem's eigenvalues and the invariance residual decide.
    assert!(obs.max_rel_error < 1e-10);
    assert!(matches!(
        obs.placement,
        ObserverPoles::Partial {
            kept_max_error: None,
            ..
        }
    ));
    let err = max_nearest_error(&backend, &-(&l + &obs.k * &c), &{
        let mut all = poles.clone();
        all.extend(e.values.iter().skip(k).map(|&x| C64::new(-x, 0.0)));
        all
    });
    assert!(err < 1e-9, "{err:e}");
    // Inaccurate eigenpairs are refused.
    let mut noisy = vectors.clone();
    noisy[(3, 2)] += C64::new(1e-4, 0.0);
    let bad = ModalSet::new(values.clone(), noisy).unwrap();
    let e = place_partial(&backend, &-&l, &c.transpose(), &bad, &poles, &params).unwrap_err();
    assert!(
        matches!(e, PlaceError::ModalData { .. }) && e.to_string().contains("residual"),
        "{e}"
    );
    // Shapes and pairing.
    assert!(ModalSet::new(values[..3].to_vec(), vectors.clone()).is_err());
    let lonely = vec![C64::new(-1.0, 1.0)];
    assert!(ModalSet::new(lonely, DMatrix::from_element(60, 1, C64::new(1.0, 0.0))).is_err());
    let e =
        place_partial(&backend, &-&l, &c.transpose(), &modes, &poles[..3], &params).unwrap_err();
    assert_eq!(
        e,
        PlaceError::PoleCount {
            expected: k,
            found: 3
        }
    );
}

fn directed_network_with_complex_modes<B: Backend>(backend: B) {
    // A directed ring of 12 nodes has complex modes; move the 4 slowest (0 and two pairs... the
    // selection never splits a pair) and keep the rest.
    let n = 12;
    let mut l = DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        let k = (i + 1) % n;
        l[(k, i)] -= 1.0;
        l[(k, k)] += 1.0;
    }
    l[(3, 9)] -= 0.5; // break the symmetry of the spectrum a little
    l[(3, 3)] += 0.5;
    let a = -&l;
    let mut b = DMatrix::zeros(n, 2);
    b[(0, 0)] = 1.0;
    b[(6, 1)] = 1.0;
    let modes = slowest_modes(&backend, &a, 4).unwrap();
    let k = modes.len();
    assert!(k == 4 || k == 5, "{k}");
    let mut poles = vec![
        C64::new(-2.0, 1.0),
        C64::new(-2.0, -1.0),
        C64::new(-2.5, 0.0),
        C64::new(-3.0, 0.0),
    ];
    if k == 5 {
        poles.push(C64::new(-3.5, 0.0));
    }
    let p = place_partial(&backend, &a, &b, &modes, &poles, &PlaceParams::default()).unwrap();
    assert!(
        p.placement.max_rel_error < 1e-9,
        "{:e}",
        p.placement.max_rel_error
    );
    assert!(
        p.kept_max_error.unwrap() < 1e-9,
        "{:e}",
        p.kept_max_error.unwrap()
    );
    // Kept modes, independently: every open-loop eigenvalue not moved is still there.
    let open = backend.eigen(&a, EigenVectors::None).unwrap().values;
    let closed = backend
        .eigen(&(&a - &b * &p.placement.gain), EigenVectors::None)
        .unwrap()
        .values;
    let moved = modes.values();
    for z in open
        .iter()
        .filter(|z| moved.iter().all(|m| (*m - **z).norm() > 1e-9))
    {
        let d = closed
            .iter()
            .map(|w| (w - z).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-9, "kept mode {z} moved by {d:e}");
    }
}

#[test]
fn hopeless_full_placement_nalgebra() {
    full_placement_is_flagged_and_partial_works(Nalgebra);
}
#[test]
fn hopeless_full_placement_faer() {
    full_placement_is_flagged_and_partial_works(Faer);
}
#[test]
fn supplied_eigenpairs_nalgebra() {
    supplied_eigenpairs(Nalgebra);
}
#[test]
fn supplied_eigenpairs_faer() {
    supplied_eigenpairs(Faer);
}
#[test]
fn directed_nalgebra() {
    directed_network_with_complex_modes(Nalgebra);
}
#[test]
fn directed_faer() {
    directed_network_with_complex_modes(Faer);
}
