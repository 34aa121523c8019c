//! Fixtures shared by the integration tests of obsblock-assign (`mod common;`).

#![allow(dead_code, clippy::unwrap_used)]

use obsblock_assign::Plant;
use obsblock_graph::generate::{erdos_renyi, random_weights, watts_strogatz};
use obsblock_graph::{Network, Rng};

/// A weighted network of `n` nodes (weights in [0.5, 2)): Watts–Strogatz of degree 4 and
/// rewiring 0.3 (undirected) or a strongly connected Erdős–Rényi digraph of `3 n` arcs.
pub fn seeded_network(seed: u64, n: usize, directed: bool) -> Network {
    let mut rng = Rng::seed_from_u64(seed);
    let net = if directed {
        erdos_renyi(&mut rng, n, 3 * n, true, true).unwrap()
    } else {
        watts_strogatz(&mut rng, n, 4, 0.3).unwrap()
    };
    random_weights(&mut rng, &net, 0.5, 2.0).unwrap()
}

/// The plant of [`seeded_network`]: the given actuators, the last `m` nodes compromised, no
/// sensors.
pub fn seeded_plant(seed: u64, n: usize, directed: bool, actuators: Vec<usize>, m: usize) -> Plant {
    let net = seeded_network(seed, n, directed);
    Plant::new(net.laplacian(), actuators, Vec::new(), (n - m..n).collect()).unwrap()
}
