//! Property tests over 200 seeded random networks (directed and undirected, weighted, 5 to 60
//! nodes, random roles) on both backends: every returned design verifies, or the error returned
//! names a condition that truly fails.

#![allow(clippy::unwrap_used)]

use obsblock_assign::Modes;
use obsblock_assign::{
    BlockingDesign, BlockingKind, DesignError, DesignParams, GainFormula, InfeasibilityKind,
    ModeChoice, NullSpaceMethod, OutputFeedbackOutcome, Plant,
};
use obsblock_graph::Rng;
use obsblock_graph::generate::{
    RoleOverlap, barabasi_albert, erdos_renyi, random_roles, random_weights, watts_strogatz,
};
use obsblock_linalg::{Backend, Nalgebra};

const CASES: u64 = 200;

struct Case {
    plant: Plant,
    params: DesignParams,
    directed: bool,
}

fn random_case(seed: u64) -> Case {
    let mut rng = Rng::seed_from_u64(seed);
    let n = 5 + rng.index(56);
    let directed = rng.index(3) == 0;
    let net = match rng.index(4) {
        0 | 1 => {
            let max_edges = n * (n - 1) / if directed { 1 } else { 2 };
            let edges = (n + rng.index(2 * n)).min(max_edges);
            erdos_renyi(&mut rng, n, edges, directed, true).unwrap()
        }
        2 => watts_strogatz(&mut rng, n, 4.min(2 * ((n - 1) / 2)).max(2), 0.2).unwrap(),
        _ => barabasi_albert(&mut rng, n, 2.min(n - 1)).unwrap(),
    };
    let directed = net.is_directed();
    let net = if rng.index(2) == 0 {
        random_weights(&mut rng, &net, 0.5, 2.0).unwrap()
    } else {
        net
    };
    let q = 1 + rng.index(4.min(n - 2));
    let m = 1 + rng.index(3.min(n - q));
    let h = 1 + rng.index(6.min(n));
    let roles = random_roles(&mut rng, &net, q, h, m, RoleOverlap::SensorsAnywhere).unwrap();
    let plant = Plant::new(
        net.laplacian(),
        roles.actuators().to_vec(),
        roles.sensors().to_vec(),
        roles.compromised().to_vec(),
    )
    .unwrap();
    let mode = if rng.index(2) == 0 {
        ModeChoice::Index(rng.index(n))
    } else {
        ModeChoice::SmallestGain
    };
    Case {
        plant,
        params: DesignParams {
            mode,
            ..Default::default()
        },
        directed,
    }
}

/// Eigenvalue condition number `||w|| ||v|| / |w^T v|` of mode `i`.
fn kappa(design: &BlockingDesign, i: usize) -> f64 {
    let (v, w) = (
        design.spectrum.right_vector(i),
        design.spectrum.left_vector(i),
    );
    v.norm() * w.norm() / w.dot(&v).norm()
}

/// Check that an error's condition truly fails.
fn check_error(seed: u64, case: &Case, e: &DesignError) {
    match e {
        DesignError::ModeNotSimple { gap, tolerance, .. } => assert!(gap < tolerance),
        DesignError::Uncontrollable {
            margin, tolerance, ..
        } => assert!(margin <= tolerance),
        DesignError::TooFewActuators {
            have,
            need,
            cutset_would_need,
            ..
        } => {
            assert!(have < need);
            if let Some(k) = cutset_would_need {
                assert!(
                    have < k
                        || matches!(
                            case.params.blocking,
                            obsblock_assign::BlockingRule::Compromised
                        )
                );
            }
        }
        DesignError::ModeInSubnetwork {
            distance,
            tolerance,
            ..
        } => assert!(distance <= tolerance),
        DesignError::NoBlockingDirection { sigma_min, .. } => assert!(*sigma_min <= 1.0),
        DesignError::DegenerateEigenvector { overlap, .. } => assert!(*overlap < 1e-10),
        DesignError::NoCutset { .. } => {}
        other => panic!("seed {seed}: unexpected error: {other}"),
    }
}

