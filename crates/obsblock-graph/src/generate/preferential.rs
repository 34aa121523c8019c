//! Barabási–Albert preferential attachment.

use super::{GenerateError, from_pairs, require_nodes};
use crate::network::Network;
use crate::rng::Rng;

/// A Barabási–Albert network: start from the complete network on the first `m + 1` nodes, then
/// each further node links to `m` distinct earlier nodes chosen with probability proportional to
/// their degree (uniform draws from the list of edge endpoints, repeats redrawn). Undirected,
/// connected, `m (m + 1) / 2 + (n - m - 1) m` edges, O(n m) expected time.
///
/// # Errors
/// `m == 0`, or `n < m + 1`.
pub fn barabasi_albert(rng: &mut Rng, n: usize, m: usize) -> Result<Network, GenerateError> {
    if m == 0 {
        return Err(GenerateError::invalid(
            "degree",
            m,
            "each new node needs at least one edge",
        ));
    }
    require_nodes(
        n,
        m.saturating_add(1),
        "a Barabási–Albert network with this many edges per node",
    )?;
    let edges = m * (m + 1) / 2 + (n - m - 1) * m;
    let mut pairs = Vec::with_capacity(edges);
    let mut ends: Vec<usize> = Vec::with_capacity(2 * edges);
    for k in 1..=m {
        for i in 0..k {
            pairs.push((i, k));
            ends.extend([i, k]);
        }
    }
    let mut targets: Vec<usize> = Vec::with_capacity(m);
    for v in (m + 1)..n {
        targets.clear();
        while targets.len() < m {
            let t = ends[rng.index(ends.len())];
            if !targets.contains(&t) {
                targets.push(t);
            }
        }
        for &t in &targets {
            pairs.push((t, v));
            ends.extend([t, v]);
        }
    }
    from_pairs(n, false, pairs)
}
