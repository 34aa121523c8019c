//! Watts–Strogatz small-world networks.

use super::edge_set::EdgeSet;
use super::{GenerateError, from_pairs, require_nodes};
use crate::network::Network;
use crate::rng::Rng;

/// A Watts–Strogatz network: the ring lattice where node `i` links to its `k / 2` nearest
/// neighbours on each side, then each lattice edge `(i, i + j)` (taken `j = 1..=k/2` outer,
/// `i = 0..n` inner, as in Watts and Strogatz 1998) is rewired with probability `p` to `(i, w)`,
/// `w` uniform among the nodes not yet linked to `i`. Undirected, `n k / 2` edges, no repeats;
/// not necessarily connected for large `p`. O(n k) expected time.
///
/// # Errors
/// `k` odd or zero, `k >= n`, or `p` outside `[0, 1]`.
pub fn watts_strogatz(rng: &mut Rng, n: usize, k: usize, p: f64) -> Result<Network, GenerateError> {
    if k == 0 || k % 2 == 1 {
        return Err(GenerateError::invalid(
            "degree",
            k,
            "the lattice degree must be even and at least 2",
        ));
    }
    require_nodes(n, k + 1, "a Watts–Strogatz network of this degree")?;
    if !(0.0..=1.0).contains(&p) {
        return Err(GenerateError::invalid(
            "rewire",
            p,
            "a probability in [0, 1]",
        ));
    }
    let half = k / 2;
    let mut pairs = Vec::with_capacity(n * half);
    let mut set = EdgeSet::with_capacity(n, false, n * half);
    for j in 1..=half {
        for i in 0..n {
            let t = (i + j) % n;
            pairs.push((i, t));
            set.insert(i, t);
        }
    }
    let mut degree = vec![k; n];
    for pair in pairs.iter_mut() {
        let (i, t) = *pair;
        if !rng.chance(p) || degree[i] >= n - 1 {
            continue;
        }
        let w = loop {
            let w = rng.index(n);
            if w != i && !set.contains(i, w) {
                break w;
            }
        };
        set.remove(i, t);
        set.insert(i, w);
        degree[t] -= 1;
        degree[w] += 1;
        *pair = (i, w);
    }
    from_pairs(n, false, pairs)
}
