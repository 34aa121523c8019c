//! A hash set of node pairs for duplicate checks in the random generators. Membership only: the
//! iteration order of the set is never used, so results do not depend on hashing.

use std::collections::HashSet;
use std::hash::{BuildHasherDefault, Hasher};

/// Hashes one `u64` key with the SplitMix64 finalizer (`rng::mix64`: fast, and mixes into high
/// and low bits).
#[derive(Default)]
pub(crate) struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        crate::rng::mix64(self.0)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = self.0.rotate_left(8) ^ u64::from(b);
        }
    }

    fn write_u64(&mut self, x: u64) {
        self.0 = x;
    }
}

/// The set of edges placed so far, keyed by `(from, to)`, or `(min, max)` when undirected.
pub(crate) struct EdgeSet {
    nodes: u64,
    directed: bool,
    set: HashSet<u64, BuildHasherDefault<PairHasher>>,
}

impl EdgeSet {
    pub(crate) fn with_capacity(nodes: usize, directed: bool, capacity: usize) -> Self {
        Self {
            nodes: nodes as u64,
            directed,
            set: HashSet::with_capacity_and_hasher(capacity, Default::default()),
        }
    }

    fn key(&self, i: usize, k: usize) -> u64 {
        let (a, b) = if self.directed || i < k {
            (i, k)
        } else {
            (k, i)
        };
        a as u64 * self.nodes + b as u64
    }

    /// Insert; `false` if the edge was already there.
    pub(crate) fn insert(&mut self, i: usize, k: usize) -> bool {
        let key = self.key(i, k);
        self.set.insert(key)
    }

    /// Remove; `false` if the edge was not there.
    pub(crate) fn remove(&mut self, i: usize, k: usize) -> bool {
        let key = self.key(i, k);
        self.set.remove(&key)
    }

    pub(crate) fn contains(&self, i: usize, k: usize) -> bool {
        self.set.contains(&self.key(i, k))
    }
}
