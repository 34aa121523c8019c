//! Typed errors of the network layer. Every message names nodes by their 1-based id (as the paper and
//! the files do) and array positions by their 0-based index in brackets (as JSON paths do), and says
//! what to change.

use std::fmt;

/// Which node set a role error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// The actuation nodes `R` (columns of `B`).
    Actuators,
    /// The operator's sensors (rows of `C_O`).
    Sensors,
    /// The compromised nodes the adversary measures (rows of `C_A`).
    Compromised,
}

impl Role {
    /// The field name used in scenario files and messages.
    pub fn field(self) -> &'static str {
        match self {
            Role::Actuators => "actuators",
            Role::Sensors => "sensors",
            Role::Compromised => "compromised",
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.field())
    }
}

/// A network that cannot be built, or lacks a property an operation needs.
///
/// Node fields are 0-based indices; `Display` prints them 1-based. `edge` fields are positions in
/// the edge list handed to [`Network::from_edges`](crate::Network::from_edges).
#[derive(Debug, Clone, PartialEq)]
pub enum GraphError {
    /// A network needs at least one node.
    EmptyNetwork,
    /// An edge names a node outside `0..nodes`.
    NodeOutOfRange {
        /// Position of the edge.
        edge: usize,
        /// The offending node (0-based).
        node: usize,
        /// Number of nodes of the network.
        nodes: usize,
    },
    /// An edge from a node to itself (the Laplacian ignores self-loops, so they are rejected).
    SelfLoop {
        /// Position of the edge.
        edge: usize,
        /// The node (0-based).
        node: usize,
    },
    /// A weight that is not finite or not strictly positive.
    BadWeight {
        /// Position of the edge.
        edge: usize,
        /// Tail (0-based).
        from: usize,
        /// Head (0-based).
        to: usize,
        /// The weight given.
        weight: f64,
    },
    /// The same edge twice (for undirected networks `(i, k)` and `(k, i)` are the same edge).
    DuplicateEdge {
        /// Position of the first occurrence.
        first: usize,
        /// Position of the second occurrence.
        second: usize,
        /// Tail of the repeated edge (0-based).
        from: usize,
        /// Head of the repeated edge (0-based).
        to: usize,
    },
    /// More nodes or edges than obsblock indexes (2^32 - 1 of each).
    TooLarge {
        /// Number of nodes asked for.
        nodes: usize,
        /// Number of edges given.
        edges: usize,
    },
    /// Nodes without any edge, where the operation needs every node to be linked.
    IsolatedNodes {
        /// The isolated nodes (0-based, ascending).
        nodes: Vec<usize>,
    },
    /// The network falls apart into several weakly connected components.
    NotConnected {
        /// Number of weakly connected components.
        components: usize,
        /// A node (0-based) not in the component of node 0.
        unreachable: usize,
    },
}

impl GraphError {
    /// The position of the edge the error is about, if it is about one edge.
    pub fn edge_position(&self) -> Option<usize> {
        match self {
            GraphError::NodeOutOfRange { edge, .. }
            | GraphError::SelfLoop { edge, .. }
            | GraphError::BadWeight { edge, .. } => Some(*edge),
            GraphError::DuplicateEdge { second, .. } => Some(*second),
            _ => None,
        }
    }
}

/// Format a list of 0-based nodes as 1-based ids, eliding after a few.
pub(crate) fn node_list(nodes: &[usize]) -> String {
    const SHOWN: usize = 10;
    let mut s = nodes
        .iter()
        .take(SHOWN)
        .map(|v| (v + 1).to_string())
        .collect::<Vec<_>>()
        .join(", ");
    if nodes.len() > SHOWN {
        s.push_str(&format!(", ... ({} in all)", nodes.len()));
    }
    s
}

