//! `obsblock check` on the sparse engine answers what the dense engine answers, for the modes it
//! computes: on seeded networks both can run (undirected Watts–Strogatz on the Lanczos path,
//! directed Erdős–Rényi on the shift-invert path and by Arnoldi with products alone) the slowest
//! eigenvalues agree to 1e-9 of
//! `||L||`, the PBH margins of those modes (the dense engine's own eigenvectors through the same
//! modal test) to 1e-7 relative, the cutset and the actuator counts exactly; the automatic rule
//! and the refusals say why in words.

// Fixtures outside #[test] functions unwrap too: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use obsblock::pipeline::{CheckOptions, CheckReport, Engine, check_with};
use obsblock_assign::{Plant, Spectrum};
use obsblock_graph::generate::{RoleOverlap, erdos_renyi, random_roles, watts_strogatz};
use obsblock_graph::{Network, Rng, Scenario};
use obsblock_linalg::{C64, Faer};
use obsblock_observer::output_matrix;
use obsblock_observer::pbh::{DEFAULT_PBH_THRESHOLD, modal_margins_clustered};
use obsblock_sparse::LU_FLOP_LIMIT;

const SLOWEST: usize = 8;

fn scenario(network: Network, seed: u64) -> Scenario {
    let mut rng = Rng::seed_from_u64(seed);
    let roles = random_roles(&mut rng, &network, 4, 3, 2, RoleOverlap::Disjoint).unwrap();
    Scenario::new(network, roles).unwrap()
}

fn check(s: &Scenario, engine: Engine, lu_flop_limit: f64) -> CheckReport {
    let options = CheckOptions {
        engine,
        slowest: SLOWEST,
        lu_flop_limit,
        ..CheckOptions::default()
    };
    check_with(s, &options, "test").unwrap_or_else(|e| panic!("{engine:?}: {e}"))
}

/// The worst modal margin over the `k` slowest modes of the dense spectrum (clustered relative
/// to `||L||`, as the sparse check does), and its mode of L.
fn dense_margin(
    spectrum: &Spectrum,
    k: usize,
    outputs: &[usize],
    left: bool,
    scale: f64,
) -> (f64, C64) {
    let n = spectrum.values.len();
    let modes: Vec<C64> = spectrum.values[..k].iter().map(|z| -z).collect();
    let vectors = if left {
        &spectrum.left
    } else {
        &spectrum.right
    };
    let vectors = vectors.columns(0, k).into_owned();
    let report = modal_margins_clustered(
        &Faer,
        &modes,
        &vectors,
        &output_matrix(n, outputs),
        DEFAULT_PBH_THRESHOLD,
        scale,
    )
    .unwrap();
    (report.worst.margin, -report.worst.mode)
}

