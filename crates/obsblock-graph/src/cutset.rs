//! Minimum vertex cutsets between the actuation nodes and the compromised nodes (Corollaries 1 and
//! 3 of the paper), by max-flow on the node-split network (Menger's theorem).
//!
//! # Direction
//! Influence flows along arcs `i -> k` (row `k` of `L` depends on `x_i`). A cutset must block every
//! directed path from an actuator to a compromised node; for undirected networks that is every path.
//! An arc from a compromised node back to an actuator is harmless.
//!
//! # Construction
//! Every node `v` becomes `v_in -> v_out` with capacity 1 (unbounded for actuators and compromised
//! nodes, which may not be cut); every arc `i -> k` becomes `i_out -> k_in` with unbounded capacity; a
//! source feeds every actuator and every compromised node drains into a sink. Dinic's algorithm
//! (breadth-first levels, iterative blocking flow, so no recursion depth limit) finds a maximum flow
//! in O(E sqrt(V)) for these unit-capacity networks; its value is the size of a minimum cutset.
//!
//! # Which minimum cutset
//! Among all minimum cutsets the one closest to the compromised nodes (the unique one whose
//! compromised side is smallest), read off the residual network from the sink. Everything is
//! processed in ascending node order, so the answer is a function of the network alone.

use crate::error::{CutsetError, Role};
use crate::network::Network;
use crate::roles::check_role;

/// A vertex cutset and the two sides it separates (0-based nodes, each list ascending).
///
/// Guarantees: `cut`, `actuator_side` and `compromised_side` partition the nodes; every actuator is
/// in `actuator_side`, every compromised node in `compromised_side`; no arc leads from
/// `actuator_side` into `compromised_side`. `compromised_side` is the smallest set with these
/// properties for this cut: the nodes that can still influence a compromised node once the cut is
/// removed (so `L[V_2, V_2]` has as few eigenvalues to avoid as possible). Nodes linked to neither
/// side go to `actuator_side`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cutset {
    /// `V_cut`: the nodes to block at instead of the compromised nodes.
    pub cut: Vec<usize>,
    /// `V_1`: holds every actuator and no compromised node.
    pub actuator_side: Vec<usize>,
    /// `V_2`: holds every compromised node and no actuator.
    pub compromised_side: Vec<usize>,
}

impl Cutset {
    /// Number of cut nodes `|V_cut|`.
    pub fn size(&self) -> usize {
        self.cut.len()
    }
}

/// Capacity standing for "unbounded"; any value above the number of nodes works.
fn unbounded(n: usize) -> u32 {
    u32::try_from(n + 1).unwrap_or(u32::MAX)
}

/// A flow network in adjacency-array form; arc `a ^ 1` is the reverse of arc `a`.
struct FlowNetwork {
    head: Vec<u32>,
    capacity: Vec<u32>,
    offsets: Vec<usize>,
    arcs_of: Vec<u32>,
}

impl FlowNetwork {
    fn build(vertices: usize, arcs: &[(usize, usize, u32)]) -> FlowNetwork {
        let mut head = Vec::with_capacity(2 * arcs.len());
        let mut capacity = Vec::with_capacity(2 * arcs.len());
        let mut tail = Vec::with_capacity(2 * arcs.len());
        for &(u, v, c) in arcs {
            head.extend([v as u32, u as u32]);
            tail.extend([u, v]);
            capacity.extend([c, 0]);
        }
        let mut offsets = vec![0usize; vertices + 1];
        for &t in &tail {
            offsets[t + 1] += 1;
        }
        for v in 0..vertices {
            offsets[v + 1] += offsets[v];
        }
        let mut next = offsets.clone();
        let mut arcs_of = vec![0u32; tail.len()];
        for (a, &t) in tail.iter().enumerate() {
            arcs_of[next[t]] = a as u32;
            next[t] += 1;
        }
        FlowNetwork {
            head,
            capacity,
            offsets,
            arcs_of,
        }
    }

