//! Seeded, reproducible random networks, weights and role assignments for tests and benchmarks.
//!
//! Every generator draws from a caller-provided [`Rng`], uses integer arithmetic or exactly rounded
//! floating point only, and iterates in a fixed order, so the same seed gives the same network on
//! every platform. Every generator runs in O(nodes + edges) time and memory; none loops over all
//! node pairs unless the requested network is dense enough that edges ~ pairs.
//!
//! | family | function | directed | notes |
//! |---|---|---|---|
//! | Erdős–Rényi `G(n, M)` | [`erdos_renyi`] | either | exactly `M` edges, optionally forced connected |
//! | Watts–Strogatz | [`watts_strogatz`] | no | ring lattice of even degree `k`, rewiring probability `p` |
//! | Barabási–Albert | [`barabasi_albert`] | no | `m` edges per new node, preferential attachment |
//! | ring, path, grid | [`ring`], [`path`], [`grid`] | ring, path: either | deterministic |
//!
//! All generators give unit weights; [`random_weights`] redraws them, [`random_roles`] picks
//! actuators, sensors and compromised nodes.
//!
//! ```
//! use obsblock_graph::Rng;
//! use obsblock_graph::generate::{RoleOverlap, random_roles, random_weights, watts_strogatz};
//!
//! let mut rng = Rng::seed_from_u64(7);
//! let net = watts_strogatz(&mut rng, 1000, 6, 0.1)?;
//! let net = random_weights(&mut rng, &net, 0.5, 2.0)?;
//! let roles = random_roles(&mut rng, &net, 3, 10, 2, RoleOverlap::SensorsAnywhere)?;
//! assert_eq!((net.edge_count(), roles.actuators().len()), (3000, 3));
//! // Same seed, same network.
//! let again = watts_strogatz(&mut Rng::seed_from_u64(7), 1000, 6, 0.1)?;
//! assert_eq!(again.edges()[..10].iter().map(|e| (e.from, e.to)).collect::<Vec<_>>(),
//!            net.edges()[..10].iter().map(|e| (e.from, e.to)).collect::<Vec<_>>());
//! # Ok::<(), obsblock_graph::GenerateError>(())
//! ```

use std::fmt;

use crate::network::Network;
use crate::rng::Rng;

mod edge_set;
mod erdos_renyi;
mod lattice;
mod preferential;
mod roles;
mod small_world;
mod weights;

pub use erdos_renyi::erdos_renyi;
pub use lattice::{grid, path, ring};
pub use preferential::barabasi_albert;
pub use roles::{RoleOverlap, random_roles};
pub use small_world::watts_strogatz;
pub use weights::random_weights;

/// Generator parameters outside their domain.
#[derive(Debug, Clone, PartialEq)]
pub enum GenerateError {
    /// A parameter that cannot produce a network.
    InvalidParameter {
        /// The parameter (as the CLI spells it: `nodes`, `degree`, `rewire`, ...).
        parameter: &'static str,
        /// The value given.
        value: String,
        /// What would work.
        expected: String,
    },
    /// The network would need more memory than the machine has (estimated before generating).
    TooLarge {
        /// Nodes asked for.
        nodes: usize,
        /// Edges it would have.
        edges: usize,
        /// Estimated bytes to generate it.
        bytes: u64,
        /// Bytes available.
        available: u64,
    },
}

impl GenerateError {
    pub(crate) fn invalid(
        parameter: &'static str,
        value: impl fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        GenerateError::InvalidParameter {
            parameter,
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

impl fmt::Display for GenerateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GenerateError::InvalidParameter {
                parameter,
                value,
                expected,
            } => {
                write!(f, "{parameter} = {value} cannot be generated: {expected}")
            }
            GenerateError::TooLarge {
                nodes,
                edges,
                bytes,
                available,
            } => write!(
                f,
                "a network of {nodes} nodes and {edges} edges needs about {:.1} GiB to generate, \
                 and this machine has {:.1} GiB available; generate fewer nodes",
                *bytes as f64 / GIB,
                *available as f64 / GIB
            ),
        }
    }
}

const GIB: f64 = (1u64 << 30) as f64;

/// Memory the operating system can give this process now (Linux: `MemAvailable` of
/// `/proc/meminfo`); `None` where unknown. Inputs whose size follows from counts are checked
/// against it before allocating.
pub fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

impl std::error::Error for GenerateError {}

/// A network family with its parameters, for code that picks the family at run time (the CLI,
/// benchmarks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Family {
    /// [`erdos_renyi`]: `edges` edges chosen uniformly.
    ErdosRenyi {
        /// Number of nodes.
        nodes: usize,
        /// Number of edges (arcs when directed).
        edges: usize,
        /// One-way edges.
        directed: bool,
        /// Force (strong, when directed) connectivity.
        connected: bool,
    },
    /// [`watts_strogatz`].
    WattsStrogatz {
        /// Number of nodes.
        nodes: usize,
        /// Even lattice degree.
        degree: usize,
        /// Rewiring probability in `[0, 1]`.
        rewire: f64,
    },
    /// [`barabasi_albert`].
    BarabasiAlbert {
        /// Number of nodes.
        nodes: usize,
        /// Edges added with each new node.
        attach: usize,
    },
    /// [`ring`].
    Ring {
        /// Number of nodes.
        nodes: usize,
        /// One-way around the ring.
        directed: bool,
    },
    /// [`path`].
    Path {
        /// Number of nodes.
        nodes: usize,
        /// One-way along the path.
        directed: bool,
    },
    /// [`grid`].
    Grid {
        /// Rows of the lattice.
        rows: usize,
        /// Columns of the lattice.
        cols: usize,
    },
}

