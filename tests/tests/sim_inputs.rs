//! Bad input to the simulation layer gives typed errors with useful messages, never a panic.

// Fixtures outside #[test] functions unwrap too: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::Nalgebra;
use obsblock_sim::{
    AdaptiveOptions, ClosedLoop, Controller, Gain, InitialState, LocalObserver, Network, SimError,
    TimeGrid, adversary_check, figures, simulate_adaptive, simulate_exact,
};

/// The path 1 - 2 - 3 with an actuator at node 1, a sensor at node 2, the adversary at node 3.
fn path() -> Network<DMatrix<f64>> {
    let l = DMatrix::from_row_slice(3, 3, &[1.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0]);
    Network::with_nodes(l, &[0], &[1], &[2]).unwrap()
}

fn grid() -> TimeGrid {
    TimeGrid::uniform(0.0, 1.0, 0.1).unwrap()
}

fn observer_loop() -> ClosedLoop<DMatrix<f64>> {
    let f2 = Gain::Dense(DMatrix::from_row_slice(1, 3, &[0.5, 0.2, 0.1]));
    let k = DMatrix::from_column_slice(3, 1, &[1.0, 2.0, 1.0]);
    ClosedLoop::new(path(), Controller::ObserverBased { f2, k }).unwrap()
}

#[test]
fn wrong_initial_state_length() {
    let cl = observer_loop();
    let init = InitialState::new(DVector::from_vec(vec![1.0, 2.0]));
    let e = simulate_exact(&Nalgebra, &cl, &init, &grid()).unwrap_err();
    assert_eq!(
        e,
        SimError::InitialStateLength {
            expected: 3,
            found: 2
        }
    );
    assert!(
        e.to_string()
            .contains("2 entries but the network has 3 nodes"),
        "{e}"
    );
    let e = simulate_adaptive(&cl, &init, &grid(), &AdaptiveOptions::default()).unwrap_err();
    assert_eq!(
        e,
        SimError::InitialStateLength {
            expected: 3,
            found: 2
        }
    );
}

#[test]
fn non_finite_values() {
    let cl = observer_loop();
    let init = InitialState::new(DVector::from_vec(vec![1.0, f64::NAN, 0.0]));
    let e = simulate_exact(&Nalgebra, &cl, &init, &grid()).unwrap_err();
    assert!(
        matches!(&e, SimError::NonFinite { what, at } if what == "x(0)" && at == "entry 2"),
        "{e:?}"
    );
    let init = InitialState::new(DVector::zeros(3)).with_estimates(vec![DVector::from_vec(vec![
        0.0,
        0.0,
        f64::INFINITY,
    ])]);
    let e = simulate_exact(&Nalgebra, &cl, &init, &grid()).unwrap_err();
    assert!(
        e.to_string().contains("observer 1") && e.to_string().contains("entry 3"),
        "{e}"
    );
    let bad = Gain::Dense(DMatrix::from_row_slice(1, 3, &[0.5, f64::NAN, 0.1]));
    let e = ClosedLoop::new(path(), Controller::StateFeedback { f2: bad }).unwrap_err();
    assert!(e.to_string().contains("row 1, column 2"), "{e}");
}

#[test]
fn bad_steps_and_spans() {
    for dt in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(
                TimeGrid::uniform(0.0, 1.0, dt),
                Err(SimError::InvalidStep { .. })
            ),
            "dt = {dt}"
        );
    }
    for (start, end) in [(1.0, 0.5), (1.0, 1.0), (0.0, f64::NAN)] {
        let e = TimeGrid::uniform(start, end, 0.1).unwrap_err();
        assert!(
            matches!(e, SimError::InvalidTimeSpan { .. }),
            "{start} {end}"
        );
        assert!(e.to_string().contains("end after it starts"));
    }
    assert!(matches!(
        TimeGrid::uniform(0.0, 1e12, 1e-3),
        Err(SimError::GridSize { .. })
    ));
    assert_eq!(
        TimeGrid::from_times(vec![0.0, 1.0, 1.0]).unwrap_err(),
        SimError::NonIncreasingTimes { sample: 3 }
    );
    assert!(matches!(
        TimeGrid::from_times(vec![]),
        Err(SimError::GridSize { .. })
    ));
    // A grid that does not divide evenly ends on a short step at the end time.
    let g = TimeGrid::uniform(0.0, 1.0, 0.3).unwrap();
    assert_eq!(g.len(), 5);
    assert_eq!(g.end(), 1.0);
}

