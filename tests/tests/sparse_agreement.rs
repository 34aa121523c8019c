//! The sparse path computes the same design as the dense path (obsblock-assign) where both run:
//! `vhat`, `g`, `F2`, `F1` and the certificates agree to 1e-9 relative on undirected and directed
//! networks, for real and complex modes, by index and by target value, on both sparse solvers.

// Fixtures outside #[test] functions unwrap too: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use nalgebra::{DMatrix, DVector};
use obsblock_assign::Modes;
use obsblock_assign::{
    BlockingDesign, BlockingRule, DesignParams, ModeChoice, OutputFeedbackOutcome,
    OutputFeedbackParams, Plant,
};
use obsblock_graph::generate::{Family, RoleOverlap, erdos_renyi, random_roles, watts_strogatz};
use obsblock_graph::{Network, Rng};
use obsblock_linalg::{C64, Faer};
use obsblock_sparse::{SolverPath, SparseDesign, SparseModeChoice, SparseParams, SparsePlant};

const AGREE: f64 = 1e-9;

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm().max(f64::MIN_POSITIVE)
}

fn rel_c(a: &DVector<C64>, b: &DVector<C64>) -> f64 {
    (a - b).norm() / b.norm().max(f64::MIN_POSITIVE)
}

struct Case {
    network: Network,
    actuators: Vec<usize>,
    sensors: Vec<usize>,
    compromised: Vec<usize>,
}

fn dense_design(case: &Case, mode: ModeChoice) -> (BlockingDesign, DesignParams) {
    let plant = Plant::new(
        case.network.laplacian(),
        case.actuators.clone(),
        case.sensors.clone(),
        case.compromised.clone(),
    )
    .unwrap();
    let params = DesignParams {
        mode,
        blocking: BlockingRule::Compromised,
        ..Default::default()
    };
    (BlockingDesign::new(&Faer, plant, &params).unwrap(), params)
}

fn sparse_design(case: &Case, mode: SparseModeChoice, path: SolverPath) -> SparseDesign {
    sparse_design_with(case, mode, path, SparseParams::default().extra_modes)
}

fn sparse_design_with(
    case: &Case,
    mode: SparseModeChoice,
    path: SolverPath,
    extra_modes: usize,
) -> SparseDesign {
    let plant = SparsePlant::from_network(
        &case.network,
        &case.actuators,
        &case.sensors,
        &case.compromised,
    )
    .unwrap();
    let params = SparseParams {
        mode,
        path,
        extra_modes,
        ..Default::default()
    };
    SparseDesign::new(plant, &params).unwrap()
}

/// Compare the state-feedback designs of both paths.
fn assert_state_feedback_agrees(case: &Case, dense_mode: ModeChoice, sparse: &SparseDesign) {
    let (dense, params) = dense_design(case, dense_mode);
    assert_eq!(dense.mode.index, sparse.index, "same mode index");
    let lambda_err = (dense.mode.lambda - sparse.lambda).norm() / dense.mode.lambda.norm();
    assert!(lambda_err < AGREE, "lambda_p differs by {lambda_err:e}");
    let step = &dense.mode.step;
    let e_vhat = rel_c(&sparse.step.vhat, &step.vhat);
    assert!(e_vhat < AGREE, "vhat differs by {e_vhat:e}");
    let e_g = rel_c(&sparse.step.g, &step.g);
    assert!(e_g < AGREE, "g differs by {e_g:e}");
    let d = dense.state_feedback(&Faer, &params).unwrap();
    let s = sparse.state_feedback().unwrap();
    let e_f2 = rel(&s.gain.to_dense(), &d.gain.f2);
    assert!(e_f2 < AGREE, "F2 differs by {e_f2:e}");
    assert_eq!(s.gain.rank(), d.gain.rank());
    let gn = (s.certificate.gain_norm - d.gain.gain_norm()).abs() / d.gain.gain_norm();
    assert!(gn < AGREE, "||F2|| differs by {gn:e}");
    let c = &s.certificate;
    let v = &d.verification;
    let margin = (c.open_loop_adversary_margin - v.open_loop_adversary_margin).abs()
        / v.open_loop_adversary_margin;
    assert!(margin < AGREE, "open-loop margin differs by {margin:e}");
    // Certificates: both near machine precision (relative agreement of two round-off numbers
    // means nothing; both must certify).
    for (name, sv, dv) in [
        ("blocked", c.blocked_residual, v.blocked_residual),
        ("adversary", c.adversary_residual, v.adversary_residual),
        ("pbh", c.pbh_certificate, v.pbh_certificate),
    ] {
        assert!(
            sv < 1e-12 && dv < 1e-12,
            "{name}: sparse {sv:e}, dense {dv:e}"
        );
    }
    assert!(
        c.max_kept_residual < 1e-10,
        "kept {:e}",
        c.max_kept_residual
    );
    assert!(!c.kept.is_empty());
    eprintln!(
        "n = {}: vhat {e_vhat:.1e}, g {e_g:.1e}, F2 {e_f2:.1e}, margin {margin:.1e}, blocked {:.1e}/{:.1e}",
        case.network.node_count(),
        c.blocked_residual,
        v.blocked_residual
    );
}

