//! Maximum sets of node-disjoint paths from the actuators to the compromised nodes, by augmenting
//! paths (Ford–Fulkerson) on the node-split residual network, kept implicit.
//!
//! # The split network
//! Node `v` has an entry state `(v, in)` and an exit state `(v, out)` joined by a unit-capacity arc
//! (unbounded for actuators and compromised nodes); every arc `i -> k` of the network joins
//! `(i, out)` to `(k, in)` with unbounded capacity. Arcs into actuators and out of compromised nodes
//! are left out (a path through them could start or end there instead), so every remaining arc
//! carries at most one unit and the flow is described by two arrays: for a node `v` that is neither
//! actuator nor compromised, `pred[v]` and `succ[v]` are the nodes its unit of flow comes from and
//! goes to (`NONE` when it carries none). Nothing else is stored: the residual arcs are read off the
//! network's neighbour lists and these arrays, so memory is O(n) beyond the network.
//!
//! # Residual moves
//! * `(i, out) -> (k, in)` along every arc `i -> k` (unbounded capacity, always residual);
//! * `(v, in) -> (v, out)` when `v` carries no flow; `(v, out) -> (v, in)` when it does;
//! * `(k, in) -> (pred[k], out)`: cancelling the flow on the arc `pred[k] -> k`.
//!
//! Reaching `(c, in)` for a compromised `c` reaches the sink. Each augmentation is a bidirectional
//! breadth-first search (from the actuators forwards and the compromised nodes backwards, growing
//! the smaller frontier, stopping where they meet), so it costs at most O(n + arcs) and usually far
//! less on large networks; the number of augmentations is the size of the minimum cutset.

use crate::network::Network;

const NONE: usize = usize::MAX;

/// Flow state of the split network; see the module docs.
pub(crate) struct DisjointPaths<'a> {
    network: &'a Network,
    is_actuator: &'a [bool],
    is_compromised: &'a [bool],
    pred: Vec<usize>,
    succ: Vec<usize>,
}

/// State ids: `(v, in) = 2v`, `(v, out) = 2v + 1`.
fn entry(v: usize) -> usize {
    2 * v
}

fn exit(v: usize) -> usize {
    2 * v + 1
}

fn is_exit(x: usize) -> bool {
    x & 1 == 1
}

impl<'a> DisjointPaths<'a> {
    pub(crate) fn new(
        network: &'a Network,
        is_actuator: &'a [bool],
        is_compromised: &'a [bool],
    ) -> Self {
        let n = network.node_count();
        DisjointPaths {
            network,
            is_actuator,
            is_compromised,
            pred: vec![NONE; n],
            succ: vec![NONE; n],
        }
    }

    fn terminal(&self, v: usize) -> bool {
        self.is_actuator[v] || self.is_compromised[v]
    }

    fn carries_flow(&self, v: usize) -> bool {
        self.pred[v] != NONE
    }

    /// Augment until no augmenting path is left; returns the number of disjoint paths.
    pub(crate) fn maximize(&mut self) -> usize {
        let mut search = Search::new(2 * self.network.node_count());
        let mut paths = 0;
        while let Some(path) = self.augmenting_path(&mut search) {
            self.augment(&path);
            paths += 1;
        }
        paths
    }

    /// Residual moves out of state `x`, passed to `f`.
    fn successors(&self, x: usize, mut f: impl FnMut(usize)) {
        let v = x / 2;
        if is_exit(x) {
            if self.is_compromised[v] {
                return;
            }
            for &k in self.network.out_neighbours(v) {
                if !self.is_actuator[k] {
                    f(entry(k));
                }
            }
            if !self.terminal(v) && self.carries_flow(v) {
                f(entry(v));
            }
        } else if self.terminal(v) {
            // Actuator entries are never used; compromised entries lead straight to the sink.
        } else if !self.carries_flow(v) {
            f(exit(v));
        } else if !self.is_actuator[self.pred[v]] {
            f(exit(self.pred[v]));
        }
    }

    /// States with a residual move into state `y`, passed to `f`. Moves out of actuator exits and
    /// compromised entries are left out: those states start or end every search anyway.
    fn predecessors(&self, y: usize, mut f: impl FnMut(usize)) {
        let v = y / 2;
        if !is_exit(y) {
            if self.is_actuator[v] {
                return;
            }
            for &i in self.network.in_neighbours(v) {
                if !self.is_compromised[i] {
                    f(exit(i));
                }
            }
            if !self.terminal(v) && self.carries_flow(v) {
                f(exit(v));
            }
        } else if !self.terminal(v) {
            if !self.carries_flow(v) {
                f(entry(v));
            } else if !self.is_compromised[self.succ[v]] {
                f(entry(self.succ[v]));
            }
        }
    }