impl Family {
    /// The short tag used on the command line and in benchmark names.
    pub fn tag(&self) -> &'static str {
        match self {
            Family::ErdosRenyi { .. } => "er",
            Family::WattsStrogatz { .. } => "ws",
            Family::BarabasiAlbert { .. } => "ba",
            Family::Ring { .. } => "ring",
            Family::Path { .. } => "path",
            Family::Grid { .. } => "grid",
        }
    }

    /// Number of nodes the network will have.
    pub fn node_count(&self) -> usize {
        match *self {
            Family::ErdosRenyi { nodes, .. }
            | Family::WattsStrogatz { nodes, .. }
            | Family::BarabasiAlbert { nodes, .. }
            | Family::Ring { nodes, .. }
            | Family::Path { nodes, .. } => nodes,
            Family::Grid { rows, cols } => rows.saturating_mul(cols),
        }
    }

    /// The standard parameters for benchmarks and examples, by tag, with `n` nodes (`None` for an
    /// unknown tag): `er` connected undirected with mean degree 4 (2n edges), `ws` degree 6 and
    /// rewiring 0.1, `ba` 3 edges per new node, `grid` [`grid_dimensions`]`(n)`, `ring` and `path`
    /// undirected.
    pub fn standard(tag: &str, n: usize) -> Option<Family> {
        Some(match tag {
            "er" => Family::ErdosRenyi {
                nodes: n,
                edges: 2 * n,
                directed: false,
                connected: true,
            },
            "ws" => Family::WattsStrogatz {
                nodes: n,
                degree: 6,
                rewire: 0.1,
            },
            "ba" => Family::BarabasiAlbert {
                nodes: n,
                attach: 3,
            },
            "grid" => {
                let (rows, cols) = grid_dimensions(n);
                Family::Grid { rows, cols }
            }
            "ring" => Family::Ring {
                nodes: n,
                directed: false,
            },
            "path" => Family::Path {
                nodes: n,
                directed: false,
            },
            _ => return None,
        })
    }

    /// Nodes and (approximate) edges of the network this family generates.
    pub fn size(&self) -> (usize, usize) {
        match *self {
            Family::ErdosRenyi { nodes, edges, .. } => (nodes, edges),
            Family::WattsStrogatz { nodes, degree, .. } => {
                (nodes, nodes.saturating_mul(degree) / 2)
            }
            Family::BarabasiAlbert { nodes, attach } => (nodes, nodes.saturating_mul(attach)),
            Family::Ring { nodes, .. } | Family::Path { nodes, .. } => (nodes, nodes),
            Family::Grid { rows, cols } => {
                let nodes = rows.saturating_mul(cols);
                (nodes, nodes.saturating_mul(2))
            }
        }
    }

    /// Refuse, before allocating, a network that would not fit in the memory available: about
    /// 144 bytes per edge (the edge list, the generator's edge set, both adjacency directions)
    /// and 64 per node.
    fn check_memory(&self) -> Result<(), GenerateError> {
        let (nodes, edges) = self.size();
        let bytes = (edges as u64)
            .saturating_mul(144)
            .saturating_add((nodes as u64).saturating_mul(64));
        match available_memory() {
            Some(available) if bytes > available => Err(GenerateError::TooLarge {
                nodes,
                edges,
                bytes,
                available,
            }),
            _ => Ok(()),
        }
    }

    /// Generate the network (unit weights).
    ///
    /// # Errors
    /// [`GenerateError`] when the parameters admit no network of the family, or
    /// [`GenerateError::TooLarge`] when it would need more memory than is available.
    pub fn generate(&self, rng: &mut Rng) -> Result<Network, GenerateError> {
        self.check_memory()?;
        match *self {
            Family::ErdosRenyi {
                nodes,
                edges,
                directed,
                connected,
            } => erdos_renyi(rng, nodes, edges, directed, connected),
            Family::WattsStrogatz {
                nodes,
                degree,
                rewire,
            } => watts_strogatz(rng, nodes, degree, rewire),
            Family::BarabasiAlbert { nodes, attach } => barabasi_albert(rng, nodes, attach),
            Family::Ring { nodes, directed } => ring(nodes, directed),
            Family::Path { nodes, directed } => path(nodes, directed),
            Family::Grid { rows, cols } => grid(rows, cols),
        }
    }
}

/// The most nearly square grid with exactly `n` nodes: `rows` is the largest divisor of `n` not
/// above `sqrt(n)` (so a prime `n` gives a `1 x n` path).
pub fn grid_dimensions(n: usize) -> (usize, usize) {
    let rows = (1..=n.isqrt())
        .rev()
        .find(|&r| n.is_multiple_of(r))
        .unwrap_or(1);
    (rows, n / rows.max(1))
}

/// Build a network from generated 0-based pairs with unit weights. The generators only produce
/// valid edges, so a failure here is a generator bug, reported rather than hidden.
pub(crate) fn from_pairs(
    nodes: usize,
    directed: bool,
    pairs: Vec<(usize, usize)>,
) -> Result<Network, GenerateError> {
    let edges = pairs.into_iter().map(|(i, k)| crate::Edge::unit(i, k));
    Network::from_edges(nodes, directed, edges).map_err(|e| {
        GenerateError::invalid("nodes", nodes, format!("internal generator error: {e}"))
    })
}

/// Error unless `nodes >= min`.
pub(crate) fn require_nodes(nodes: usize, min: usize, family: &str) -> Result<(), GenerateError> {
    if nodes < min {
        return Err(GenerateError::invalid(
            "nodes",
            nodes,
            format!("{family} needs at least {min} nodes"),
        ));
    }
    if nodes >= 1 << 32 {
        return Err(GenerateError::invalid(
            "nodes",
            nodes,
            "at most 2^32 - 1 nodes",
        ));
    }
    Ok(())
}
