//! The weighted digraph [`Network`]: validated construction in O(nodes + edges), neighbour lists
//! sorted by node, connectivity queries.
//!
//! An edge `(i, k, w)` means node `i` influences node `k` with weight `w > 0` (row `k` of the
//! Laplacian holds `-w` in column `i`). An undirected network stores each edge once and treats it as
//! both directions.

use crate::error::GraphError;

/// One edge: `from` influences `to` with weight `weight` (0-based nodes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Tail: the influencing node (0-based).
    pub from: usize,
    /// Head: the influenced node (0-based).
    pub to: usize,
    /// Coupling strength, finite and `> 0`.
    pub weight: f64,
}

impl Edge {
    /// An edge with the given weight.
    pub fn new(from: usize, to: usize, weight: f64) -> Self {
        Self { from, to, weight }
    }

    /// An edge of weight 1.
    pub fn unit(from: usize, to: usize) -> Self {
        Self {
            from,
            to,
            weight: 1.0,
        }
    }
}

/// Compressed neighbour lists: the neighbours of node `v` are `nodes[offsets[v]..offsets[v + 1]]`,
/// ascending, with the matching `weights`.
#[derive(Debug, Clone, PartialEq)]
struct Adjacency {
    offsets: Vec<usize>,
    nodes: Vec<usize>,
    weights: Vec<f64>,
}

impl Adjacency {
    fn range(&self, v: usize) -> std::ops::Range<usize> {
        self.offsets[v]..self.offsets[v + 1]
    }
}

/// A weighted digraph on nodes `0..n` (1-based `1..=n` in files and messages).
///
/// Built only through [`Network::from_edges`], so every network satisfies: at least one node, every
/// edge inside the node range, no self-loop, every weight finite and `> 0`, no repeated edge.
/// Isolated nodes are allowed (a node may have no edge); operations that need links check with
/// [`Network::require_no_isolated_nodes`] or [`Network::require_weakly_connected`].
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    nodes: usize,
    directed: bool,
    edges: Vec<Edge>,
    incoming: Adjacency,
    outgoing: Adjacency,
}

/// Stable counting sort of arc ids by a key in `0..buckets`; returns the permuted ids and offsets.
fn counting_sort(
    ids: &[usize],
    buckets: usize,
    key: impl Fn(usize) -> usize,
) -> (Vec<usize>, Vec<usize>) {
    let mut offsets = vec![0usize; buckets + 1];
    for &a in ids {
        offsets[key(a) + 1] += 1;
    }
    for v in 0..buckets {
        offsets[v + 1] += offsets[v];
    }
    let mut next = offsets.clone();
    let mut out = vec![0usize; ids.len()];
    for &a in ids {
        let b = key(a);
        out[next[b]] = a;
        next[b] += 1;
    }
    (out, offsets)
}

