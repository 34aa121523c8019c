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
    for j in 1..=half {
        for i in 0..n {
            pairs.push((i, (i + j) % n));
        }
    }
    let expected_rewired = (p * (n * half) as f64) as usize + 16;
    let mut current = CurrentEdges::new(n, half, expected_rewired);
    let mut degree = vec![k; n];
    for pair in pairs.iter_mut() {
        let (i, t) = *pair;
        if !rng.chance(p) || degree[i] >= n - 1 {
            continue;
        }
        let w = loop {
            let w = rng.index(n);
            if w != i && !current.contains(i, w) {
                break w;
            }
        };
        current.remove(i, t);
        current.insert(i, w);
        degree[t] -= 1;
        degree[w] += 1;
        *pair = (i, w);
    }
    from_pairs(n, false, pairs)
}

/// The edges of the network being rewired: the ring lattice (known by arithmetic) minus the
/// lattice edges rewired away, plus the edges rewired in. Only the changes are stored, so the
/// hash sets hold about `p n k / 2` pairs instead of all `n k / 2`.
struct CurrentEdges {
    n: usize,
    half: usize,
    removed: EdgeSet,
    added: EdgeSet,
}

impl CurrentEdges {
    fn new(n: usize, half: usize, capacity: usize) -> Self {
        CurrentEdges {
            n,
            half,
            removed: EdgeSet::with_capacity(n, false, capacity),
            added: EdgeSet::with_capacity(n, false, capacity),
        }
    }

    /// Whether `{i, w}` is a lattice edge: ring distance between 1 and `k / 2`.
    fn in_lattice(&self, i: usize, w: usize) -> bool {
        let d = i.abs_diff(w);
        let d = d.min(self.n - d);
        (1..=self.half).contains(&d)
    }

    fn contains(&self, i: usize, w: usize) -> bool {
        if self.in_lattice(i, w) {
            !self.removed.contains(i, w)
        } else {
            self.added.contains(i, w)
        }
    }

    fn remove(&mut self, i: usize, w: usize) {
        if self.in_lattice(i, w) {
            self.removed.insert(i, w);
        } else {
            self.added.remove(i, w);
        }
    }

    fn insert(&mut self, i: usize, w: usize) {
        if self.in_lattice(i, w) {
            self.removed.remove(i, w);
        } else {
            self.added.insert(i, w);
        }
    }
}
