//! Sparse closed loops: the operator form agrees with the dense block matrix for every approach,
//! the adaptive Dormand–Prince integration agrees with exact propagation within its tolerance, and
//! a rank-one blocking gain keeps the blocked direction invisible at the compromised nodes.

// Fixtures outside #[test] functions unwrap too: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use nalgebra::{DMatrix, DVector};
use obsblock_graph::Rng;
use obsblock_graph::generate::watts_strogatz;
use obsblock_linalg::{Backend, Nalgebra, RankTolerance};
use obsblock_sim::{
    AdaptiveOptions, ClosedLoop, CompactCsr, Controller, Gain, InitialState, LinearOperator,
    LocalObserver, Network, Record, TimeGrid, adversary_check, adversary_check_adaptive, selector,
    simulate_adaptive, simulate_exact,
};

/// A seeded Watts–Strogatz network's Laplacian, dense and compact sparse.
fn network(n: usize, seed: u64) -> (DMatrix<f64>, CompactCsr) {
    let net = watts_strogatz(&mut Rng::seed_from_u64(seed), n, 6, 0.1).unwrap();
    let csr = CompactCsr::from_graph(&net.laplacian_csr()).unwrap();
    (net.laplacian(), csr)
}

/// Deterministic values in [-1, 1).
fn values(len: usize, seed: u64) -> Vec<f64> {
    let mut rng = Rng::seed_from_u64(seed);
    (0..len).map(|_| rng.uniform(-1.0, 1.0)).collect()
}

/// Every kind of controller on a network with actuators {1, 2, 3}, sensors {1, 5, 9, 13},
/// compromised {20, 21}. The observer gains `K = 2 C^T` keep `L + K C` symmetric positive
/// definite, so the loops are not stiff.
fn controllers(n: usize) -> Vec<Controller> {
    let sensors = [0, 4, 8, 12];
    let c = selector(n, &sensors).unwrap();
    let f2_dense = DMatrix::from_vec(3, n, values(3 * n, 7)) * 0.1;
    let g = DVector::from_vec(vec![0.5, -0.3, 0.2]);
    let w = DVector::from_element(n, 1.0);
    let vhat = DVector::from_vec(values(n, 9)).add_scalar(1.0);
    let f2 = Gain::rank_one(&g, &w, &vhat).unwrap();
    let observers = (0..3)
        .map(|i| {
            let ci = selector(n, &[i, sensors[i]]).unwrap();
            LocalObserver {
                k: ci.transpose() * 2.0,
                c_o: ci,
            }
        })
        .collect();
    vec![
        Controller::Open,
        Controller::OutputFeedback {
            f1: DMatrix::from_vec(3, 4, values(12, 3)),
        },
        Controller::StateFeedback {
            f2: Gain::Dense(f2_dense.clone()),
        },
        Controller::StateFeedback { f2: f2.clone() },
        Controller::ObserverBased {
            f2: f2.clone(),
            k: c.transpose() * 2.0,
        },
        Controller::Distributed {
            f2: Gain::Dense(f2_dense),
            observers,
        },
    ]
}

#[test]
fn operator_form_equals_dense_block_matrix() {
    let n = 40;
    let (dense, csr) = network(n, 11);
    for ctrl in controllers(n) {
        let kind = ctrl.kind();
        let dn = Network::with_nodes(dense.clone(), &[0, 1, 2], &[0, 4, 8, 12], &[19, 20]).unwrap();
        let sn = Network::with_nodes(csr.clone(), &[0, 1, 2], &[0, 4, 8, 12], &[19, 20]).unwrap();
        let dense_loop = ClosedLoop::new(dn, ctrl.clone()).unwrap();
        let sparse_loop = ClosedLoop::new(sn, ctrl).unwrap();
        let a = dense_loop.dense_matrix();
        // The operator applied to the unit vectors, against the assembled matrix.
        let b = sparse_loop.to_dense();
        let err = (&a - &b).amax() / a.amax();
        assert!(err < 1e-15, "{kind}: {err:e}");
    }
}