impl Network {
    /// Build and validate a network on `nodes` nodes from 0-based edges.
    ///
    /// With `directed == false` every edge counts in both directions and `(i, k)`, `(k, i)` are the
    /// same edge. Runs in O(nodes + edges) (two stable counting sorts per direction).
    ///
    /// # Errors
    /// The first problem found, in edge order: [`GraphError::EmptyNetwork`],
    /// [`GraphError::NodeOutOfRange`], [`GraphError::SelfLoop`], [`GraphError::BadWeight`]; then
    /// [`GraphError::DuplicateEdge`] naming both positions.
    pub fn from_edges(
        nodes: usize,
        directed: bool,
        edges: impl IntoIterator<Item = Edge>,
    ) -> Result<Network, GraphError> {
        if nodes == 0 {
            return Err(GraphError::EmptyNetwork);
        }
        let edges: Vec<Edge> = edges.into_iter().collect();
        for (position, e) in edges.iter().enumerate() {
            for node in [e.from, e.to] {
                if node >= nodes {
                    return Err(GraphError::NodeOutOfRange {
                        edge: position,
                        node,
                        nodes,
                    });
                }
            }
            if e.from == e.to {
                return Err(GraphError::SelfLoop {
                    edge: position,
                    node: e.from,
                });
            }
            if !(e.weight.is_finite() && e.weight > 0.0) {
                return Err(GraphError::BadWeight {
                    edge: position,
                    from: e.from,
                    to: e.to,
                    weight: e.weight,
                });
            }
        }
        // Arcs: arc 2j (or j when directed) is edge j forwards, arc 2j + 1 is edge j backwards.
        let arc_count = if directed {
            edges.len()
        } else {
            2 * edges.len()
        };
        let edge_of = |a: usize| if directed { a } else { a / 2 };
        let tail = |a: usize| {
            let e = &edges[edge_of(a)];
            if directed || a.is_multiple_of(2) {
                e.from
            } else {
                e.to
            }
        };
        let head = |a: usize| {
            let e = &edges[edge_of(a)];
            if directed || a.is_multiple_of(2) {
                e.to
            } else {
                e.from
            }
        };
        let ids: Vec<usize> = (0..arc_count).collect();
        // Outgoing lists sorted by (tail, head): sort by head, then stably by tail.
        let (by_head, _) = counting_sort(&ids, nodes, head);
        let (out_order, out_offsets) = counting_sort(&by_head, nodes, tail);
        // Repeated arcs are adjacent in (tail, head) order; among equal arcs, ids are ascending.
        if let Some(w) = out_order
            .windows(2)
            .find(|w| tail(w[0]) == tail(w[1]) && head(w[0]) == head(w[1]))
        {
            let (first, second) = (edge_of(w[0]), edge_of(w[1]));
            let e = &edges[second];
            return Err(GraphError::DuplicateEdge {
                first,
                second,
                from: e.from,
                to: e.to,
            });
        }
        let (by_tail, _) = counting_sort(&ids, nodes, tail);
        let (in_order, in_offsets) = counting_sort(&by_tail, nodes, head);
        let weight = |a: usize| edges[edge_of(a)].weight;
        let outgoing = Adjacency {
            nodes: out_order.iter().map(|&a| head(a)).collect(),
            weights: out_order.iter().map(|&a| weight(a)).collect(),
            offsets: out_offsets,
        };
        let incoming = Adjacency {
            nodes: in_order.iter().map(|&a| tail(a)).collect(),
            weights: in_order.iter().map(|&a| weight(a)).collect(),
            offsets: in_offsets,
        };
        Ok(Network {
            nodes,
            directed,
            edges,
            incoming,
            outgoing,
        })
    }

    /// Number of nodes `n`.
    pub fn node_count(&self) -> usize {
        self.nodes
    }

    /// Whether edges are one-way.
    pub fn is_directed(&self) -> bool {
        self.directed
    }

    /// The edges as given (an undirected edge appears once).
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// Number of edges as given (an undirected edge counts once).
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Number of directed arcs (an undirected edge counts twice); the off-diagonal entries of `L`.
    pub fn arc_count(&self) -> usize {
        self.incoming.nodes.len()
    }

