//! Networks for obsblock: weighted digraphs, their Laplacians, node roles and the matrices
//! `B`, `C_O`, `C_A`, minimum vertex cutsets, seeded random networks and scenario files.
//!
//! This crate is pure structure: it validates networks and emits matrices; it performs no
//! decomposition.
//!
//! # Map
//! * [`Network`], [`Edge`]: validated weighted digraphs, built in O(n + edges); neighbour lists,
//!   connectivity, isolated nodes.
//! * [`Network::laplacian`], [`Network::laplacian_csr`] ([`CsrMatrix`]),
//!   [`Network::induced_laplacian_block`].
//! * [`Roles`]: actuators, sensors, compromised nodes and `B`, `C_O`, `C_A`; [`selection_matrix`].
//! * [`minimum_vertex_cutset`] -> [`Cutset`] (`V_cut`, `V_1`, `V_2`).
//! * [`generate`]: seeded Erdős–Rényi, Watts–Strogatz, Barabási–Albert, ring, path and grid
//!   networks, random weights and roles, all driven by the platform-independent [`Rng`].
//! * [`scenario`]: JSON and edge-list scenario files, built-in scenarios from the paper.
//!
//! Errors are typed ([`GraphError`], [`RoleError`], [`CutsetError`], [`GenerateError`],
//! [`ScenarioError`]) and name nodes 1-based.
//!
//! # Conventions
//! * Nodes are 0-based `usize` in the code and 1-based (`1..=n`) in files, reports and error messages,
//!   as in the paper. Positions in messages are 1-based too (`actuators, entry 3`, `edge 2`).
//! * An edge `(i, k, w)` means node `i` influences node `k` with weight `w > 0`; the Laplacian has
//!   `L[k][i] = -w` and `L[k][k]` = the weighted in-degree of `k`, so rows sum to zero and the
//!   dynamics are `xdot = -L x + B u`. An undirected edge counts in both directions.
//!
//! # Example: the paper's network and its cutset
//! ```
//! use obsblock_graph::{Edge, Network, Roles, minimum_vertex_cutset};
//!
//! // Section IV of the paper (1-based there, 0-based here).
//! let pairs = [(1, 4), (2, 3), (3, 4), (3, 5), (4, 6), (5, 6), (6, 7), (7, 8), (7, 9), (7, 10),
//!              (8, 9), (9, 10), (10, 11)];
//! let net = Network::from_edges(11, false, pairs.iter().map(|&(i, k)| Edge::unit(i - 1, k - 1)))?;
//! let roles = Roles::new(&net, &[0, 1], &[3, 4, 5, 6, 7], &[6, 8, 9, 10])?;
//! assert_eq!(roles.input_matrix().shape(), (11, 2));
//!
//! let l = net.laplacian();
//! assert!((0..11).all(|k| l.row(k).sum().abs() < 1e-12));
//! assert_eq!(net.laplacian_csr().to_dense(), l);
//!
//! let cut = minimum_vertex_cutset(&net, roles.actuators(), roles.compromised())?;
//! assert_eq!(cut.cut, vec![5]); // node 6
//! assert_eq!(cut.compromised_side, vec![6, 7, 8, 9, 10]); // nodes 7..=11
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod compact;
mod cutset;
mod error;
pub mod generate;
mod laplacian;
mod network;
pub mod progress;
mod rng;
mod roles;
pub mod scenario;

pub use compact::{CompactMatrix, KernelScalar};
pub use cutset::{Cutset, minimum_vertex_cutset};
pub use error::{CutsetError, GraphError, Role, RoleError};
pub use generate::{Family, GenerateError, RoleOverlap, available_memory};
pub use laplacian::CsrMatrix;
pub use network::{Edge, Network, WEIGHT_RANGE};
pub use rng::{Rng, SplitMix64};
pub use roles::{Roles, selection_matrix};
pub use scenario::{Blocking, DesignSpec, ModeChoice, Scenario, ScenarioError, SimulationSpec};

/// Complex double precision (nalgebra's `Complex<f64>`), for eigenvalues in design specifications.
pub type C64 = nalgebra::Complex<f64>;

#[cfg(test)]
mod tests;
