//! The two engines of the pipeline answer the same question alike: on seeded networks that both
//! can run (undirected Watts–Strogatz and directed Erdős–Rényi, 500 to 2500 nodes, scenarios
//! with no `design` section), `--path dense` and `--path sparse` make the same choices (blocked
//! mode, blocking set, `Lambda_D`), agree on `F2` to 1e-8 and `F1` to 1e-6 relative, and their
//! JSON reports have the same keys at every depth outside `engine`.

// Fixtures outside #[test] functions unwrap too: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

#[path = "rows_common.rs"]
mod rows_common;
use rows_common::rel;
use std::collections::BTreeSet;

use obsblock::pipeline::{
    Approach, DesignOptions, DesignReport, DirectionChoice, Engine, Status, design,
};
use obsblock_graph::generate::{RoleOverlap, erdos_renyi, random_roles, watts_strogatz};
use obsblock_graph::{Network, Rng, Scenario};
use serde_json::Value;

fn scenario(network: Network, seed: u64, sensors: usize) -> Scenario {
    let mut rng = Rng::seed_from_u64(seed);
    let roles = random_roles(&mut rng, &network, 4, sensors, 2, RoleOverlap::Disjoint).unwrap();
    Scenario::new(network, roles).unwrap()
}

fn ws(n: usize, seed: u64, sensors: usize) -> Scenario {
    let net = watts_strogatz(&mut Rng::seed_from_u64(seed), n, 6, 0.1).unwrap();
    scenario(net, seed + 1, sensors)
}

fn er_directed(n: usize, seed: u64, sensors: usize) -> Scenario {
    let net = erdos_renyi(&mut Rng::seed_from_u64(seed), n, 3 * n, true, true).unwrap();
    scenario(net, seed + 1, sensors)
}

fn run(s: &Scenario, engine: Engine, approach: Approach) -> DesignReport {
    run_with(s, engine, approach, DirectionChoice::Closest)
}

fn run_with(
    s: &Scenario,
    engine: Engine,
    approach: Approach,
    direction: DirectionChoice,
) -> DesignReport {
    let options = DesignOptions {
        engine,
        approach,
        direction,
        full: true,
        ..Default::default()
    };
    design(s, &options).unwrap_or_else(|e| panic!("{engine:?} {approach:?}: {e}"))
}

/// Every key path of a JSON tree (array elements of objects merged), outside the top `engine`.
fn keys(v: &Value, path: &str, out: &mut BTreeSet<String>) {
    match v {
        Value::Object(map) => {
            for (k, child) in map {
                if path.is_empty() && k == "engine" {
                    continue;
                }
                let p = format!("{path}/{k}");
                out.insert(p.clone());
                keys(child, &p, out);
            }
        }
        Value::Array(items) => {
            for item in items {
                keys(item, &format!("{path}[]"), out);
            }
        }
        _ => {}
    }
}

/// Same choices, same key set, gains within the tolerances.
fn assert_agree(s: &Scenario, approach: Approach) {
    assert_agree_with(s, approach, DirectionChoice::Closest);
}