#[test]
fn dimension_mismatches() {
    let l = DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0]);
    let e = Network::new(
        l.clone(),
        DMatrix::zeros(3, 1),
        DMatrix::zeros(1, 2),
        DMatrix::zeros(1, 2),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("input matrix B: expected 2 x 1, found 3 x 1"),
        "{e}"
    );
    let e = Network::with_nodes(l, &[0], &[5], &[1]).unwrap_err();
    assert!(e.to_string().contains("node 6"), "{e}");
    let wrong_f1 = Controller::OutputFeedback {
        f1: DMatrix::zeros(2, 1),
    };
    assert!(matches!(
        ClosedLoop::new(path(), wrong_f1),
        Err(SimError::DimensionMismatch { .. })
    ));
    let f2 = Gain::Dense(DMatrix::zeros(1, 3));
    let wrong_k = Controller::ObserverBased {
        f2: f2.clone(),
        k: DMatrix::zeros(3, 2),
    };
    let e = ClosedLoop::new(path(), wrong_k).unwrap_err();
    assert!(
        e.to_string()
            .contains("observer gain K: expected 3 x 1, found 3 x 2"),
        "{e}"
    );
    let two = vec![
        LocalObserver {
            c_o: DMatrix::zeros(1, 3),
            k: DMatrix::zeros(3, 1)
        };
        2
    ];
    let e = ClosedLoop::new(path(), Controller::Distributed { f2, observers: two }).unwrap_err();
    assert!(e.to_string().contains("one observer per input (1)"), "{e}");
    let cl = observer_loop();
    let init = InitialState::new(DVector::zeros(3)).with_estimates(vec![DVector::zeros(3); 2]);
    assert_eq!(
        simulate_exact(&Nalgebra, &cl, &init, &grid()).unwrap_err(),
        SimError::EstimateCount {
            expected: 1,
            found: 2
        }
    );
    let init = InitialState::new(DVector::zeros(3)).with_estimates(vec![DVector::zeros(4)]);
    assert_eq!(
        simulate_exact(&Nalgebra, &cl, &init, &grid()).unwrap_err(),
        SimError::EstimateLength {
            observer: 1,
            expected: 3,
            found: 4
        }
    );
}

#[test]
fn degenerate_rank_one_gain_and_adversary_inputs() {
    let g = DVector::from_vec(vec![1.0]);
    let w = DVector::from_vec(vec![1.0, -1.0, 0.0]);
    let vhat = DVector::from_vec(vec![1.0, 1.0, 5.0]);
    assert!(matches!(
        Gain::rank_one(&g, &w, &vhat),
        Err(SimError::DegenerateRankOne { .. })
    ));
    let cl = observer_loop();
    let init = InitialState::new(DVector::from_element(3, 1.0));
    assert!(matches!(
        adversary_check(&Nalgebra, &cl, &init, &DVector::zeros(2), &grid()),
        Err(SimError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        adversary_check(&Nalgebra, &cl, &init, &DVector::zeros(3), &grid()),
        Err(SimError::InvalidOption { .. })
    ));
}

#[test]
fn unstable_loops_and_wrong_figures_are_reported() {
    // A "Laplacian" with the wrong sign grows like e^(1000 t): the exponential overflows.
    let l = DMatrix::from_diagonal(&DVector::from_element(2, -1000.0));
    let cl = ClosedLoop::new(
        Network::with_nodes(l, &[0], &[0], &[1]).unwrap(),
        Controller::Open,
    )
    .unwrap();
    let init = InitialState::new(DVector::from_element(2, 1.0));
    let e = simulate_exact(
        &Nalgebra,
        &cl,
        &init,
        &TimeGrid::uniform(0.0, 2.0, 1.0).unwrap(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            SimError::ExponentialOverflow { .. } | SimError::Diverged { .. }
        ),
        "{e:?}"
    );
    let trace = simulate_exact(
        &Nalgebra,
        &cl,
        &init,
        &TimeGrid::uniform(0.0, 0.1, 0.05).unwrap(),
    )
    .unwrap();
    assert!(matches!(
        figures::estimation_error_figure(&trace),
        Err(SimError::WrongLoop { .. })
    ));
    // The adaptive integrator gives up with a typed error rather than looping forever.
    let opts = AdaptiveOptions {
        max_steps: 50,
        ..AdaptiveOptions::default()
    };
    let e = simulate_adaptive(
        &cl,
        &init,
        &TimeGrid::uniform(0.0, 10.0, 1.0).unwrap(),
        &opts,
    )
    .unwrap_err();
    assert!(
        matches!(e, SimError::TooManySteps { .. } | SimError::Diverged { .. }),
        "{e:?}"
    );
}
