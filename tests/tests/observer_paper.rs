//! The paper's Section IV observer cases on both backends: the centralized observer from sensors
//! {6, 7, 8} at poles {-1, ..., -11}, the separation principle, and the distributed observers of
//! Theorem 3 (local sensors {1, 4} and {2, 3}).

#![allow(clippy::unwrap_used, clippy::expect_used)] // a failed unwrap is a failed test

#[path = "observer_common.rs"]
mod common;

use common::*;
use nalgebra::DMatrix;
use obsblock_linalg::{Backend, Faer, Nalgebra};
use obsblock_observer::{
    ObserverPoles, PlaceParams, PlaceWarning, distributed_consensus_observers,
    distributed_observers, local_sensors, observer_gain, separation_check,
};

fn centralized<B: Backend>(backend: B) {
    let l = paper_laplacian();
    let c = sensors(11, &[6, 7, 8]);
    let poles = integer_poles(11);
    let obs = observer_gain(&backend, &l, &c, Some(&poles), &PlaceParams::default()).unwrap();
    assert!(
        obs.max_rel_error < 1e-8,
        "{}: {:e}",
        B::NAME,
        obs.max_rel_error
    );
    assert!(obs.warnings.is_empty(), "{:?}", obs.warnings);
    assert_eq!(obs.placement, ObserverPoles::Full);
    // Independent recomputation: eig(-(L + K C_O)).
    let err = max_nearest_error(&backend, &-(&l + &obs.k * &c), &poles);
    assert!(err < 1e-8, "{}: independent error {err:e}", B::NAME);
    // The gain is moderate (SciPy's KNV0/YT give about 9.3e2).
    assert!(
        obs.gain_norm > 1e2 && obs.gain_norm < 1e4,
        "{}",
        obs.gain_norm
    );

    // Separation principle with the published F2 (actuators 1 and 2).
    let b = sensors(11, &[1, 2]).transpose();
    let sep = separation_check(&backend, &l, &b, &published_f2(), &obs.k, &c).unwrap();
    assert_eq!(sep.augmented_poles.len(), 22);
    assert!(
        sep.max_rel_error < 1e-6,
        "separation mismatch {:e}",
        sep.max_rel_error
    );
}

fn distributed<B: Backend>(backend: B) {
    let l = paper_laplacian();
    assert_eq!(local_sensors(&l, 0), vec![0, 3]);
    assert_eq!(local_sensors(&l, 1), vec![1, 2]);
    let poles = integer_poles(11);
    let f2 = published_f2();
    let d = distributed_observers(
        &backend,
        &l,
        &[0, 1],
        &f2,
        None,
        Some(&poles),
        &PlaceParams::default(),
    )
    .unwrap();
    assert_eq!(d.observers.len(), 2);
    for o in &d.observers {
        assert!(o.observability.passed);
        assert!(
            o.observability.worst.margin > 1e-3,
            "{}",
            o.observability.worst.margin
        );
        let err = max_nearest_error(&backend, &-(&l + &o.design.k * &o.c_o), &poles);
        // Two sensors for eleven poles: conditioning about 1e7, so a looser but conditioning-derived bound.
        let bound =
            1e3 * 11.0 * f64::EPSILON * o.design.eigenvector_condition * (1.0 + o.design.gain_norm);
        assert!(
            err <= bound.max(1e-8),
            "{}: node {} error {err:e} > {bound:e}",
            B::NAME,
            o.node + 1
        );
        // Gains are of order 1e6 and flagged.
        assert!(
            o.design.gain_norm > 1e5 && o.design.gain_norm < 1e8,
            "{}",
            o.design.gain_norm
        );
        assert!(
            o.design
                .warnings
                .iter()
                .any(|w| matches!(w, PlaceWarning::LargeGain { .. }))
        );
        assert_eq!(o.feedback.len(), 11);
    }
    assert_eq!(d.observers[0].feedback[1], f2[(0, 1)]);
    assert_eq!(d.separation.as_ref().unwrap().augmented_poles.len(), 33);
    assert!(
        d.separation.as_ref().unwrap().max_rel_error < 1e-4,
        "{:e}",
        d.separation.as_ref().unwrap().max_rel_error
    );
    println!(
        "{}: ||K1|| = {:.3e}, ||K2|| = {:.3e}, errors {:.1e} {:.1e}, cond {:.1e} {:.1e}, separation {:.1e}",
        B::NAME,
        d.observers[0].design.gain_norm,
        d.observers[1].design.gain_norm,
        d.observers[0].design.max_rel_error,
        d.observers[1].design.max_rel_error,
        d.observers[0].design.eigenvector_condition,
        d.observers[1].design.eigenvector_condition,
        d.separation.as_ref().unwrap().max_rel_error
    );
}