/// Both engines' checks of `s` (the sparse one with this LU limit), after asserting that they
/// agree; returned as (dense, sparse).
fn assert_agree(s: &Scenario, lu_flop_limit: f64) -> (CheckReport, CheckReport) {
    let dense = check(s, Engine::Dense, lu_flop_limit);
    let sparse = check(s, Engine::Sparse, lu_flop_limit);
    assert_eq!(dense.engine.name, "dense");
    assert!(dense.engine.whole_spectrum);
    assert_eq!(sparse.engine.name, "sparse");
    assert!(!sparse.engine.whole_spectrum);
    // The window of SLOWEST modes, one shorter when it would split a conjugate pair.
    let k = sparse.engine.modes_computed;
    let pair_at_edge = |z: &[obsblock::pipeline::Complex]| {
        C64::from(z[SLOWEST - 1]).im > 0.0
            && C64::from(z[SLOWEST]) == C64::from(z[SLOWEST - 1]).conj()
    };
    match pair_at_edge(&dense.eigenvalues) {
        true => assert_eq!(k, SLOWEST - 1),
        false => assert_eq!(k, SLOWEST),
    }
    assert_eq!(sparse.eigenvalues.len(), k);
    // Gershgorin's bound proves little of a directed window (see `SparseModes::ordered_below`);
    // the eigenvalues below show that the window is the slowest anyway.
    match s.network().is_directed() {
        true => assert!(sparse.engine.proven_slowest <= k),
        false => assert_eq!(sparse.engine.proven_slowest, k),
    }
    let scale = dense.scale;
    assert!((sparse.scale - scale).abs() <= 1e-14 * scale);
    for (a, b) in sparse.eigenvalues.iter().zip(&dense.eigenvalues) {
        let d = (C64::from(*a) - C64::from(*b)).norm();
        assert!(d <= 1e-9 * scale, "eigenvalue {a:?} vs {b:?}");
    }
    let r = s.roles();
    let plant = Plant::new(
        s.network().laplacian(),
        r.actuators().to_vec(),
        r.sensors().to_vec(),
        r.compromised().to_vec(),
    )
    .unwrap();
    let spectrum = Spectrum::compute(&Faer, &plant).unwrap();
    let tests = [
        (&sparse.controllability_actuators, r.actuators(), true),
        (
            sparse.observability_sensors.as_ref().unwrap(),
            r.sensors(),
            false,
        ),
        (&sparse.observability_compromised, r.compromised(), false),
    ];
    for (test, outputs, left) in tests {
        let (margin, mode) = dense_margin(&spectrum, k, outputs, left, scale);
        assert_eq!(test.method, "modal");
        assert!(
            (test.margin - margin).abs() <= 1e-7 * margin,
            "margin {} vs dense {margin}",
            test.margin
        );
        // Either member of a conjugate pair (their margins are equal).
        let worst = C64::from(test.worst_mode_lambda);
        let off = (worst - mode).norm().min((worst - mode.conj()).norm());
        assert!(off <= 1e-9 * scale, "{worst} vs {mode}");
        assert_eq!(test.passed, margin >= DEFAULT_PBH_THRESHOLD);
    }
    // Each computed mode's gap to the nearest other in the window extended by one mode, from
    // the dense eigenvalues; the smallest, and how many count as repeated.
    let window: Vec<C64> = spectrum.values[..=SLOWEST].to_vec();
    let gaps: Vec<f64> = (0..k)
        .map(|i| {
            (0..=SLOWEST)
                .filter(|&j| j != i)
                .map(|j| (window[i] - window[j]).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let gap = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((sparse.smallest_gap - gap).abs() <= 1e-9 * scale);
    let repeated = gaps.iter().filter(|&&g| g < 1e-8 * scale).count();
    assert_eq!(sparse.gaps_below_tolerance, repeated);
    assert_eq!(sparse.cutset, dense.cutset);
    assert_eq!(sparse.actuators, dense.actuators);
    assert_eq!(sparse.compromised, dense.compromised);
    if !s.network().is_directed() {
        assert_eq!(
            sparse.actuators_needed_at_compromised,
            dense.actuators_needed_at_compromised
        );
    }
    assert!(sparse.engine.max_mode_residual.unwrap() < 1e-11);
    assert!(sparse.feasibility.is_empty());
    (dense, sparse)
}

#[test]
fn undirected_checks_agree_on_the_slowest_modes() {
    for seed in [1, 2] {
        let net = watts_strogatz(&mut Rng::seed_from_u64(seed), 600, 6, 0.1).unwrap();
        assert_agree(&scenario(net, seed + 10), LU_FLOP_LIMIT);
    }
}

#[test]
fn directed_checks_agree_on_the_slowest_modes() {
    let net = erdos_renyi(&mut Rng::seed_from_u64(3), 300, 900, true, true).unwrap();
    let s = scenario(net, 13);
    let (dense, sparse) = assert_agree(&s, LU_FLOP_LIMIT);
    assert_eq!(sparse.engine.solver, "shift-invert Arnoldi");
    // A mode above the window may be complex: the count assumes so on a directed network.
    let complex = dense.eigenvalues.iter().any(|z| C64::from(*z).im != 0.0);
    assert!(complex);
    assert_eq!(
        sparse.actuators_needed_at_compromised,
        dense.actuators_needed_at_compromised
    );
}

#[test]
fn directed_checks_agree_by_products_beyond_the_lu_limit() {
    // Mean degree 6 with the generator's cycle: the slowest nontrivial modes crowd near 1.
    // At 300 nodes a limit of 0 refuses every LU; at 1500 the automatic rule does (one
    // factorization would cost more than the products' route).
    for (n, seed, limit) in [(300, 3, 0.0), (1500, 4, LU_FLOP_LIMIT)] {
        let net = erdos_renyi(&mut Rng::seed_from_u64(seed), n, 6 * n, true, true).unwrap();
        let s = scenario(net, seed + 10);
        let (_, sparse) = assert_agree(&s, limit);
        assert_eq!(sparse.engine.solver, "thick-restart Arnoldi by products");
        // Only the consensus mode is proven slowest (Gershgorin's left edge).
        assert_eq!(sparse.engine.proven_slowest, 1);
    }
    // A directed ring factors almost for free, and shift-invert proves its whole window,
    // where products would not converge (its slowest modes crowd near 0 on a circle).
    let s = scenario(obsblock_graph::generate::ring(400, true).unwrap(), 5);
    let sparse = check(&s, Engine::Sparse, LU_FLOP_LIMIT);
    assert_eq!(sparse.engine.solver, "shift-invert Arnoldi");
    assert_eq!(sparse.engine.proven_slowest, sparse.engine.modes_computed);
}

#[test]
fn the_automatic_rule_and_the_refusals_say_why() {
    let net = watts_strogatz(&mut Rng::seed_from_u64(4), 600, 6, 0.1).unwrap();
    let s = scenario(net, 14);
    let auto = check(&s, Engine::Auto, LU_FLOP_LIMIT);
    assert_eq!(auto.engine.name, "dense");
    assert!(
        auto.engine
            .chosen_because
            .starts_with("auto: the dense check costs"),
        "{}",
        auto.engine.chosen_because
    );
    // A budget the dense check exceeds sends auto to the sparse engine, saying so.
    let tight = CheckOptions {
        dense_flop_limit: 1e6,
        ..CheckOptions::default()
    };
    let report = check_with(&s, &tight, "test").unwrap();
    assert_eq!(report.engine.name, "sparse");
    assert!(
        report
            .engine
            .chosen_because
            .contains("above the budget of 1.0e6"),
        "{}",
        report.engine.chosen_because
    );
    assert_eq!(
        report.engine.modes_computed,
        obsblock::pipeline::SPARSE_CHECK_MODES
    );
    // ... unless a feasibility map is asked for: that is the dense engine's, refused by budget.
    let map = CheckOptions {
        modes: Some(3),
        ..tight.clone()
    };
    assert_eq!(
        check_with(&s, &map, "test").unwrap_err().kind(),
        "too_costly"
    );
    let cases = [
        CheckOptions {
            modes: Some(3),
            engine: Engine::Sparse,
            ..CheckOptions::default()
        },
        CheckOptions {
            slowest: 0,
            engine: Engine::Sparse,
            ..CheckOptions::default()
        },
    ];
    for options in cases {
        let e = check_with(&s, &options, "test").unwrap_err();
        assert_eq!(e.kind(), "bad_input", "{e}");
    }
    // A disconnected network repeats the eigenvalue 0, which a Krylov method sees once: the
    // sparse check refuses it in words; the dense one reports the repeat.
    // (Paths of 5 and 7 nodes: no other eigenvalue in common.)
    let edges = (0..4)
        .chain(5..11)
        .map(|i| obsblock_graph::Edge::unit(i, i + 1));
    let two = Network::from_edges(12, false, edges).unwrap();
    let roles = obsblock_graph::Roles::new(&two, &[0, 5], &[], &[4, 11]).unwrap();
    let two = Scenario::new(two, roles).unwrap();
    let sparse = CheckOptions {
        engine: Engine::Sparse,
        ..CheckOptions::default()
    };
    let e = check_with(&two, &sparse, "test").unwrap_err();
    assert!(e.to_string().contains("not connected"), "{e}");
    assert_eq!(
        check(&two, Engine::Dense, LU_FLOP_LIMIT).gaps_below_tolerance,
        2
    );
    // More modes than nodes: the whole spectrum, said so.
    let net = watts_strogatz(&mut Rng::seed_from_u64(5), 12, 4, 0.1).unwrap();
    let small = scenario(net, 15);
    let whole = CheckOptions {
        engine: Engine::Sparse,
        slowest: 50,
        ..CheckOptions::default()
    };
    let report = check_with(&small, &whole, "test").unwrap();
    assert_eq!(report.engine.modes_computed, 12);
    assert!(report.engine.whole_spectrum);
}