    /// An augmenting path as a sequence of states from an actuator's exit to a compromised node's
    /// entry, by bidirectional breadth-first search: the side with the smaller frontier grows by
    /// one level until the two meet. (Any augmenting path will do: each adds one unit of flow.)
    fn augmenting_path(&self, search: &mut Search) -> Option<Vec<usize>> {
        let n = self.network.node_count();
        search.round += 1;
        let round = search.round;
        let mut forward: Vec<usize> = Vec::new();
        let mut backward: Vec<usize> = Vec::new();
        for v in 0..n {
            if self.is_actuator[v] {
                search.seen_forward[exit(v)] = round;
                search.link[exit(v)].0 = NONE;
                forward.push(exit(v));
            }
            if self.is_compromised[v] {
                search.seen_backward[entry(v)] = round;
                search.link[entry(v)].1 = NONE;
                backward.push(entry(v));
            }
        }
        let mut next = Vec::new();
        loop {
            if forward.is_empty() || backward.is_empty() {
                return None;
            }
            let mut meet = None;
            next.clear();
            if forward.len() <= backward.len() {
                for &x in &forward {
                    self.successors(x, |y| {
                        if meet.is_none() && search.seen_forward[y] != round {
                            search.seen_forward[y] = round;
                            search.link[y].0 = x;
                            if search.seen_backward[y] == round {
                                meet = Some(y);
                            }
                            next.push(y);
                        }
                    });
                    if meet.is_some() {
                        break;
                    }
                }
                std::mem::swap(&mut forward, &mut next);
            } else {
                for &y in &backward {
                    self.predecessors(y, |x| {
                        if meet.is_none() && search.seen_backward[x] != round {
                            search.seen_backward[x] = round;
                            search.link[x].1 = y;
                            if search.seen_forward[x] == round {
                                meet = Some(x);
                            }
                            next.push(x);
                        }
                    });
                    if meet.is_some() {
                        break;
                    }
                }
                std::mem::swap(&mut backward, &mut next);
            }
            if let Some(m) = meet {
                let mut path = Vec::new();
                let mut x = m;
                while x != NONE {
                    path.push(x);
                    x = search.link[x].0;
                }
                path.reverse();
                let mut y = search.link[m].1;
                while y != NONE {
                    path.push(y);
                    y = search.link[y].1;
                }
                return Some(path);
            }
        }
    }

    /// Push one unit along a path of states.
    fn augment(&mut self, path: &[usize]) {
        for pair in path.windows(2) {
            let (x, y) = (pair[0], pair[1]);
            let (u, v) = (x / 2, y / 2);
            if u == v {
                // Split arcs: the flow through the node is set or cleared by the neighbouring moves.
                continue;
            }
            if is_exit(x) {
                // Forward arc u -> v.
                if !self.terminal(u) {
                    self.succ[u] = v;
                }
                if !self.terminal(v) {
                    self.pred[v] = u;
                }
            } else {
                // Cancelled arc v -> u (from (u, in) back to (v, out)); a later or earlier move
                // that re-routes the flow has already set, or will set, the new neighbour.
                if self.succ[v] == u {
                    self.succ[v] = NONE;
                }
                if self.pred[u] == v {
                    self.pred[u] = NONE;
                }
            }
        }
    }

    /// States that can still reach the sink in the residual network, found backwards from the
    /// compromised nodes' entry states.
    pub(crate) fn reaching_sink(&self) -> Vec<bool> {
        let n = self.network.node_count();
        let mut seen = vec![false; 2 * n];
        let mut stack: Vec<usize> = Vec::new();
        for c in (0..n).filter(|&v| self.is_compromised[v]) {
            seen[entry(c)] = true;
            stack.push(entry(c));
        }
        while let Some(y) = stack.pop() {
            self.predecessors(y, |x| {
                if !seen[x] {
                    seen[x] = true;
                    stack.push(x);
                }
            });
        }
        seen
    }
}

/// Scratch space of the searches, reused across augmentations (`round` stamps mark what the
/// current search has seen, so nothing is cleared between searches).
struct Search {
    round: u32,
    seen_forward: Vec<u32>,
    seen_backward: Vec<u32>,
    /// Per state: the forward parent and the backward successor.
    link: Vec<(usize, usize)>,
}

impl Search {
    fn new(states: usize) -> Self {
        Search {
            round: 0,
            seen_forward: vec![0; states],
            seen_backward: vec![0; states],
            link: vec![(NONE, NONE); states],
        }
    }
}