#[test]
fn adaptive_integration_meets_its_tolerance() {
    let n = 300;
    let (dense, csr) = network(n, 5);
    let grid = TimeGrid::uniform(0.0, 5.0, 0.25).unwrap();
    let x0 = InitialState::new(DVector::from_vec(values(n, 1)));
    for ctrl in controllers(n) {
        let kind = ctrl.kind();
        let dn = Network::with_nodes(dense.clone(), &[0, 1, 2], &[0, 4, 8, 12], &[19, 20]).unwrap();
        let sn = Network::with_nodes(csr.clone(), &[0, 1, 2], &[0, 4, 8, 12], &[19, 20]).unwrap();
        let exact = simulate_exact(
            &Nalgebra,
            &ClosedLoop::new(dn, ctrl.clone()).unwrap(),
            &x0,
            &grid,
        )
        .unwrap();
        let sparse_loop = ClosedLoop::new(sn, ctrl).unwrap();
        let mut errors = Vec::new();
        for rtol in [1e-5, 1e-8, 1e-11] {
            let opts = AdaptiveOptions {
                rtol,
                atol: rtol * 1e-2,
                ..AdaptiveOptions::default()
            };
            let (trace, stats) = simulate_adaptive(&sparse_loop, &x0, &grid, &opts).unwrap();
            let mut err = (&trace.states - &exact.states).amax() / exact.states.amax();
            for (a, b) in trace.errors.iter().zip(&exact.errors) {
                err = err.max((a - b).amax() / b.amax());
            }
            assert!(
                err < 100.0 * rtol,
                "{kind}, rtol {rtol}: error {err:e} after {} steps",
                stats.accepted
            );
            assert_eq!(
                stats.applications,
                6 * (stats.accepted + stats.rejected) + 2
            );
            errors.push(err);
        }
        assert!(errors[2] < errors[0] * 1e-3, "{kind}: {errors:?}");
    }
}

#[test]
fn outputs_only_record_keeps_norms_inputs_and_outputs() {
    let n = 200;
    let (_, csr) = network(n, 2);
    let ctrl = controllers(n).swap_remove(4);
    let cl = ClosedLoop::new(
        Network::with_nodes(csr, &[0, 1, 2], &[0, 4, 8, 12], &[19, 20]).unwrap(),
        ctrl,
    )
    .unwrap();
    let x0 = InitialState::new(DVector::from_element(n, 1.0));
    let grid = TimeGrid::uniform(0.0, 2.0, 0.5).unwrap();
    let full = simulate_adaptive(&cl, &x0, &grid, &AdaptiveOptions::default())
        .unwrap()
        .0;
    let opts = AdaptiveOptions {
        record: Record::Outputs,
        ..AdaptiveOptions::default()
    };
    let small = simulate_adaptive(&cl, &x0, &grid, &opts).unwrap().0;
    assert_eq!(small.states.nrows(), 0);
    assert!(small.errors.iter().all(|e| e.nrows() == 0));
    assert_eq!(small.error_norms, full.error_norms);
    assert_eq!(small.adversary_outputs, full.adversary_outputs);
    assert!(small.estimates(0).is_none());
    assert!(small.to_csv().starts_with("t,u1,u2,u3,yO1,"));
}

