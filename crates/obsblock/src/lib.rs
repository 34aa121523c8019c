//! obsblock: observability-blocking control of network synchronization dynamics.
//!
//! An adversary who reads a few compromised nodes of a linear synchronization network can infer
//! its whole state. obsblock computes feedback, from the few nodes the operator measures, that
//! makes a chosen mode unobservable at the compromised nodes while keeping the network's
//! eigenstructure (the paper in `shared/paper`, Sections II-IV).
//!
//! This crate is a thin facade over the layers, which can also be used alone:
//!
//! | module | crate | what |
//! |---|---|---|
//! | [`graph`] | `obsblock-graph` | networks, Laplacians, roles, cutsets, generators, scenario files |
//! | [`linalg`] | `obsblock-linalg` | the `Backend` trait with nalgebra and faer implementations |
//! | [`assign`] | `obsblock-assign` | null-space step, output feedback, state feedback, verification |
//! | [`observer`] | `obsblock-observer` | pole placement, Luenberger and distributed observers |
//! | [`sparse`] | `obsblock-sparse` | the large-network engine: Krylov eigenpairs, bordered sparse solves |
//! | [`sim`] | `obsblock-sim` | closed-loop simulation, the adversary's view, traces and plots |
//!
//! and [`pipeline`]: the one entry point from a [`Scenario`](graph::Scenario) and options to a
//! verified [`DesignReport`](pipeline::DesignReport), on either engine.
//!
//! # Example
//! ```
//! use obsblock::graph::Scenario;
//! use obsblock::pipeline::{DesignOptions, Engine, design};
//!
//! let scenario = Scenario::builtin("paper-observer").unwrap();
//! for engine in [Engine::Dense, Engine::Sparse] {
//!     let options = DesignOptions { engine, approach: obsblock::pipeline::Approach::State, ..Default::default() };
//!     let report = design(&scenario, &options).unwrap();
//!     let check = report.verification.state_feedback.unwrap();
//!     assert!(check.passed && check.adversary_residual < 1e-12); // the adversary no longer sees the mode
//! }
//! ```

pub use obsblock_assign as assign;
pub use obsblock_graph as graph;
pub use obsblock_linalg as linalg;
pub use obsblock_observer as observer;
pub use obsblock_sim as sim;
pub use obsblock_sparse as sparse;

pub mod pipeline;

use obsblock_assign::{DesignError, Plant};
use obsblock_graph::Scenario;

/// The plant of a scenario: its dense Laplacian and node roles. Refused above
/// [`obsblock_sparse::DENSE_LIMIT`] nodes (the `n x n` matrix alone would take gigabytes, and its
/// eigendecomposition hours): large networks take the sparse design, [`obsblock_sparse`].
pub fn plant_of(scenario: &Scenario) -> Result<Plant, DesignError> {
    let n = scenario.network().node_count();
    let limit = obsblock_sparse::DENSE_LIMIT;
    if n > limit {
        return Err(DesignError::InvalidPlant {
            reason: format!(
                "{n} nodes is above the dense path's limit of {limit} (a dense {n} x {n} Laplacian \
                 takes {:.1} GiB); use the sparse design (`obsblock design --path sparse`, or \
                 `obsblock_sparse::SparseDesign`)",
                (n as f64).powi(2) * 8.0 / f64::from(1u32 << 30)
            ),
        });
    }
    let roles = scenario.roles();
    Plant::new(
        scenario.network().laplacian(),
        roles.actuators().to_vec(),
        roles.sensors().to_vec(),
        roles.compromised().to_vec(),
    )
}