    /// Every arc `(from, to, weight)` in the direction influence flows, sorted by `(from, to)`.
    pub fn arcs(&self) -> impl Iterator<Item = Edge> + '_ {
        (0..self.nodes).flat_map(move |i| {
            let r = self.outgoing.range(i);
            self.outgoing.nodes[r.clone()]
                .iter()
                .zip(&self.outgoing.weights[r])
                .map(move |(&k, &w)| Edge::new(i, k, w))
        })
    }

    /// The in-neighbours of node `k` (nodes `i` with an arc `i -> k`), ascending.
    ///
    /// # Panics
    /// If `k >= node_count()`.
    pub fn in_neighbours(&self, k: usize) -> &[usize] {
        &self.incoming.nodes[self.incoming.range(k)]
    }

    /// The weights of the arcs into `k`, matching [`Network::in_neighbours`].
    ///
    /// # Panics
    /// If `k >= node_count()`.
    pub fn in_weights(&self, k: usize) -> &[f64] {
        &self.incoming.weights[self.incoming.range(k)]
    }

    /// The out-neighbours of node `i` (nodes `k` with an arc `i -> k`), ascending.
    ///
    /// # Panics
    /// If `i >= node_count()`.
    pub fn out_neighbours(&self, i: usize) -> &[usize] {
        &self.outgoing.nodes[self.outgoing.range(i)]
    }

    /// The weights of the arcs out of `i`, matching [`Network::out_neighbours`].
    ///
    /// # Panics
    /// If `i >= node_count()`.
    pub fn out_weights(&self, i: usize) -> &[f64] {
        &self.outgoing.weights[self.outgoing.range(i)]
    }

    /// Weighted in-degree of `k`: the diagonal entry `L[k][k]`.
    ///
    /// # Panics
    /// If `k >= node_count()`.
    pub fn in_strength(&self, k: usize) -> f64 {
        self.in_weights(k).iter().sum()
    }

    /// The weight of the arc `from -> to`, if there is one (binary search, O(log degree)).
    ///
    /// # Panics
    /// If `from >= node_count()`.
    pub fn arc_weight(&self, from: usize, to: usize) -> Option<f64> {
        let r = self.outgoing.range(from);
        let pos = self.outgoing.nodes[r.clone()].binary_search(&to).ok()?;
        Some(self.outgoing.weights[r.start + pos])
    }

    /// Nodes with no arc in or out, ascending.
    pub fn isolated_nodes(&self) -> Vec<usize> {
        (0..self.nodes)
            .filter(|&v| self.in_neighbours(v).is_empty() && self.out_neighbours(v).is_empty())
            .collect()
    }

    /// Error unless every node has at least one edge (a single-node network passes).
    ///
    /// # Errors
    /// [`GraphError::IsolatedNodes`] naming them.
    pub fn require_no_isolated_nodes(&self) -> Result<(), GraphError> {
        let isolated = if self.nodes == 1 {
            Vec::new()
        } else {
            self.isolated_nodes()
        };
        if isolated.is_empty() {
            Ok(())
        } else {
            Err(GraphError::IsolatedNodes { nodes: isolated })
        }
    }

    /// Weakly connected component label of every node (components numbered from 0 in order of
    /// their smallest node), and the number of components.
    pub fn weak_components(&self) -> (Vec<usize>, usize) {
        const NONE: usize = usize::MAX;
        let mut label = vec![NONE; self.nodes];
        let mut count = 0;
        let mut stack = Vec::new();
        for start in 0..self.nodes {
            if label[start] != NONE {
                continue;
            }
            label[start] = count;
            stack.push(start);
            while let Some(v) = stack.pop() {
                for &u in self.in_neighbours(v).iter().chain(self.out_neighbours(v)) {
                    if label[u] == NONE {
                        label[u] = count;
                        stack.push(u);
                    }
                }
            }
            count += 1;
        }
        (label, count)
    }

    /// Whether the network is connected when edge directions are ignored.
    pub fn is_weakly_connected(&self) -> bool {
        self.weak_components().1 == 1
    }

    /// Error unless the network is weakly connected.
    ///
    /// # Errors
    /// [`GraphError::NotConnected`] with the number of components and a node cut off from node 1.
    pub fn require_weakly_connected(&self) -> Result<(), GraphError> {
        let (label, components) = self.weak_components();
        match label.iter().position(|&c| c != 0) {
            None => Ok(()),
            Some(unreachable) => Err(GraphError::NotConnected {
                components,
                unreachable,
            }),
        }
    }

    /// Whether every node can influence every other along arcs (always equal to weak connectivity
    /// for undirected networks).
    pub fn is_strongly_connected(&self) -> bool {
        let all = |seen: Vec<bool>| seen.iter().all(|&s| s);
        all(self.reachable(&[0], |v| self.out_neighbours(v)))
            && all(self.reachable(&[0], |v| self.in_neighbours(v)))
    }

    /// Nodes reachable from `sources` following `next`, as a mask.
    pub(crate) fn reachable<'a>(
        &'a self,
        sources: &[usize],
        next: impl Fn(usize) -> &'a [usize],
    ) -> Vec<bool> {
        let mut seen = vec![false; self.nodes];
        let mut stack: Vec<usize> = Vec::new();
        for &s in sources {
            if !seen[s] {
                seen[s] = true;
                stack.push(s);
            }
        }
        while let Some(v) = stack.pop() {
            for &u in next(v) {
                if !seen[u] {
                    seen[u] = true;
                    stack.push(u);
                }
            }
        }
        seen
    }

    /// The same network with new weights, one per edge in [`Network::edges`] order.
    ///
    /// # Errors
    /// [`GraphError::BadWeight`] for a weight that is not finite and `> 0`.
    ///
    /// # Panics
    /// If `weights` does not have one entry per edge.
    pub fn with_weights(&self, weights: &[f64]) -> Result<Network, GraphError> {
        assert_eq!(weights.len(), self.edges.len(), "one weight per edge");
        let edges = self
            .edges
            .iter()
            .zip(weights)
            .map(|(e, &w)| Edge::new(e.from, e.to, w));
        Network::from_edges(self.nodes, self.directed, edges)
    }
}