/// A blocking design by hand on a 60-node network (actuators 1-3, sensors 1 and 11, compromised
/// 41 and 51): the dense and sparse loops closed by the rank-one gain, `vhat`, and `lambda_p`.
///
/// For symmetric L with eigenpair (lambda_p, v_p): any vhat with (L - lambda_p I) vhat + B g = 0
/// and C_A vhat = 0 gives the blocking gain F2 = g v_p^T / (v_p^T vhat).
fn blocking_loops() -> (
    ClosedLoop<DMatrix<f64>>,
    ClosedLoop<CompactCsr>,
    DVector<f64>,
    f64,
) {
    let n = 60;
    let (dense, csr) = network(n, 21);
    let (actuators, compromised) = ([0, 1, 2], [40, 50]);
    let eig = Nalgebra.symmetric_eigen(&dense, true).unwrap();
    let p = 3;
    let (lambda, v_p) = (eig.values[p], eig.vectors.unwrap().column(p).into_owned());
    // Unknowns: vhat at the non-compromised nodes and g; the null space of [(L - lambda I)[:, free], B].
    let free: Vec<usize> = (0..n).filter(|i| !compromised.contains(i)).collect();
    let mut s = DMatrix::zeros(n, free.len() + actuators.len());
    for (c, &j) in free.iter().enumerate() {
        for i in 0..n {
            s[(i, c)] = dense[(i, j)] - if i == j { lambda } else { 0.0 };
        }
    }
    for (c, &r) in actuators.iter().enumerate() {
        s[(r, free.len() + c)] = 1.0;
    }
    let ns = Nalgebra
        .null_space_real(&s, RankTolerance::Default)
        .unwrap();
    assert!(ns.basis.ncols() >= 1);
    let h = ns.basis.column(0);
    let mut vhat = DVector::zeros(n);
    for (c, &j) in free.iter().enumerate() {
        vhat[j] = h[c];
    }
    let g = h.rows(free.len(), actuators.len()).into_owned();
    let f2 = Gain::rank_one(&g, &v_p, &vhat).unwrap();
    let ctrl = Controller::StateFeedback { f2 };
    let sparse = Network::with_nodes(csr, &actuators, &[0, 10], &compromised).unwrap();
    let dense = Network::with_nodes(dense, &actuators, &[0, 10], &compromised).unwrap();
    let sparse = ClosedLoop::new(sparse, ctrl.clone()).unwrap();
    let dense = ClosedLoop::new(dense, ctrl).unwrap();
    (dense, sparse, vhat, lambda)
}

#[test]
fn rank_one_blocking_gain_hides_the_blocked_direction() {
    let (_, cl, vhat, lambda) = blocking_loops();
    // From vhat itself: the state stays along vhat, y_A stays at rounding level for all time.
    let grid = TimeGrid::uniform(0.0, 20.0, 0.5).unwrap();
    let opts = AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-14,
        ..AdaptiveOptions::default()
    };
    let (trace, _) =
        simulate_adaptive(&cl, &InitialState::new(vhat.clone()), &grid, &opts).unwrap();
    let y_a = trace.adversary_outputs.amax();
    assert!(y_a < 1e-13 * trace.states.amax(), "y_A reached {y_a:e}");
    let want = &vhat * (-lambda * 20.0).exp();
    let last = trace.state(grid.len() - 1).unwrap();
    assert!((last - &want).norm() < 1e-8 * vhat.norm());
    // Without the controller the same state reaches the compromised nodes.
    let open = cl.with_controller(Controller::Open).unwrap();
    let (trace, _) =
        simulate_adaptive(&open, &InitialState::new(vhat.clone()), &grid, &opts).unwrap();
    assert!(trace.adversary_outputs.amax() > 1e-3 * vhat.amax());
}

