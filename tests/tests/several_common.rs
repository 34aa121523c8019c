//! Shared fixtures of the several-mode tests (included with `#[path]` by `several_modes.rs`
//! and `several_modes_output.rs`; compiled alone it only checks its own test).

#![allow(dead_code, clippy::unwrap_used)]

use obsblock::graph::{Rng, Scenario};
use obsblock::pipeline::{self, BackendChoice};

/// Of `draws` seeded directed Erdős–Rényi networks (24 nodes, 72 arcs, actuators 1-4,
/// compromised 23 and 24), those with a complex pair (its positive member) and a nonzero real
/// eigenvalue among the `within` slowest, with their 1-based indices.
pub fn directed_with_pair_and_real(draws: usize, within: usize) -> Vec<(Scenario, [usize; 2])> {
    let mut rng = Rng::seed_from_u64(5);
    let mut found = Vec::new();
    for _ in 0..draws {
        let net = obsblock::graph::generate::erdos_renyi(&mut rng, 24, 72, true, true).unwrap();
        let roles = obsblock::graph::Roles::new(&net, &[0, 1, 2, 3], &[], &[22, 23]).unwrap();
        let scenario = Scenario::new(net, roles).unwrap();
        let values = pipeline::check(&scenario, BackendChoice::Faer, "er")
            .unwrap()
            .eigenvalues;
        let pair = (0..within).find(|&i| values[i].1 > 1e-6);
        let real = (1..within).find(|&i| values[i].1 == 0.0);
        if let (Some(pair), Some(real)) = (pair, real) {
            found.push((scenario, [pair + 1, real + 1]));
        }
    }
    found
}

/// A seeded Watts–Strogatz network of `n` nodes (mean degree 6, rewiring 0.1): actuators at
/// nodes 1, n/3 + 1 and 2n/3 + 1, compromised n/6 + 1 and n - 6, and the given sensors (0-based).
pub fn small_world(n: usize, sensors: &[usize]) -> Scenario {
    let mut rng = Rng::seed_from_u64(3);
    let net = obsblock::graph::generate::watts_strogatz(&mut rng, n, 6, 0.1).unwrap();
    let (a, c) = ([0, n / 3, 2 * n / 3], [n / 6, n - 7]);
    let roles = obsblock::graph::Roles::new(&net, &a, sensors, &c).unwrap();
    Scenario::new(net, roles).unwrap()
}

#[test]
fn some_directed_draws_have_a_complex_pair_and_a_real_mode() {
    let found = directed_with_pair_and_real(10, 6);
    assert!(!found.is_empty());
    for (scenario, [pair, real]) in &found {
        let values = pipeline::check(scenario, BackendChoice::Faer, "er")
            .unwrap()
            .eigenvalues;
        assert!(values[pair - 1].1 > 0.0 && values[real - 1].1 == 0.0);
    }
}