fn ws_case(n: usize, seed: u64) -> Case {
    let network = watts_strogatz(&mut Rng::seed_from_u64(seed), n, 6, 0.1).unwrap();
    Case {
        network,
        actuators: vec![2, n / 3, (2 * n) / 3],
        sensors: vec![1, n / 5, n / 2, (4 * n) / 5],
        compromised: vec![n / 4, (3 * n) / 4],
    }
}

fn directed_case(n: usize, seed: u64) -> Case {
    let network = erdos_renyi(&mut Rng::seed_from_u64(seed), n, 3 * n, true, true).unwrap();
    Case {
        network,
        actuators: vec![0, n / 3, n / 2, (2 * n) / 3],
        sensors: vec![1, n / 5, n / 2, (4 * n) / 5],
        compromised: vec![n / 4, (3 * n) / 4],
    }
}

#[test]
fn undirected_slowest_mode_krylov_path_agrees() {
    let case = ws_case(400, 11);
    let sparse = sparse_design(&case, SparseModeChoice::Index(1), SolverPath::Auto);
    assert_eq!(sparse.path, SolverPath::Krylov);
    assert_state_feedback_agrees(&case, ModeChoice::Index(1), &sparse);
}

#[test]
fn undirected_higher_index_krylov_path_agrees() {
    let case = ws_case(300, 5);
    let sparse = sparse_design(&case, SparseModeChoice::Index(4), SolverPath::Krylov);
    assert_state_feedback_agrees(&case, ModeChoice::Index(4), &sparse);
}

#[test]
fn undirected_lu_path_agrees_by_index_and_by_target() {
    let case = ws_case(350, 3);
    let sparse = sparse_design(&case, SparseModeChoice::Index(2), SolverPath::Lu);
    assert_eq!(sparse.path, SolverPath::Lu);
    assert_state_feedback_agrees(&case, ModeChoice::Index(2), &sparse);
    // By target: a value between modes picks the nearest, as the dense path does.
    let (dense, _) = dense_design(&case, ModeChoice::Index(7));
    let target = C64::new(dense.spectrum.values[7].re + 1e-4, 0.0);
    let sparse = sparse_design(&case, SparseModeChoice::Nearest(target), SolverPath::Auto);
    let (dense_t, _) = dense_design(&case, ModeChoice::Nearest(target));
    assert_eq!(dense_t.mode.index, 7);
    let e = rel_c(&sparse.step.vhat, &dense_t.mode.step.vhat);
    assert!(e < AGREE, "vhat by target differs by {e:e}");
}

#[test]
fn directed_real_and_complex_modes_agree() {
    let case = directed_case(250, 21);
    let (dense, _) = dense_design(&case, ModeChoice::Index(1));
    // A real mode and a complex one, both chosen by target on the dense spectrum.
    let real = (1..dense.spectrum.len())
        .find(|&i| dense.spectrum.values[i].im == 0.0 && dense.spectrum.gap(i) > 1e-3)
        .unwrap();
    let complex = (1..dense.spectrum.len())
        .find(|&i| dense.spectrum.values[i].im > 1e-3 && dense.spectrum.gap(i) > 1e-3)
        .unwrap();
    for p in [real, complex] {
        let target = dense.spectrum.values[p];
        let sparse = sparse_design(&case, SparseModeChoice::Nearest(target), SolverPath::Auto);
        assert_eq!(sparse.path, SolverPath::Lu);
        assert_eq!(sparse.modes.is_real(sparse.index), p == real);
        let (d, params) = dense_design(&case, ModeChoice::Nearest(target));
        let e = rel_c(&sparse.step.vhat, &d.mode.step.vhat);
        assert!(e < AGREE, "mode {p}: vhat differs by {e:e}");
        let f2 = d.state_feedback(&Faer, &params).unwrap().gain.f2;
        let s = sparse.state_feedback().unwrap();
        let e = rel(&s.gain.to_dense(), &f2);
        assert!(e < AGREE, "mode {p}: F2 differs by {e:e}");
        assert!(s.certificate.passes(1e-10), "{:?}", s.certificate);
    }
}

#[test]
fn directed_slowest_index_matches_dense_order() {
    let case = directed_case(200, 8);
    let sparse = sparse_design(&case, SparseModeChoice::Index(1), SolverPath::Auto);
    let (dense, _) = dense_design(&case, ModeChoice::Index(1));
    assert_eq!(sparse.index, 1);
    let e = (sparse.lambda - dense.mode.lambda).norm() / dense.mode.lambda.norm();
    assert!(e < AGREE, "lambda_1 differs by {e:e}");
    let e = rel_c(&sparse.step.vhat, &dense.mode.step.vhat);
    assert!(e < AGREE, "vhat differs by {e:e}");
}