fn default_poles_speed_up_the_slow_modes<B: Backend>(backend: B) {
    let l = paper_laplacian();
    let c = sensors(11, &[6, 7, 8]);
    let obs = observer_gain(&backend, &l, &c, None, &PlaceParams::default()).unwrap();
    let ObserverPoles::Partial {
        moved_modes,
        kept_max_error,
    } = &obs.placement
    else {
        panic!("expected partial")
    };
    assert_eq!(moved_modes.len(), 6);
    // Kept modes move only by rounding amplified by the gain (about 4e3) and conditioning
    // (about 8e3): eps * 4e3 * 8e3 is about 7e-9.
    let bound = 10.0 * f64::EPSILON * obs.gain_norm * obs.eigenvector_condition;
    assert!(
        kept_max_error.unwrap() < bound,
        "kept {:e} > {bound:e}",
        kept_max_error.unwrap()
    );
    assert!(obs.max_rel_error < bound, "{:e}", obs.max_rel_error);
    // Every mode of the observer now decays at least at the slowest kept rate.
    let eig = backend
        .eigen(&-(&l + &obs.k * &c), obsblock_linalg::EigenVectors::None)
        .unwrap();
    let abscissa = eig
        .values
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(abscissa < -2.8, "{abscissa}");
}

fn unobservable_local_pair_is_named<B: Backend>(backend: B) {
    // Node 11 alone with its neighbour 10 cannot see the whole network? Use a symmetric star
    // where the two leaves are indistinguishable from the hub.
    let l = laplacian(3, &[(1, 2), (1, 3)]);
    let f2 = DMatrix::zeros(1, 3);
    let e = distributed_observers(
        &backend,
        &l,
        &[0],
        &f2,
        Some(&[vec![0]]),
        None,
        &PlaceParams::default(),
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("node 1 (sensors 1)"), "{msg}");
    assert!(msg.contains("add sensors"), "{msg}");
    // Two observers, each blind alone, but together they see everything.
    let l = laplacian(4, &[(1, 2), (1, 3), (1, 4)]);
    let f2 = DMatrix::zeros(2, 4);
    let e = distributed_observers(
        &backend,
        &l,
        &[1, 2],
        &f2,
        Some(&[vec![1], vec![2]]),
        None,
        &PlaceParams::default(),
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("consensus"), "{msg}");
}

fn consensus_variant<B: Backend>(backend: B) {
    // A star with hub 1 and leaves 2, 3, 4; actuators at leaves 2 and 3 see themselves and the hub.
    // Each is blind to one leaf-difference mode (eigenvalue 1 of L), the union sees everything.
    let l = laplacian(4, &[(1, 2), (1, 3), (1, 4)]);
    let f2 = DMatrix::zeros(2, 4);
    let e = distributed_observers(
        &backend,
        &l,
        &[1, 2],
        &f2,
        None,
        None,
        &PlaceParams::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("consensus"), "{e}");
    let comm = DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0]);
    let d = distributed_consensus_observers(
        &backend,
        &l,
        &[1, 2],
        &f2,
        None,
        &comm,
        &PlaceParams::default(),
    )
    .unwrap();
    assert_eq!(d.observers.len(), 2);
    assert_eq!(d.observers[0].sensors, vec![0, 1]);
    assert!(d.observers.iter().all(|o| o.observable_dimension == 3));
    assert!(d.spectral_abscissa < 0.0 && d.spectral_abscissa <= d.abscissa_without_coupling);
    // Independent certificate: build -(I ⊗ L + blockdiag(K_i C_i) + gamma A ⊗ I) here.
    let n = 4;
    let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for (i, o) in d.observers.iter().enumerate() {
        let c = sensors(n, &o.sensors.iter().map(|s| s + 1).collect::<Vec<_>>());
        m.view_mut((i * n, i * n), (n, n))
            .copy_from(&-(&l + &o.k * c));
        for j in 0..2 {
            for k in 0..n {
                m[(i * n + k, j * n + k)] -= d.coupling * comm[(i, j)];
            }
        }
    }
    let eig = backend
        .eigen(&m, obsblock_linalg::EigenVectors::None)
        .unwrap();
    let abscissa = eig
        .values
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (abscissa - d.spectral_abscissa).abs() < 1e-8 && abscissa < -1e-3,
        "{abscissa}"
    );
    // A directed network is refused with the reason.
    let mut ld = l.clone();
    ld[(0, 1)] = 0.0;
    ld[(0, 0)] = 2.0;
    let e = distributed_consensus_observers(
        &backend,
        &ld,
        &[1, 2],
        &f2,
        None,
        &comm,
        &PlaceParams::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("symmetric L"), "{e}");
}

#[test]
fn consensus_nalgebra() {
    consensus_variant(Nalgebra);
}
#[test]
fn consensus_faer() {
    consensus_variant(Faer);
}
#[test]
fn centralized_nalgebra() {
    centralized(Nalgebra);
}
#[test]
fn centralized_faer() {
    centralized(Faer);
}
#[test]
fn distributed_nalgebra() {
    distributed(Nalgebra);
}
#[test]
fn distributed_faer() {
    distributed(Faer);
}
#[test]
fn default_poles_nalgebra() {
    default_poles_speed_up_the_slow_modes(Nalgebra);
}
#[test]
fn default_poles_faer() {
    default_poles_speed_up_the_slow_modes(Faer);
}
#[test]
fn local_failures_nalgebra() {
    unobservable_local_pair_is_named(Nalgebra);
}
#[test]
fn local_failures_faer() {
    unobservable_local_pair_is_named(Faer);
}
