//! The paper's Section IV on both backends: published Lambda_D, vhat, F1 and F2 to printed
//! precision (F2(1,1) per the erratum), and the Corollary 2 failure with sensors {6, 7, 8}.

#![allow(clippy::unwrap_used)]

use obsblock_assign::{
    BlockingDesign, BlockingKind, DesignParams, InfeasibilityKind, ModeChoice,
    OutputFeedbackOutcome, OutputFeedbackParams, Plant,
};
use obsblock_graph::Scenario;
use obsblock_linalg::{Backend, C64, Nalgebra};

const PRINTED: f64 = 5e-5;
const VHAT: [f64; 11] = [
    0.6389, -0.7006, -0.25, 0.1388, -0.1388, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
];
const F1: [[f64; 5]; 2] = [
    [11.7216, 14.412, -16.6171, -26.6513, 17.1349],
    [-9.7809, -12.026, 13.866, 22.2389, -14.298],
];
/// Row 1 entry 1 corrected from the printed 0.8873 (erratum: F2 has rank one).
const F2: [[f64; 11]; 2] = [
    [
        0.8773, 1.0513, 0.8428, 0.7033, 0.6067, 0.2503, -0.6088, -0.8012, -0.8347, -0.9287, -1.1584,
    ],
    [
        -0.732, -0.8773, -0.7033, -0.5869, -0.5063, -0.2089, 0.508, 0.6685, 0.6965, 0.7749, 0.9667,
    ],
];

fn plant(sensors: &[usize]) -> Plant {
    // The paper's network, shipped once as the graph crate's built-in scenario.
    let net = Scenario::builtin("paper").unwrap().network().clone();
    Plant::new(
        net.laplacian(),
        vec![0, 1],
        sensors.iter().map(|s| s - 1).collect(),
        vec![6, 8, 9, 10],
    )
    .unwrap()
}

fn params(lambda_d: Option<Vec<f64>>) -> DesignParams {
    DesignParams {
        mode: ModeChoice::Nearest(C64::new(0.1983, 0.0)),
        output_feedback: OutputFeedbackParams {
            lambda_d: lambda_d.map(|v| v.into_iter().map(|x| C64::new(x, 0.0)).collect()),
            ..Default::default()
        },
        ..Default::default()
    }
}

fn output_feedback_case<B: Backend>(backend: B) {
    let params = params(Some(vec![0.0, 0.1983, 0.6616, 0.8536, 1.2169]));
    let design = BlockingDesign::new(&backend, plant(&[4, 5, 6, 7, 8]), &params).unwrap();
    assert!((design.mode.lambda.re - 0.1983).abs() < PRINTED);
    assert!(matches!(
        design.mode.blocking.kind,
        BlockingKind::Cutset { .. }
    ));
    assert_eq!(design.mode.blocking.nodes, vec![5]);
    for (k, &x) in VHAT.iter().enumerate() {
        assert!(
            (design.mode.step.vhat[k].re - x).abs() < PRINTED,
            "vhat[{k}] = {}",
            design.mode.step.vhat[k]
        );
    }
    let OutputFeedbackOutcome::Designed(of, verifications) =
        design.output_feedback(&backend, &params).unwrap()
    else {
        panic!("output feedback must succeed with sensors {{4,5,6,7,8}}");
    };
    let [verification] = verifications.as_slice() else {
        panic!("one blocked mode has one verification");
    };
    for (j, row) in F1.iter().enumerate() {
        for (c, &x) in row.iter().enumerate() {
            assert!(
                (of.f1[(j, c)] - x).abs() < PRINTED * x.abs().max(1.0),
                "F1({j},{c}) = {}",
                of.f1[(j, c)]
            );
        }
    }
    // Independent checks: Lambda_D kept (eigenvector residuals and the closed-loop spectrum), mode hidden.
    assert!(
        verification.max_kept_residual < 1e-12,
        "{}",
        verification.max_kept_residual
    );
    assert!(verification.max_eigenvalue_error.unwrap() < 1e-10);
    assert!(verification.adversary_residual < 1e-12);
    assert!(verification.pbh_blocked.unwrap() < 1e-12);
    assert!(
        verification.pbh_other_modes.unwrap().0 > 1e-6,
        "only the chosen mode is blocked"
    );
    assert!(
        verification.open_loop_adversary_margin > 1e-3,
        "the mode was visible before"
    );
}

fn observer_case<B: Backend>(backend: B) {
    let params = params(None);
    let design = BlockingDesign::new(&backend, plant(&[6, 7, 8]), &params).unwrap();
    let sf = design.state_feedback(&backend, &params).unwrap();
    for (j, row) in F2.iter().enumerate() {
        for (c, &x) in row.iter().enumerate() {
            assert!(
                (sf.gain.f2[(j, c)] - x).abs() < PRINTED,
                "F2({j},{c}) = {}",
                sf.gain.f2[(j, c)]
            );
        }
    }
    let v = &sf.verification;
    assert!(v.max_kept_residual < 1e-12);
    assert!(
        v.max_eigenvalue_error.unwrap() < 1e-10,
        "all 11 eigenvalues kept"
    );
    assert_eq!(v.closed_loop_eigenvalues.as_ref().unwrap().len(), 11);
    assert!(v.adversary_residual < 1e-12 && v.pbh_blocked.unwrap() < 1e-12);
    assert!(v.stability.unwrap().stable);
    match design.output_feedback(&backend, &params).unwrap() {
        OutputFeedbackOutcome::Infeasible(why) => {
            assert!(matches!(
                why.kind,
                InfeasibilityKind::SensorsMissBlockedEigenvector { .. }
            ));
            assert!(
                why.explanation.contains("Corollary 2"),
                "{}",
                why.explanation
            );
        }
        OutputFeedbackOutcome::Designed(..) => {
            panic!("Algorithm 1 must fail with sensors {{6,7,8}}")
        }
    }
}

#[test]
fn output_feedback_nalgebra() {
    output_feedback_case(Nalgebra);
}

#[test]
fn observer_based_nalgebra() {
    observer_case(Nalgebra);
}

#[cfg(feature = "faer")]
#[test]
fn output_feedback_faer() {
    output_feedback_case(obsblock_linalg::Faer);
}

#[cfg(feature = "faer")]
#[test]
fn observer_based_faer() {
    observer_case(obsblock_linalg::Faer);
}
