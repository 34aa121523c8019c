//! The sparse path at a size the dense path does not touch in CI (10^4 nodes, in seconds), and
//! its typed errors: dense requests above the limit, too few actuators, modes that do not exist,
//! malformed plants, directed networks above the LU limit.

#![allow(clippy::unwrap_used)]

use obsblock_assign::Modes;
use obsblock_graph::generate::{erdos_renyi, watts_strogatz};
use obsblock_graph::{CsrMatrix, Rng};
use obsblock_sparse::{
    LuCost, SolverPath, SparseDesign, SparseError, SparseModeChoice, SparseParams, SparsePlant,
    closed_loop_spectrum, dense_laplacian,
};

#[test]
fn ten_thousand_nodes_state_and_output_feedback_certified() {
    let n = 10_000;
    let net = watts_strogatz(&mut Rng::seed_from_u64(42), n, 6, 0.1).unwrap();
    let sensors: Vec<usize> = (0..10).map(|i| 17 + i * 997).collect();
    let plant =
        SparsePlant::from_network(&net, &[5, 2500, 5000, 7500], &sensors, &[1234, 8765]).unwrap();
    let design = SparseDesign::new(plant, &SparseParams::default()).unwrap();
    assert_eq!(design.path, SolverPath::Krylov);
    assert!(
        design.modes.values[0].re.abs() < 1e-10,
        "consensus mode first"
    );
    assert!(design.lambda.re > 0.0);
    let sf = design.state_feedback().unwrap();
    assert_eq!((sf.gain.rows(), sf.gain.cols(), sf.gain.rank()), (4, n, 1));
    assert!(sf.certificate.passes(1e-10), "{:?}", sf.certificate);
    assert!(
        sf.certificate.open_loop_adversary_margin > 1e-6,
        "the mode was visible before"
    );
    // F2 v_i = 0 for the other computed modes: the gain leaves them alone.
    for c in 0..design.modes.len() {
        if c != design.index {
            let v: Vec<f64> = design.modes.right.column(c).iter().map(|z| z.re).collect();
            assert!(sf.gain.apply(&v).norm() < 1e-10 * sf.certificate.gain_norm);
        }
    }
    let of = design.output_feedback(None, 1e-10).unwrap();
    assert_eq!(of.f1.shape(), (4, 10));
    assert!(of.certificate.passes(1e-9), "{:?}", of.certificate);
}

#[test]
fn dense_requests_above_the_limit_are_typed_errors() {
    let n = 3000;
    let net = watts_strogatz(&mut Rng::seed_from_u64(1), n, 6, 0.1).unwrap();
    let plant = SparsePlant::from_network(&net, &[0, 1000, 2000], &[], &[500, 2500]).unwrap();
    let err = dense_laplacian(&plant, 2000).unwrap_err();
    assert!(matches!(
        err,
        SparseError::DenseTooLarge {
            n: 3000,
            limit: 2000,
            ..
        }
    ));
    assert!(err.to_string().contains("3000 x 3000"), "{err}");
    let design = SparseDesign::new(plant.clone(), &SparseParams::default()).unwrap();
    let sf = design.state_feedback().unwrap();
    assert!(matches!(
        closed_loop_spectrum(&plant, &sf.gain, 1000),
        Err(SparseError::DenseTooLarge { .. })
    ));
}

#[test]
fn closed_loop_spectrum_below_the_limit_keeps_every_computed_mode() {
    let n = 300;
    let net = watts_strogatz(&mut Rng::seed_from_u64(9), n, 6, 0.1).unwrap();
    let plant = SparsePlant::from_network(&net, &[0, 100, 200], &[], &[50, 250]).unwrap();
    let design = SparseDesign::new(plant.clone(), &SparseParams::default()).unwrap();
    let sf = design.state_feedback().unwrap();
    let spectrum = closed_loop_spectrum(&plant, &sf.gain, 1000).unwrap();
    for &z in &design.modes.values {
        let d = spectrum
            .iter()
            .map(|y| (y - z).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-8 * plant.scale(), "mode {z} moved by {d:e}");
    }
}