    fn vertices(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Breadth-first levels from `s` over arcs with residual capacity; `None` if `t` is unreachable.
    fn levels(&self, s: usize, t: usize) -> Option<Vec<u32>> {
        let mut level = vec![u32::MAX; self.vertices()];
        let mut queue = std::collections::VecDeque::new();
        level[s] = 0;
        queue.push_back(s);
        while let Some(u) = queue.pop_front() {
            for &a in &self.arcs_of[self.offsets[u]..self.offsets[u + 1]] {
                let v = self.head[a as usize] as usize;
                if self.capacity[a as usize] > 0 && level[v] == u32::MAX {
                    level[v] = level[u] + 1;
                    queue.push_back(v);
                }
            }
        }
        (level[t] != u32::MAX).then_some(level)
    }

    /// Dinic's maximum flow from `s` to `t`; returns its value.
    fn max_flow(&mut self, s: usize, t: usize) -> u64 {
        let mut total = 0u64;
        while let Some(mut level) = self.levels(s, t) {
            let mut current = self.offsets[..self.vertices()].to_vec();
            let mut path: Vec<u32> = Vec::new();
            let mut u = s;
            loop {
                if u == t {
                    let bottleneck = path
                        .iter()
                        .map(|&a| self.capacity[a as usize])
                        .min()
                        .unwrap_or(0);
                    for &a in &path {
                        self.capacity[a as usize] -= bottleneck;
                        self.capacity[(a ^ 1) as usize] += bottleneck;
                    }
                    total += u64::from(bottleneck);
                    path.clear();
                    u = s;
                    continue;
                }
                let end = self.offsets[u + 1];
                let mut advanced = false;
                while current[u] < end {
                    let a = self.arcs_of[current[u]] as usize;
                    let v = self.head[a] as usize;
                    if self.capacity[a] > 0 && level[v] == level[u] + 1 {
                        path.push(a as u32);
                        u = v;
                        advanced = true;
                        break;
                    }
                    current[u] += 1;
                }
                if advanced {
                    continue;
                }
                // Dead end: remove u from the level graph and step back.
                level[u] = u32::MAX;
                match path.pop() {
                    None => break,
                    Some(a) => {
                        u = self.head[(a ^ 1) as usize] as usize;
                        current[u] += 1;
                    }
                }
            }
        }
        total
    }

    /// Vertices that can still reach `t` in the residual network.
    fn reaching(&self, t: usize) -> Vec<bool> {
        let mut seen = vec![false; self.vertices()];
        seen[t] = true;
        let mut stack = vec![t];
        while let Some(v) = stack.pop() {
            for &b in &self.arcs_of[self.offsets[v]..self.offsets[v + 1]] {
                // b: v -> u; its reverse b ^ 1: u -> v carries residual capacity into v.
                let u = self.head[b as usize] as usize;
                if !seen[u] && self.capacity[(b ^ 1) as usize] > 0 {
                    seen[u] = true;
                    stack.push(u);
                }
            }
        }
        seen
    }
}

/// A minimum set of nodes, none of them actuators or compromised, whose removal blocks every
/// directed path from an actuator to a compromised node; with the two sides it separates.
///
/// The cut is empty when no such path exists. Runs in O((n + arcs) sqrt(n)).
///
/// # Errors
/// [`CutsetError::Roles`] for an empty, out-of-range or repeated set;
/// [`CutsetError::ActuatorCompromised`] when a node is in both sets;
/// [`CutsetError::ActuatorAdjacentToCompromised`] when an arc leads from an actuator straight to a
/// compromised node (the first such pair in ascending order).
///
/// # Example
/// ```
/// use obsblock_graph::{Edge, Network, minimum_vertex_cutset};
/// // A path 1 - 2 - 3: node 2 separates node 1 from node 3.
/// let net = Network::from_edges(3, false, [Edge::unit(0, 1), Edge::unit(1, 2)]).unwrap();
/// let cut = minimum_vertex_cutset(&net, &[0], &[2]).unwrap();
/// assert_eq!(cut.cut, vec![1]);
/// ```
pub fn minimum_vertex_cutset(
    network: &Network,
    actuators: &[usize],
    compromised: &[usize],
) -> Result<Cutset, CutsetError> {
    let n = network.node_count();
    check_role(Role::Actuators, actuators, n, false)?;
    check_role(Role::Compromised, compromised, n, false)?;
    let mut is_actuator = vec![false; n];
    for &a in actuators {
        is_actuator[a] = true;
    }
    let mut is_compromised = vec![false; n];
    for &c in compromised {
        is_compromised[c] = true;
    }
    if let Some(node) = (0..n).find(|&v| is_actuator[v] && is_compromised[v]) {
        return Err(CutsetError::ActuatorCompromised { node });
    }
    for a in (0..n).filter(|&v| is_actuator[v]) {
        if let Some(&c) = network
            .out_neighbours(a)
            .iter()
            .find(|&&c| is_compromised[c])
        {
            return Err(CutsetError::ActuatorAdjacentToCompromised {
                actuator: a,
                compromised: c,
            });
        }
    }

    // Vertices: v_in = 2v, v_out = 2v + 1, source 2n, sink 2n + 1.
    let (source, sink) = (2 * n, 2 * n + 1);
    let inf = unbounded(n);
    let mut arcs =
        Vec::with_capacity(n + network.arc_count() + actuators.len() + compromised.len());
    for v in 0..n {
        let terminal = is_actuator[v] || is_compromised[v];
        arcs.push((2 * v, 2 * v + 1, if terminal { inf } else { 1 }));
    }
    for e in network.arcs() {
        // Arcs into actuators or out of compromised nodes never lie on a shortest useful path; keep
        // the flow network small by leaving them out.
        if !is_actuator[e.to] && !is_compromised[e.from] {
            arcs.push((2 * e.from + 1, 2 * e.to, inf));
        }
    }
    for v in 0..n {
        if is_actuator[v] {
            arcs.push((source, 2 * v, inf));
        }
        if is_compromised[v] {
            arcs.push((2 * v + 1, sink, inf));
        }
    }
    let mut flow = FlowNetwork::build(2 * n + 2, &arcs);
    flow.max_flow(source, sink);
    let reaches_sink = flow.reaching(sink);
    let cut: Vec<usize> = (0..n)
        .filter(|&v| reaches_sink[2 * v + 1] && !reaches_sink[2 * v])
        .collect();

    // V_2: nodes that can influence a compromised node along arcs avoiding the cut.
    let mut in_cut = vec![false; n];
    for &v in &cut {
        in_cut[v] = true;
    }
    let mut on_compromised_side = vec![false; n];
    let mut stack: Vec<usize> = compromised.to_vec();
    for &c in compromised {
        on_compromised_side[c] = true;
    }
    while let Some(k) = stack.pop() {
        for &i in network.in_neighbours(k) {
            if !in_cut[i] && !on_compromised_side[i] {
                on_compromised_side[i] = true;
                stack.push(i);
            }
        }
    }
    let compromised_side: Vec<usize> = (0..n).filter(|&v| on_compromised_side[v]).collect();
    let actuator_side: Vec<usize> = (0..n)
        .filter(|&v| !on_compromised_side[v] && !in_cut[v])
        .collect();
    Ok(Cutset {
        cut,
        actuator_side,
        compromised_side,
    })
}
