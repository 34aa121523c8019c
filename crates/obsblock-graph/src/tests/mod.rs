//! Unit and property tests of the network layer, one file per area.

mod cutset;
mod generate;
mod laplacian;
mod network;
mod roles;
mod scenario;

use crate::{Edge, Network};

/// The paper's edges (1-based), as in `paper/example-11.json`.
#[rustfmt::skip]
pub(crate) const PAPER_EDGES: [(usize, usize); 13] =
    [(1, 4), (2, 3), (3, 4), (3, 5), (4, 6), (5, 6), (6, 7), (7, 8), (7, 9), (7, 10), (8, 9), (9, 10), (10, 11)];

/// The paper's 11-node network (0-based), unit weights.
pub(crate) fn paper_network() -> Network {
    let edges = PAPER_EDGES.iter().map(|&(i, k)| Edge::unit(i - 1, k - 1));
    Network::from_edges(11, false, edges).unwrap()
}

/// A small random network for property tests (independent of the generators module): each ordered
/// or unordered pair is an edge with probability `p`, random weights in `[0.5, 2)`.
pub(crate) fn random_network(seed: u64, n: usize, p: f64, directed: bool) -> Network {
    let mut rng = crate::Rng::seed_from_u64(seed);
    let mut edges = Vec::new();
    for i in 0..n {
        for k in 0..n {
            if i != k && (directed || i < k) && rng.chance(p) {
                edges.push(Edge::new(i, k, rng.uniform(0.5, 2.0)));
            }
        }
    }
    Network::from_edges(n, directed, edges).unwrap()
}
