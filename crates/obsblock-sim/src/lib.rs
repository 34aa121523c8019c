//! Time simulation of obsblock's closed loops: the open loop, output feedback, the observer-based
//! loop and the distributed loop; the adversary's view; traces and figures.
//!
//! * [`Network`] is the plant `x' = -L x + B u`, `y_O = C_O x`, `y_A = C_A x`; [`Controller`]
//!   says how the loop is closed; [`ClosedLoop`] is the result, a linear system in error
//!   coordinates `[x; e_1; ...]` (why: see [`closed_loop`]).
//! * Dense loops are propagated exactly, `z(t_{k+1}) = exp(A dt) z(t_k)`, with a scaling and
//!   squaring Padé exponential ([`expm`]); large sparse loops are integrated by an adaptive
//!   Dormand–Prince 5(4) method ([`simulate_adaptive`]) that only multiplies vectors by the
//!   sparse Laplacian and by low-rank gains.
//! * [`Trace`]s hold every sample's states, estimates, estimation errors, inputs and outputs, and
//!   write themselves as CSV and JSON.
//! * [`adversary`]: two initial states that differ along the blocked eigenvector give the same
//!   compromised outputs in the closed loop and different ones in the open loop
//!   ([`adversary_check`]); [`identify`]: the modes a model fitted to `y_A` can show.
//! * [`figures`]: estimation errors per state and per observer (the paper's Figures 2 and 3),
//!   states and inputs, the adversary's view, eigenvalues before and after; drawn by [`plot`] as
//!   SVG and PNG with no font files or system fonts.
//!
//! The crate does not design anything: gains (`F1`, `F2` or its rank-one factors, `K`, `K_i`) come
//! from the design and observer crates or from the caller.
//!
//! # Example
//! ```
//! use nalgebra::{DMatrix, DVector};
//! use obsblock_linalg::Nalgebra;
//! use obsblock_sim::{simulate_exact, ClosedLoop, Controller, InitialState, Network, TimeGrid};
//!
//! // A path 1 - 2 - 3 with output feedback u = -2 y at node 1.
//! let l = DMatrix::from_row_slice(3, 3, &[1.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0]);
//! let net = Network::with_nodes(l, &[0], &[0], &[2]).unwrap();
//! let f1 = DMatrix::from_element(1, 1, 2.0);
//! let cl = ClosedLoop::new(net, Controller::OutputFeedback { f1 }).unwrap();
//! let init = InitialState::new(DVector::from_vec(vec![1.0, 2.0, 3.0]));
//! let grid = TimeGrid::uniform(0.0, 60.0, 0.5).unwrap();
//! let trace = simulate_exact(&Nalgebra, &cl, &init, &grid).unwrap();
//! // Grounding node 1 makes the loop stable: every state decays to zero.
//! assert!(trace.state(grid.len() - 1).unwrap().norm() < 1e-2);
//! ```

mod adaptive;
pub mod adversary;
mod error;
mod expm;
mod grid;
mod network;
mod operator;
pub mod plot;
mod rk45;
mod trace;
mod vector;

pub mod closed_loop;
mod exact;
mod export;
pub mod figures;
pub mod identify;

pub use adaptive::{adversary_check_adaptive, simulate_adaptive};
pub use adversary::{
    AdversaryCheck, DifferenceView, adversary_check, difference_view, real_direction,
};
pub use closed_loop::{ClosedLoop, InitialState};
pub use error::SimError;
pub use exact::{Propagator, simulate_exact, simulate_exact_with};
pub use expm::{ExpmInfo, expm, expm_with_info, norm1};
pub use grid::TimeGrid;
pub use identify::{IdentifiedModel, identify_modes};
pub use network::{Controller, Gain, LocalObserver, Network, selector};
pub use operator::{CompactCsr, LinearOperator};
pub use rk45::{AdaptiveOptions, AdaptiveStats, Stepper};
pub use trace::{NodeLabels, Record, Trace};