fn assert_agree_with(s: &Scenario, approach: Approach, direction: DirectionChoice) {
    let dense = run_with(s, Engine::Dense, approach, direction);
    let sparse = run_with(s, Engine::Sparse, approach, direction);
    let (d, p) = (&dense.blocked_mode, &sparse.blocked_mode);
    assert_eq!(d.direction, p.direction);
    match (&d.gain_by_direction, &p.gain_by_direction) {
        (Some(a), Some(b)) => {
            for (x, y) in [
                (a.closest_to_v_p, b.closest_to_v_p),
                (a.least_gain, b.least_gain),
            ] {
                assert!((x - y).abs() <= 1e-8 * x, "gain by rule {x} vs {y}");
            }
            assert!(a.least_gain <= a.closest_to_v_p * (1.0 + 1e-12));
        }
        (a, b) => assert_eq!(a, b),
    }
    assert_eq!(d.index, p.index, "blocked mode");
    assert_eq!(d.blocking_set, p.blocking_set, "blocking set");
    assert!((d.lambda_p.0 - p.lambda_p.0).abs() + (d.lambda_p.1 - p.lambda_p.1).abs() < 1e-10);
    let mut kd = BTreeSet::new();
    let mut ks = BTreeSet::new();
    keys(&serde_json::to_value(&dense).unwrap(), "", &mut kd);
    keys(&serde_json::to_value(&sparse).unwrap(), "", &mut ks);
    assert_eq!(kd, ks, "key sets outside engine");
    if let (Some(a), Some(b)) = (&dense.state_feedback, &sparse.state_feedback) {
        assert_eq!(
            (a.status, b.status),
            (Status::Ok, Status::Ok),
            "{:?} {:?}",
            a.reason,
            b.reason
        );
        let e = rel(b.f2.as_ref().unwrap(), a.f2.as_ref().unwrap());
        assert!(e < 1e-8, "F2 differs by {e:e}");
    }
    if let (Some(a), Some(b)) = (&dense.output_feedback, &sparse.output_feedback) {
        assert_eq!(a.status, b.status, "{:?} {:?}", a.reason, b.reason);
        if a.status == Status::Ok {
            let (la, lb) = (a.lambda_d.as_ref().unwrap(), b.lambda_d.as_ref().unwrap());
            assert_eq!(la.len(), lb.len());
            for (x, y) in la.iter().zip(lb) {
                assert!(
                    (x.0 - y.0).abs() + (x.1 - y.1).abs() < 1e-9,
                    "Lambda_D {la:?} vs {lb:?}"
                );
            }
            let e = rel(b.f1.as_ref().unwrap(), a.f1.as_ref().unwrap());
            assert!(e < 1e-6, "F1 differs by {e:e}");
        }
    }
}

#[test]
fn undirected_small_world_500_nodes_state_and_output() {
    let s = ws(500, 3, 5);
    assert_agree(&s, Approach::State);
    assert_agree(&s, Approach::Output);
}

#[test]
fn undirected_small_world_2500_nodes_state_and_output() {
    let s = ws(2500, 11, 4);
    assert_agree(&s, Approach::State);
    assert_agree(&s, Approach::Output);
}

#[test]
fn directed_random_600_nodes_state_and_output() {
    let s = er_directed(600, 5, 4);
    assert_agree(&s, Approach::State);
    assert_agree(&s, Approach::Output);
}

/// With more actuators than the blocking set needs, both rules for `h` on both engines: the
/// same `vhat`, and under the least-gain rule `||F2||_F` is the reported least gain.
#[test]
fn the_least_gain_direction_agrees_on_both_engines() {
    for s in [ws(500, 3, 0), er_directed(600, 5, 0)] {
        assert_agree_with(&s, Approach::State, DirectionChoice::LeastGain);
        let r = run_with(
            &s,
            Engine::Sparse,
            Approach::State,
            DirectionChoice::LeastGain,
        );
        assert_eq!(r.blocked_mode.direction, "least_gain");
        let gains = r.blocked_mode.gain_by_direction.unwrap();
        let norm = r.state_feedback.unwrap().gain_norm.unwrap();
        assert!(
            (norm - gains.least_gain).abs() <= 1e-9 * norm,
            "{norm} vs {gains:?}"
        );
    }
}

#[test]
fn directed_random_1500_nodes_state() {
    assert_agree(&er_directed(1500, 9, 0), Approach::State);
}

/// The default mode is never the consensus mode 0, on either engine, even when the slowest
/// nontrivial eigenvalue is double (a ring) and the rule must look further up.
#[test]
fn the_default_mode_skips_the_consensus_mode_and_double_eigenvalues() {
    let ring = Network::from_edges(
        8,
        false,
        (0..8).map(|i| obsblock_graph::Edge::unit(i, (i + 1) % 8)),
    )
    .unwrap();
    let roles = obsblock_graph::Roles::new(&ring, &[0, 1, 2], &[], &[4]).unwrap();
    let s = Scenario::new(ring, roles).unwrap();
    for engine in [Engine::Dense, Engine::Sparse] {
        let r = run(&s, engine, Approach::State);
        // Ring of 8: 0, then double pairs 2 - 2cos(k pi / 4); the first simple one is 4 (index 8).
        assert_eq!(r.blocked_mode.index, 8, "{engine:?}");
        assert!((r.blocked_mode.lambda_p.0 - 4.0).abs() < 1e-10);
    }
}
