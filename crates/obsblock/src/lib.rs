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
//! | [`sim`] | `obsblock-sim` | closed-loop simulation, the adversary's view, traces and plots |
//!
//! plus the glue from a [`Scenario`](graph::Scenario) to a design ([`plant_of`], [`design_params_of`]).
//!
//! # Example
//! ```
//! use obsblock::assign::BlockingDesign;
//! use obsblock::graph::Scenario;
//! use obsblock::linalg::Nalgebra;
//!
//! let scenario = Scenario::builtin("paper-observer").unwrap();
//! let plant = obsblock::plant_of(&scenario).unwrap();
//! let params = obsblock::design_params_of(scenario.design());
//! let design = BlockingDesign::new(&Nalgebra, plant, &params).unwrap();
//! let sf = design.state_feedback(&Nalgebra, &params).unwrap();
//! assert!(sf.verification.adversary_residual < 1e-12); // the adversary no longer sees the mode
//! ```

pub use obsblock_assign as assign;
pub use obsblock_graph as graph;
pub use obsblock_linalg as linalg;
pub use obsblock_observer as observer;
pub use obsblock_sim as sim;

use obsblock_assign::{
    BlockingRule, DesignError, DesignParams, ModeChoice, OutputFeedbackParams, Plant,
};
use obsblock_graph::{Blocking, DesignSpec, Scenario};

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

/// Design settings from a scenario's `design` section; unspecified parts take the library defaults
/// (mode: smallest state-feedback gain; blocking: automatic; `Lambda_D`: best conditioned).
pub fn design_params_of(spec: &DesignSpec) -> DesignParams {
    DesignParams {
        mode: match spec.mode {
            Some(obsblock_graph::ModeChoice::Eigenvalue(z)) => ModeChoice::Nearest(z),
            Some(obsblock_graph::ModeChoice::Index(i)) => ModeChoice::Index(i),
            None => ModeChoice::SmallestGain,
        },
        blocking: match spec.blocking {
            Blocking::Auto => BlockingRule::Auto,
            Blocking::Compromised => BlockingRule::Compromised,
            Blocking::Cutset => BlockingRule::Cutset,
        },
        output_feedback: OutputFeedbackParams {
            lambda_d: spec.lambda_d.clone(),
            ..Default::default()
        },
        ..Default::default()
    }
}