#[test]
fn output_feedback_with_given_lambda_d_agrees() {
    let case = ws_case(300, 17);
    // Two modes above the four sensors' so that Lambda_D can skip one.
    let sparse = sparse_design_with(&case, SparseModeChoice::Index(1), SolverPath::Auto, 2);
    let lambda_d: Vec<C64> = [1usize, 2, 3, 5]
        .iter()
        .map(|&i| sparse.modes.values[i])
        .collect();
    let s = sparse.output_feedback(Some(&lambda_d), 1e-10).unwrap();
    let (dense, mut params) = dense_design(&case, ModeChoice::Index(1));
    params.output_feedback = OutputFeedbackParams {
        lambda_d: Some(lambda_d.clone()),
        ..Default::default()
    };
    let OutputFeedbackOutcome::Designed(d, v) = dense.output_feedback(&Faer, &params).unwrap()
    else {
        panic!("dense output feedback infeasible")
    };
    let e = rel(&s.f1, &d.f1);
    assert!(e < AGREE, "F1 differs by {e:e}");
    assert!(s.certificate.adversary_residual < 1e-12 && v[0].adversary_residual < 1e-12);
    assert!(s.certificate.blocked_residual < 1e-12);
    assert!(s.certificate.max_kept_residual < 1e-10);
    let ce = (s.condition - d.condition).abs() / d.condition;
    assert!(ce < 1e-6, "condition numbers differ by {ce:e}");
}

/// The largest size on a directed network, the scenario of `obsblock generate --family er
/// --nodes 2000 --degree 6 --directed --connected --actuators 4 --sensors 0 --compromised 2
/// --disjoint --seed 7`: a complex `lambda_2` with `||F2||` about 250. Shift-invert Arnoldi alone
/// stops at a residual of 1e-13, which that gain amplified to 9e-9 in `F2`; the Newton
/// refinement of `lambda_p` brings the sparse design to the dense path's accuracy, by the LU and
/// by GMRES alike. `Auto` designs it by products (its LU costs more than 1000 Arnoldi steps).
#[test]
fn directed_two_thousand_nodes_agree_by_lu_and_by_products() {
    let mut rng = Rng::seed_from_u64(7);
    let family = Family::ErdosRenyi {
        nodes: 2000,
        edges: 12_000,
        directed: true,
        connected: true,
    };
    let network = family.generate(&mut rng).unwrap();
    let roles = random_roles(&mut rng, &network, 4, 0, 2, RoleOverlap::Disjoint).unwrap();
    let case = Case {
        actuators: roles.actuators().to_vec(),
        sensors: Vec::new(),
        compromised: roles.compromised().to_vec(),
        network,
    };
    for (asked, path) in [
        (SolverPath::Lu, SolverPath::Lu),
        (SolverPath::Auto, SolverPath::Krylov),
    ] {
        let sparse = sparse_design(&case, SparseModeChoice::Index(2), asked);
        assert_eq!(sparse.path, path);
        assert!(
            !sparse.modes.is_real(sparse.index),
            "the scenario's lambda_2 is complex"
        );
        let r = sparse.modes.residuals[sparse.index];
        assert!(r < 1e-15, "{path:?}: lambda_p's refined residual {r:e}");
        assert_eq!(sparse.step.solve_iterations > 0, path == SolverPath::Krylov);
        assert_state_feedback_agrees(&case, ModeChoice::Index(2), &sparse);
    }
}

/// Shift-invert finds the modes nearest 0 by modulus; on a directed network a mode of smaller
/// real part but larger imaginary part can lie outside that window, and the sparse engine used
/// to number the slowest modes differently from the dense engine (seen on a 24-node directed
/// Erdős–Rényi draw: mode 2 was `1.006 + 0.420i` dense, `1.081 + 0.070i` sparse). The window now
/// grows until the Gershgorin bound proves its order: the first modes of every draw agree.
#[test]
fn directed_networks_number_their_slowest_modes_alike() {
    let mut rng = Rng::seed_from_u64(5);
    for _ in 0..10 {
        let network = erdos_renyi(&mut rng, 24, 72, true, true).unwrap();
        let plant = SparsePlant::from_network(&network, &[0, 1, 2, 3], &[], &[22, 23]).unwrap();
        let dense_plant =
            Plant::new(network.laplacian(), vec![0, 1, 2, 3], vec![], vec![22, 23]).unwrap();
        let dense = obsblock_assign::Spectrum::compute(&Faer, &dense_plant).unwrap();
        let modes = obsblock_sparse::SparseModes::compute(
            &plant,
            obsblock_sparse::ModeWindow::Slowest(4),
            &obsblock_sparse::EigenParams {
                method: obsblock_sparse::EigenMethod::ShiftInvert,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(modes.ordered >= 4, "{} of {}", modes.ordered, modes.len());
        for i in 0..4 {
            let (a, b) = (modes.values[i], dense.value(i));
            assert!((a - b).norm() < 1e-9, "mode {}: {a} vs {b}", i + 1);
        }
    }
}