#[test]
fn bad_requests_are_typed_errors() {
    let n = 200;
    let net = watts_strogatz(&mut Rng::seed_from_u64(3), n, 6, 0.1).unwrap();
    // Two compromised nodes need three actuators for a real mode.
    let plant = SparsePlant::from_network(&net, &[0, 100], &[], &[50, 150]).unwrap();
    let err = SparseDesign::new(plant, &SparseParams::default()).unwrap_err();
    assert!(
        matches!(
            err,
            SparseError::Design(obsblock_assign::DesignError::TooFewActuators {
                have: 2,
                need: 3,
                ..
            })
        ),
        "{err:?}"
    );
    let plant = SparsePlant::from_network(&net, &[0, 100, 2], &[], &[50, 150]).unwrap();
    let params = SparseParams {
        mode: SparseModeChoice::Index(n),
        ..Default::default()
    };
    assert!(matches!(
        SparseDesign::new(plant, &params),
        Err(SparseError::NoSuchMode {
            index: 201,
            modes: 200
        })
    ));
    let err = SparsePlant::from_network(&net, &[0, 200], &[], &[5]).unwrap_err();
    assert!(
        err.to_string().contains("node 201 is out of range"),
        "{err}"
    );
    let err = SparsePlant::from_network(&net, &[0, 0], &[], &[5]).unwrap_err();
    assert!(err.to_string().contains("node 1 is listed twice"), "{err}");
    let bad = CsrMatrix::from_parts(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, f64::NAN]).unwrap();
    let err = SparsePlant::new(bad, vec![0], vec![], vec![1]).unwrap_err();
    assert!(err.to_string().contains("L(2, 2) is not finite"), "{err}");
}

#[test]
fn directed_networks_beyond_the_lu_limits_design_by_products_or_are_refused_by_the_lu_path() {
    let n = 400;
    let net = erdos_renyi(&mut Rng::seed_from_u64(4), n, 3 * n, true, true).unwrap();
    let plant = SparsePlant::from_network(&net, &[0, 100, 200], &[], &[50, 250]).unwrap();
    let cost = LuCost::estimate(&plant).unwrap();
    let reference = SparseDesign::new(
        plant.clone(),
        &SparseParams {
            path: SolverPath::Lu,
            ..Default::default()
        },
    )
    .unwrap();
    for (limits, why) in [
        (
            SparseParams {
                lu_node_limit: 300,
                ..Default::default()
            },
            "above the LU path's limit of 300",
        ),
        (
            SparseParams {
                lu_flop_limit: 0.5 * cost.flops,
                ..Default::default()
            },
            "lu_flop_limit",
        ),
    ] {
        // Asked for, the LU path fails before factoring, in words.
        let lu = SparseParams {
            path: SolverPath::Lu,
            ..limits.clone()
        };
        let err = SparseDesign::new(plant.clone(), &lu).unwrap_err();
        assert!(err.to_string().contains(why), "{err}");
        if why == "lu_flop_limit" {
            assert!(
                matches!(err, SparseError::FactorsTooCostly { flops, .. } if flops == cost.flops),
                "{err}"
            );
        }
        // Automatically, the design runs by products and finds the LU path's design.
        let d = SparseDesign::new(plant.clone(), &limits).unwrap();
        assert_eq!(d.path, SolverPath::Krylov);
        assert_eq!(d.index, reference.index);
        let e = (d.lambda - reference.lambda).norm() / reference.lambda.norm();
        assert!(e < 1e-12, "lambda_p differs by {e:e}");
        let e = (&d.step.vhat - &reference.step.vhat).norm();
        assert!(e < 1e-9, "vhat differs by {e:e}");
        assert!(d.state_feedback().unwrap().certificate.passes(1e-10));
        // A mode by value needs shift-invert, so it is refused beyond the limits.
        let by_value = SparseParams {
            mode: SparseModeChoice::Nearest(reference.lambda),
            ..limits
        };
        let err = SparseDesign::new(plant.clone(), &by_value).unwrap_err();
        assert!(err.to_string().contains(why), "{err}");
    }
    // Products alone cannot find a mode by value.
    let params = SparseParams {
        path: SolverPath::Krylov,
        mode: SparseModeChoice::Nearest(reference.lambda),
        ..Default::default()
    };
    let err = SparseDesign::new(plant, &params).unwrap_err();
    assert!(matches!(err, SparseError::Unsupported { .. }), "{err}");
    assert!(err.to_string().contains("by products"), "{err}");
}

#[test]
fn lu_cost_estimate_is_exact_on_a_path_and_grows_with_fill() {
    // A path's Laplacian is tridiagonal: no fill, 2n - 1 Cholesky entries, doubled for L and U.
    let n = 1000;
    let path = obsblock_graph::generate::path(n, false).unwrap();
    let plant = SparsePlant::from_network(&path, &[0], &[], &[n - 1]).unwrap();
    let cost = LuCost::estimate(&plant).unwrap();
    assert_eq!(cost.entries, 2.0 * (2 * n - 1) as f64);
    assert!(cost.flops < 10.0 * n as f64, "{cost:?}");
    // Random long-range links fill in: far more entries than the network has edges.
    let net = erdos_renyi(&mut Rng::seed_from_u64(4), n, 6 * n, true, true).unwrap();
    let plant = SparsePlant::from_network(&net, &[0], &[], &[n - 1]).unwrap();
    let random = LuCost::estimate(&plant).unwrap();
    assert!(random.entries > 20.0 * (6 * n) as f64, "{random:?}");
    assert!(random.flops > 1e3 * cost.flops);
}