#[test]
fn adaptive_adversary_check_agrees_with_exact_propagation() {
    let (dense, sparse, vhat, _) = blocking_loops();
    let n = vhat.len();
    let x0 = InitialState::new(DVector::from_fn(n, |i, _| (i + 1) as f64));
    let grid = TimeGrid::uniform(0.0, 5.0, 0.05).unwrap();
    let exact = adversary_check(&Nalgebra, &dense, &x0, &vhat, &grid).unwrap();
    let opts = AdaptiveOptions {
        rtol: 1e-9,
        atol: 1e-9,
        record: Record::Nodes(vec![40, 0]),
        ..AdaptiveOptions::default()
    };
    let (adaptive, stats) = adversary_check_adaptive(&sparse, &x0, &vhat, &grid, &opts).unwrap();
    // Both pairs of runs share their steps: the closed-loop difference is at rounding level,
    // far below the integrator's tolerance, as with exact propagation.
    assert!(
        exact.adversary_difference < 1e-12,
        "{:e}",
        exact.adversary_difference
    );
    assert!(
        adaptive.adversary_difference < 1e-12,
        "{:e}",
        adaptive.adversary_difference
    );
    assert_eq!(adaptive.shift, exact.shift);
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs();
    assert!(close(
        adaptive.open_loop_difference,
        exact.open_loop_difference,
        1e-6
    ));
    assert!(close(
        adaptive.operator_difference,
        exact.operator_difference,
        1e-6
    ));
    // Over the integrator's steps rather than the samples: the maxima fall between them.
    assert!(
        close(adaptive.state_difference, exact.state_difference, 1e-3),
        "{} {}",
        adaptive.state_difference,
        exact.state_difference
    );
    let run = &adaptive.closed[0];
    assert_eq!(run.state_nodes, vec![0, 40]);
    let want = exact.closed[0].states.select_rows(&[0, 40]);
    assert!((&run.states - &want).amax() < 1e-7 * want.amax());
    assert!(stats.accepted > 0 && stats.applications >= 6 * stats.accepted);
    // Loops with observers are stiff for the explicit method: refused in words.
    let f2 = Gain::Dense(DMatrix::zeros(3, n));
    let k = DMatrix::from_element(n, 2, 0.1);
    let observed = sparse
        .with_controller(Controller::ObserverBased { f2, k })
        .unwrap();
    let e = adversary_check_adaptive(&observed, &x0, &vhat, &grid, &opts).unwrap_err();
    assert!(e.to_string().contains("exact propagation"), "{e}");
}

#[test]
fn recorded_nodes_are_sampled_without_the_whole_state() {
    let n = 200;
    let (_, csr) = network(n, 5);
    let x0 = InitialState::new(DVector::from_vec(values(n, 13)));
    let grid = TimeGrid::uniform(0.0, 3.0, 0.07).unwrap();
    let nodes = Record::Nodes(vec![30, 3, 5, 3]);
    // Open, output feedback, dense and low-rank state feedback: the loops without observers.
    for ctrl in controllers(n).into_iter().take(4) {
        let kind = ctrl.kind();
        let net = Network::with_nodes(csr.clone(), &[0, 1, 2], &[0, 4, 8, 12], &[19, 20]).unwrap();
        let cl = ClosedLoop::new(net, ctrl).unwrap();
        let full = simulate_adaptive(&cl, &x0, &grid, &AdaptiveOptions::default())
            .unwrap()
            .0;
        let opts = AdaptiveOptions {
            record: nodes.clone(),
            ..AdaptiveOptions::default()
        };
        let few = simulate_adaptive(&cl, &x0, &grid, &opts).unwrap().0;
        assert_eq!(few.state_nodes, vec![3, 5, 30], "{kind}");
        let same = |a: &DMatrix<f64>, b: &DMatrix<f64>| {
            a.shape() == b.shape() && (a - b).amax() <= 1e-12 * b.amax().max(1.0)
        };
        assert!(
            same(&few.states, &full.states.select_rows(&[3, 5, 30])),
            "{kind}"
        );
        assert!(same(&few.inputs, &full.inputs), "{kind}");
        assert!(
            same(&few.operator_outputs, &full.operator_outputs),
            "{kind}"
        );
        assert!(
            same(&few.adversary_outputs, &full.adversary_outputs),
            "{kind}"
        );
        assert!(!few.has_all_states() && few.state(0).is_none());
        assert!(
            few.to_csv().starts_with("t,x4,x6,x31,u1,u2,u3,yO1,"),
            "{kind}"
        );
        assert_eq!(few.to_json()["state_nodes"], serde_json::json!([4, 6, 31]));
    }
    let cl = ClosedLoop::new(
        Network::with_nodes(csr, &[0], &[], &[1]).unwrap(),
        Controller::Open,
    )
    .unwrap();
    let opts = AdaptiveOptions {
        record: Record::Nodes(vec![n]),
        ..AdaptiveOptions::default()
    };
    let e = simulate_adaptive(&cl, &x0, &grid, &opts).unwrap_err();
    assert!(e.to_string().contains(&format!("node {}", n + 1)), "{e}");
}