#[derive(Default)]
struct Tally {
    designed_state: usize,
    complex_state: usize,
    designed_output: usize,
    infeasible_output: usize,
    errors: usize,
}

fn run_case<B: Backend>(
    backend: &B,
    seed: u64,
    tally: &mut Tally,
) -> Option<nalgebra::DMatrix<f64>> {
    let case = random_case(seed);
    let scale = case.plant.scale();
    let design = match BlockingDesign::new(backend, case.plant.clone(), &case.params) {
        Ok(d) => d,
        Err(e) => {
            check_error(seed, &case, &e);
            tally.errors += 1;
            return None;
        }
    };
    let p = design.mode.index;
    let step = &design.mode.step;
    assert!(
        step.residual < 1e-10,
        "seed {seed}: null-space residual {}",
        step.residual
    );
    assert!(
        step.blocking_residual < 1e-9,
        "seed {seed}: vhat on the blocking set {}",
        step.blocking_residual
    );
    if let BlockingKind::Cutset {
        compromised_side, ..
    } = &design.mode.blocking.kind
    {
        assert!(
            compromised_side.iter().all(|&k| step.vhat[k].norm() < 1e-7),
            "seed {seed}: V_2 not blocked"
        );
    }
    let kappa_max = (0..design.spectrum.len())
        .map(|i| kappa(&design, i))
        .fold(1.0, f64::max);
    let mut f2 = None;
    match design.state_feedback(backend, &case.params) {
        Ok(sf) => {
            tally.designed_state += 1;
            if design.mode.lambda.im != 0.0 {
                tally.complex_state += 1;
                assert_eq!(
                    sf.gain.rank(),
                    2,
                    "seed {seed}: a complex pair needs a rank-two F2"
                );
                assert!(
                    sf.gain.imaginary_residual < 1e-10,
                    "seed {seed}: F2 is not real"
                );
            }
            let v = &sf.verification;
            let gain = 1.0 + sf.gain.gain_norm() / scale;
            assert!(
                v.max_kept_residual < 1e-10 * gain,
                "seed {seed}: kept residual {}",
                v.max_kept_residual
            );
            assert!(
                v.blocked_residual < 1e-10 * gain,
                "seed {seed}: blocked residual {}",
                v.blocked_residual
            );
            assert!(
                v.adversary_residual < 1e-8,
                "seed {seed}: C_A vhat = {}",
                v.adversary_residual
            );
            assert!(
                v.pbh_blocked.unwrap() < 1e-8 * gain,
                "seed {seed}: PBH margin {:?}",
                v.pbh_blocked
            );
            let eig_tol = 1e-8 * kappa_max * gain;
            assert!(
                v.max_eigenvalue_error.unwrap() < eig_tol,
                "seed {seed}: eigenvalue error {:?} > {eig_tol}",
                v.max_eigenvalue_error
            );
            // The full formula agrees with the low-rank one (when the modal matrix is well conditioned).
            if !case.directed {
                let full = design
                    .state_feedback(
                        backend,
                        &DesignParams {
                            formula: GainFormula::Full,
                            ..case.params.clone()
                        },
                    )
                    .unwrap();
                let diff = (&full.gain.f2 - &sf.gain.f2).norm();
                assert!(
                    diff < 1e-8 * (1.0 + sf.gain.gain_norm()),
                    "seed {seed}: full vs low rank differ by {diff}"
                );
                assert!(full.gain.off_actuator_residual < 1e-10 * gain);
            }
            f2 = Some(sf.gain.f2.clone());
        }
        Err(e) => {
            check_error(seed, &case, &e);
            tally.errors += 1;
        }
    }
    match design.output_feedback(backend, &case.params).unwrap() {
        OutputFeedbackOutcome::Designed(of, verifications) => {
            tally.designed_output += 1;
            let [v] = verifications.as_slice() else {
                panic!("seed {seed}: one blocked mode has one verification");
            };
            assert!(of.f1.iter().all(|x| x.is_finite()));
            let gain = 1.0 + of.f1.norm() / scale;
            assert!(
                v.max_kept_residual < 1e-9 * gain * of.condition,
                "seed {seed}: OF kept residual {}",
                v.max_kept_residual
            );
            assert!(v.adversary_residual < 1e-8, "seed {seed}");
            assert!(
                v.blocked_residual < 1e-9 * gain * of.condition,
                "seed {seed}: OF blocked residual {}",
                v.blocked_residual
            );
            assert!(of.lambda_d_indices.contains(&p));
        }
        OutputFeedbackOutcome::Infeasible(why) => {
            tally.infeasible_output += 1;
            match why.kind {
                InfeasibilityKind::SensorsMissBlockedEigenvector { .. } => {
                    let seen = step.vhat.select_rows(design.plant.sensors().iter()).norm();
                    assert!(seen <= 1e-10, "seed {seed}: sensors do see vhat ({seen})");
                }
                InfeasibilityKind::BlockedEigenvectorsDependentAtSensors { blocked, .. } => {
                    // One mode: a complex vhat whose sensor rows x are parallel to conj(x),
                    // that is |x^T x| = ||x||^2.
                    assert_eq!(blocked, 2, "seed {seed}");
                    let x = step.vhat.select_rows(design.plant.sensors().iter());
                    let parallel = x.transpose() * &x;
                    let gap = (parallel[(0, 0)].norm() - x.norm_squared()).abs();
                    assert!(gap <= 1e-8 * x.norm_squared(), "seed {seed}: {gap:e}");
                }
                InfeasibilityKind::SingularForEveryChoice {
                    best_reciprocal_condition,
                } => assert!(best_reciprocal_condition < 1e-10),
                InfeasibilityKind::TooFewSensors { have, need } => assert!(have < need),
                InfeasibilityKind::NoSensors => assert!(design.plant.sensors().is_empty()),
                InfeasibilityKind::SingularForGivenLambdaD { .. } => {
                    panic!("no Lambda_D was given")
                }
            }
        }
    }
    // The textbook SVD null space gives the same vhat as the bordered one.
    if seed.is_multiple_of(10) {
        let svd_params = DesignParams {
            mode: ModeChoice::Index(p),
            null_space: obsblock_assign::NullSpaceParams {
                method: NullSpaceMethod::Svd,
                ..Default::default()
            },
            ..case.params.clone()
        };
        if let Ok(other) = BlockingDesign::new(backend, case.plant.clone(), &svd_params) {
            let d = (&other.mode.step.vhat - &step.vhat).norm();
            assert!(
                d < 1e-8 * kappa_max,
                "seed {seed}: SVD and bordered vhat differ by {d}"
            );
        }
    }
    f2
}