impl fmt::Display for GraphError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GraphError::EmptyNetwork => {
                write!(f, "the network has no nodes; give at least one node")
            }
            GraphError::NodeOutOfRange { edge, node, nodes } => write!(
                f,
                "edge {}: node {} is out of range 1..={nodes}; node ids run from 1 to the number of nodes",
                edge + 1,
                node + 1
            ),
            GraphError::SelfLoop { edge, node } => write!(
                f,
                "edge {}: self-loop at node {}; the Laplacian has no self-loops, remove the edge",
                edge + 1,
                node + 1
            ),
            GraphError::BadWeight {
                edge,
                from,
                to,
                weight,
            } => {
                let (lo, hi) = crate::network::WEIGHT_RANGE;
                // Short numbers: `1e300`, never 300 digits.
                let shown =
                    if *weight == 0.0 || (1e-4..1e6).contains(&weight.abs()) || !weight.is_finite()
                    {
                        format!("{weight}")
                    } else {
                        format!("{weight:e}")
                    };
                write!(
                    f,
                    "edge {} ({} -> {}): weight {shown} ",
                    edge + 1,
                    from + 1,
                    to + 1
                )?;
                if weight.is_finite() && *weight > 0.0 {
                    write!(
                        f,
                        "is outside [{lo:e}, {hi:e}], where the decompositions keep their \
                         precision; rescale every weight by one factor (eigenvalues and gains \
                         scale with it), or leave out edges too weak to matter"
                    )
                } else {
                    write!(f, "is not a finite number > 0")
                }
            }
            GraphError::DuplicateEdge {
                first,
                second,
                from,
                to,
            } => write!(
                f,
                "edge {} repeats edge {} (between nodes {} and {}); give each edge once",
                second + 1,
                first + 1,
                from + 1,
                to + 1
            ),
            GraphError::TooLarge { nodes, edges } => write!(
                f,
                "{nodes} nodes and {edges} edges: obsblock supports at most 2^32 - 1 of each"
            ),
            GraphError::IsolatedNodes { nodes } => write!(
                f,
                "isolated node(s) {} have no edge; link them to the network or remove them",
                node_list(nodes)
            ),
            GraphError::NotConnected {
                components,
                unreachable,
            } => write!(
                f,
                "the network has {components} weakly connected components (node {} is not linked to node 1)",
                unreachable + 1
            ),
        }
    }
}

impl std::error::Error for GraphError {}

/// Node roles that do not fit a network.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RoleError {
    /// A role set that must not be empty is empty (actuators, compromised).
    Empty {
        /// Which set.
        role: Role,
    },
    /// A node outside `0..nodes`.
    NodeOutOfRange {
        /// Which set.
        role: Role,
        /// Position in that set.
        position: usize,
        /// The node (0-based).
        node: usize,
        /// Number of nodes of the network.
        nodes: usize,
    },
    /// A node listed twice in the same set.
    Repeated {
        /// Which set.
        role: Role,
        /// Position of the first occurrence.
        first: usize,
        /// Position of the second occurrence.
        second: usize,
        /// The node (0-based).
        node: usize,
    },
}

impl fmt::Display for RoleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RoleError::Empty { role } => {
                write!(f, "{role}: the set is empty; give at least one node")
            }
            RoleError::NodeOutOfRange {
                role,
                position,
                node,
                nodes,
            } => {
                write!(
                    f,
                    "{role}, entry {}: node {} is out of range 1..={nodes}",
                    position + 1,
                    node + 1
                )
            }
            RoleError::Repeated {
                role,
                first,
                second,
                node,
            } => write!(
                f,
                "{role}, entry {}: node {} is already listed as entry {}; list each node once",
                second + 1,
                node + 1,
                first + 1
            ),
        }
    }
}

impl std::error::Error for RoleError {}

/// No vertex cutset separates the actuators from the compromised nodes (or the node sets are invalid).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CutsetError {
    /// The actuator or compromised set is invalid for the network.
    Roles(RoleError),
    /// An actuation node is itself compromised: no set of other nodes can separate it from itself.
    ActuatorCompromised {
        /// The node (0-based).
        node: usize,
    },
    /// An edge leads straight from an actuation node to a compromised node, so no set of other nodes
    /// can block that influence.
    ActuatorAdjacentToCompromised {
        /// The actuation node (0-based).
        actuator: usize,
        /// The compromised node (0-based).
        compromised: usize,
    },
}

impl fmt::Display for CutsetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CutsetError::Roles(e) => e.fmt(f),
            CutsetError::ActuatorCompromised { node } => write!(
                f,
                "no vertex cutset exists: actuation node {} is compromised; block at the compromised nodes instead",
                node + 1
            ),
            CutsetError::ActuatorAdjacentToCompromised {
                actuator,
                compromised,
            } => write!(
                f,
                "no vertex cutset exists: actuation node {} has an edge to compromised node {}; block at the compromised nodes instead",
                actuator + 1,
                compromised + 1
            ),
        }
    }
}

impl std::error::Error for CutsetError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CutsetError::Roles(e) => Some(e),
            _ => None,
        }
    }
}

impl From<RoleError> for CutsetError {
    fn from(e: RoleError) -> Self {
        CutsetError::Roles(e)
    }
}
