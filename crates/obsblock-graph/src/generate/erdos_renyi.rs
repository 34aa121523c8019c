//! Erdős–Rényi `G(n, M)`: exactly `M` distinct edges, uniformly among all such networks (or, when
//! forced connected, a uniform random spanning structure plus uniformly chosen further edges).

use super::edge_set::EdgeSet;
use super::{GenerateError, from_pairs, require_nodes};
use crate::network::Network;
use crate::rng::Rng;

/// A uniform random network with `n` nodes and exactly `edges` edges (arcs when `directed`).
///
/// With `connected`, the first edges form a uniform random recursive spanning tree (undirected) or
/// a random directed cycle through every node (directed, so the result is strongly connected); the
/// rest are uniform among the remaining pairs. That needs `edges >= n - 1` (undirected) or
/// `edges >= n` (directed, `n >= 2`).
///
/// Sparse requests draw random pairs and reject repeats (expected O(edges)); requests for more
/// than half of all pairs walk the pairs once with selection sampling (O(n^2) = O(edges)).
///
/// # Errors
/// No nodes, more edges than pairs, or too few edges for a connected network.
pub fn erdos_renyi(
    rng: &mut Rng,
    n: usize,
    edges: usize,
    directed: bool,
    connected: bool,
) -> Result<Network, GenerateError> {
    require_nodes(n, 1, "an Erdős–Rényi network")?;
    let pairs_total = if directed {
        n as u128 * (n as u128 - 1)
    } else {
        n as u128 * (n as u128 - 1) / 2
    };
    if edges as u128 > pairs_total {
        return Err(GenerateError::invalid(
            "edges",
            edges,
            format!(
                "{n} nodes have only {pairs_total} distinct {}",
                if directed { "arcs" } else { "edges" }
            ),
        ));
    }
    let mut set = EdgeSet::with_capacity(n, directed, edges);
    let mut pairs: Vec<(usize, usize)> = Vec::with_capacity(edges);
    if connected && n > 1 {
        let needed = if directed { n } else { n - 1 };
        if edges < needed {
            return Err(GenerateError::invalid(
                "edges",
                edges,
                format!("a connected network on {n} nodes needs at least {needed} edges"),
            ));
        }
        let mut order: Vec<usize> = (0..n).collect();
        rng.shuffle(&mut order);
        if directed {
            for j in 0..n {
                pairs.push((order[j], order[(j + 1) % n]));
            }
        } else {
            for j in 1..n {
                pairs.push((order[rng.index(j)], order[j]));
            }
        }
        for &(i, k) in &pairs {
            set.insert(i, k);
        }
    }
    let missing = edges - pairs.len();
    let free = pairs_total - pairs.len() as u128;
    if (missing as u128) * 2 <= free {
        while pairs.len() < edges {
            let i = rng.index(n);
            let k = rng.index(n);
            if i != k && set.insert(i, k) {
                pairs.push((i, k));
            }
        }
    } else {
        // Dense: Knuth's selection sampling over the pairs not yet used, in (i, k) order.
        let mut needed = missing as u128;
        let mut left = free;
        for i in 0..n {
            let ks = if directed { 0 } else { i + 1 };
            for k in ks..n {
                if i == k || set.contains(i, k) {
                    continue;
                }
                if (u128::from(rng.below(u64::try_from(left).unwrap_or(u64::MAX)))) < needed {
                    pairs.push((i, k));
                    needed -= 1;
                }
                left -= 1;
            }
        }
    }
    from_pairs(n, directed, pairs)
}
