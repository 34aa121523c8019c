//! The sparse engine's leak Jacobian (`SparseDesign::leak`) against central finite differences
//! of full eigendecompositions of perturbed closed loops (`obsblock_assign::perturbed_eigenvector`),
//! on the Krylov path (undirected small-world networks, state and output feedback, one mode and
//! several) and the LU path (directed networks, a complex pair).

#![allow(clippy::unwrap_used)]

use nalgebra::DMatrix;
use obsblock_assign::{Leak, Plant, perturbed_eigenvector};
use obsblock_graph::generate::{erdos_renyi, watts_strogatz};
use obsblock_graph::{Network, Rng};
use obsblock_linalg::{C64, Faer};
use obsblock_sparse::{
    LowRankGain, SolverPath, SparseDesign, SparseModeChoice, SparseParams, SparsePlant,
};

struct Roles {
    actuators: Vec<usize>,
    sensors: Vec<usize>,
    compromised: Vec<usize>,
}

fn design(network: &Network, roles: &Roles, mode: usize, also: Vec<usize>) -> SparseDesign {
    design_by(network, roles, (mode, also), SolverPath::Auto)
}

fn design_by(
    network: &Network,
    roles: &Roles,
    (mode, also): (usize, Vec<usize>),
    path: SolverPath,
) -> SparseDesign {
    let plant = SparsePlant::from_network(
        network,
        &roles.actuators,
        &roles.sensors,
        &roles.compromised,
    )
    .unwrap();
    let params = SparseParams {
        mode: SparseModeChoice::Index(mode),
        also_block: also,
        path,
        ..SparseParams::default()
    };
    SparseDesign::new(plant, &params).unwrap()
}

/// Every blocked mode's Jacobian under `gain` matches central differences column by column,
/// relative to its largest column; returns the worst relative error.
fn matches_finite_differences(
    network: &Network,
    roles: &Roles,
    design: &SparseDesign,
    gain: &LowRankGain,
) -> f64 {
    let plant = Plant::new(
        network.laplacian(),
        roles.actuators.clone(),
        roles.sensors.clone(),
        roles.compromised.clone(),
    )
    .unwrap();
    let dense_gain: DMatrix<f64> = gain.to_dense();
    let w = network.weights();
    let mut worst: f64 = 0.0;
    for (k, (_, lambda, step)) in design.blocked().enumerate() {
        let leak: Leak = design
            .leak(network, gain, k, 10, &SparseParams::default())
            .unwrap();
        assert!(leak.solve_residual < 1e-13, "{:e}", leak.solve_residual);
        let biggest = (0..w.len())
            .map(|e| leak.jacobian.column(e).norm())
            .fold(0.0, f64::max);
        assert!(biggest > 0.0);
        for e in 0..w.len() {
            let h = 1e-6 * w[e];
            let seen = |sign: f64| {
                let mut moved = w.clone();
                moved[e] += sign * h;
                let v = perturbed_eigenvector(
                    &Faer,
                    network,
                    &plant,
                    &dense_gain,
                    (lambda, &step.vhat),
                    &moved,
                )
                .unwrap();
                DMatrix::from_fn(roles.compromised.len(), 1, |r, _| v[roles.compromised[r]])
            };
            let fd = (seen(1.0) - seen(-1.0)) / C64::new(2.0 * h, 0.0);
            let err = (fd.column(0) - leak.jacobian.column(e)).norm() / biggest;
            assert!(err <= 1e-4, "mode {k}, edge {e}: {err:e}");
            worst = worst.max(err);
        }
    }
    worst
}

#[test]
fn krylov_path_state_and_output_feedback() {
    let n = 40;
    let network = watts_strogatz(&mut Rng::seed_from_u64(3), n, 6, 0.1).unwrap();
    let roles = Roles {
        actuators: vec![0, 13, 26],
        sensors: vec![4, 11, 19, 27, 35],
        compromised: vec![7, 33],
    };
    for also in [vec![], vec![2, 3]] {
        let d = design(&network, &roles, 1, also);
        assert_eq!(d.path, SolverPath::Krylov);
        let sf = d.state_feedback().unwrap();
        let state = matches_finite_differences(&network, &roles, &d, &sf.gain);
        let of = d.output_feedback(None, 1e-10).unwrap();
        let gain = LowRankGain::output_feedback(&of.f1, &roles.sensors, n);
        let output = matches_finite_differences(&network, &roles, &d, &gain);
        eprintln!(
            "Krylov path, {} modes: largest error {state:.1e} (state), {output:.1e} (output)",
            d.also.len() + 1
        );
    }
}

/// By the LU and by products (GMRES for the adjoint solves) alike.
#[test]
fn complex_pair_of_a_directed_network_by_lu_and_by_products() {
    let mut rng = Rng::seed_from_u64(5);
    let roles = Roles {
        actuators: vec![0, 1, 2, 3],
        sensors: vec![],
        compromised: vec![22, 23],
    };
    let mut pairs = 0;
    for _ in 0..6 {
        let network = erdos_renyi(&mut rng, 24, 72, true, true).unwrap();
        let probe = design(&network, &roles, 1, vec![]);
        let Some(pair) = (1..probe.modes.ordered).find(|&i| probe.modes.values[i].im > 1e-6) else {
            continue;
        };
        for path in [SolverPath::Lu, SolverPath::Krylov] {
            let d = design_by(&network, &roles, (pair, vec![]), path);
            assert_eq!(d.path, path);
            let sf = d.state_feedback().unwrap();
            let err = matches_finite_differences(&network, &roles, &d, &sf.gain);
            eprintln!("{path:?}, mode {}: largest error {err:.1e}", pair + 1);
        }
        pairs += 1;
    }
    assert!(pairs >= 2, "{pairs} draws with a complex pair");
}