fn run_all<B: Backend>(backend: B) -> Vec<Option<nalgebra::DMatrix<f64>>> {
    let mut tally = Tally::default();
    let gains = (0..CASES)
        .map(|seed| run_case(&backend, seed, &mut tally))
        .collect();
    eprintln!(
        "{}: {} state-feedback designs ({} for a complex pair), {} output-feedback designs, \
         {} output-feedback infeasible, {} typed errors",
        B::NAME,
        tally.designed_state,
        tally.complex_state,
        tally.designed_output,
        tally.infeasible_output,
        tally.errors
    );
    assert!(tally.complex_state > 0, "no complex lambda_p was exercised");
    assert!(
        tally.designed_state > CASES as usize / 3,
        "too few designs succeeded to mean anything"
    );
    gains
}

#[test]
fn random_networks_nalgebra() {
    run_all(Nalgebra);
}

#[cfg(feature = "faer")]
#[test]
fn random_networks_faer_and_backends_agree() {
    let faer = run_all(obsblock_linalg::Faer);
    let nalgebra: Vec<_> = (0..CASES)
        .map(|seed| run_case(&Nalgebra, seed, &mut Tally::default()))
        .collect();
    for (seed, (a, b)) in faer.iter().zip(&nalgebra).enumerate() {
        if let (Some(a), Some(b)) = (a, b) {
            let d = (a - b).norm() / (1.0 + a.norm());
            assert!(d < 1e-6, "seed {seed}: backends disagree on F2 by {d}");
        }
    }
}
