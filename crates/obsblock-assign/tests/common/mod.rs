//! Fixtures shared by the integration tests of obsblock-assign (`mod common;`).

#![allow(dead_code, clippy::unwrap_used)]

use obsblock_assign::Plant;
use obsblock_graph::Rng;
use obsblock_graph::generate::{erdos_renyi, random_weights, watts_strogatz};

/// A weighted network of `n` nodes (weights in [0.5, 2)): Watts–Strogatz of degree 4 and
/// rewiring 0.3 (undirected) or a strongly connected Erdős–Rényi digraph of `3 n` arcs; the
/// given actuators, the last `m` nodes compromised, no sensors.
pub fn seeded_plant(seed: u64, n: usize, directed: bool, actuators: Vec<usize>, m: usize) -> Plant {
    let mut rng = Rng::seed_from_u64(seed);
    let net = if directed {
        erdos_renyi(&mut rng, n, 3 * n, true, true).unwrap()
    } else {
        watts_strogatz(&mut rng, n, 4, 0.3).unwrap()
    };
    let net = random_weights(&mut rng, &net, 0.5, 2.0).unwrap();
    Plant::new(net.laplacian(), actuators, Vec::new(), (n - m..n).collect()).unwrap()
}
