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
    /// `None` for undirected networks, whose incoming lists are the outgoing ones.
    incoming: Option<Adjacency>,
    outgoing: Adjacency,
}

/// Edge weights lie in `[1e-150, 1e150]`: the decompositions form norms and squares of the
/// Laplacian's entries, which overflow or underflow outside. A network's eigenvalues and gains
/// scale with its weights, so rescaling every weight by one factor loses nothing.
pub const WEIGHT_RANGE: (f64, f64) = (1e-150, 1e150);

/// One entry of a neighbour list under construction: the other end, the edge it comes from, the weight.
#[derive(Debug, Clone, Copy)]
struct Slot {
    node: u32,
    edge: u32,
    weight: f64,
}

/// Prefix sums of per-node counts: `offsets[v]..offsets[v + 1]` is node `v`'s range.
fn offsets_from_counts(mut counts: Vec<usize>) -> Vec<usize> {
    let mut total = 0;
    for c in counts.iter_mut() {
        let here = *c;
        *c = total;
        total += here;
    }
    counts.push(total);
    counts
}

impl Network {
    /// Build and validate a network on `nodes` nodes from 0-based edges.
    ///
    /// With `directed == false` every edge counts in both directions and `(i, k)`, `(k, i)` are the
    /// same edge. Runs in O(nodes + edges) plus sorting each neighbour list (O(d log d) for a node of
    /// degree d).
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
            if !(WEIGHT_RANGE.0..=WEIGHT_RANGE.1).contains(&e.weight) {
                return Err(GraphError::BadWeight {
                    edge: position,
                    from: e.from,
                    to: e.to,
                    weight: e.weight,
                });
            }
        }
        if nodes > u32::MAX as usize || edges.len() > u32::MAX as usize {
            return Err(GraphError::TooLarge {
                nodes,
                edges: edges.len(),
            });
        }
        // Outgoing lists: one scatter pass in edge order (so each list holds its edges in
        // ascending edge position), then a sort of each (short) list by neighbour.
        let mut counts = vec![0usize; nodes];
        for e in &edges {
            counts[e.from] += 1;
            if !directed {
                counts[e.to] += 1;
            }
        }
        let out_offsets = offsets_from_counts(counts);
        let arcs = out_offsets[nodes];
        let mut next = out_offsets[..nodes].to_vec();
        let mut slots = vec![
            Slot {
                node: 0,
                edge: 0,
                weight: 0.0
            };
            arcs
        ];
        for (j, e) in edges.iter().enumerate() {
            // In range by the checks above.
            let j = j as u32;
            slots[next[e.from]] = Slot {
                node: e.to as u32,
                edge: j,
                weight: e.weight,
            };
            next[e.from] += 1;
            if !directed {
                slots[next[e.to]] = Slot {
                    node: e.from as u32,
                    edge: j,
                    weight: e.weight,
                };
                next[e.to] += 1;
            }
        }
        drop(next);
        let mut out_nodes = Vec::with_capacity(arcs);
        let mut out_weights = Vec::with_capacity(arcs);
        for v in 0..nodes {
            let row = &mut slots[out_offsets[v]..out_offsets[v + 1]];
            if row.len() > 1 {
                row.sort_unstable_by_key(|s| (s.node, s.edge));
            }
            // Repeated arcs are adjacent, the earlier edge first.
            if let Some(w) = row.windows(2).find(|w| w[0].node == w[1].node) {
                let (first, second) = (w[0].edge as usize, w[1].edge as usize);
                let e = &edges[second];
                return Err(GraphError::DuplicateEdge {
                    first,
                    second,
                    from: e.from,
                    to: e.to,
                });
            }
            out_nodes.extend(row.iter().map(|s| s.node as usize));
            out_weights.extend(row.iter().map(|s| s.weight));
        }
        drop(slots);
        let outgoing = Adjacency {
            offsets: out_offsets,
            nodes: out_nodes,
            weights: out_weights,
        };
        // Undirected: the incoming lists are the outgoing ones. Directed: the transpose, filled in
        // ascending tail order, so already sorted.
        let incoming = directed.then(|| {
            let mut counts = vec![0usize; nodes];
            for &k in &outgoing.nodes {
                counts[k] += 1;
            }
            let offsets = offsets_from_counts(counts);
            let mut next = offsets[..nodes].to_vec();
            let mut in_nodes = vec![0usize; arcs];
            let mut in_weights = vec![0.0; arcs];
            for v in 0..nodes {
                for p in outgoing.range(v) {
                    let k = outgoing.nodes[p];
                    in_nodes[next[k]] = v;
                    in_weights[next[k]] = outgoing.weights[p];
                    next[k] += 1;
                }
            }
            Adjacency {
                offsets,
                nodes: in_nodes,
                weights: in_weights,
            }
        });
        Ok(Network {
            nodes,
            directed,
            edges,
            incoming,
            outgoing,
        })
    }

    /// The incoming lists (the outgoing ones when undirected).
    fn incoming(&self) -> &Adjacency {
        self.incoming.as_ref().unwrap_or(&self.outgoing)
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

    /// The weights of [`Network::edges`], in the same order.
    pub fn weights(&self) -> Vec<f64> {
        self.edges.iter().map(|e| e.weight).collect()
    }

    /// Number of edges as given (an undirected edge counts once).
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Number of directed arcs (an undirected edge counts twice); the off-diagonal entries of `L`.
    pub fn arc_count(&self) -> usize {
        self.outgoing.nodes.len()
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
        &self.incoming().nodes[self.incoming().range(k)]
    }

    /// The weights of the arcs into `k`, matching [`Network::in_neighbours`].
    ///
    /// # Panics
    /// If `k >= node_count()`.
    pub fn in_weights(&self, k: usize) -> &[f64] {
        &self.incoming().weights[self.incoming().range(k)]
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
