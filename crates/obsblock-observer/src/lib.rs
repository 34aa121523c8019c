//! Pole placement, Luenberger observers and distributed observers for obsblock (Sections III-B
//! and III-C of the paper).
//!
//! * [`place`]: a real gain `K` with `eig(A - B K) = poles` (MATLAB/SciPy convention), robust
//!   (KNV method 0) for several inputs, the direct eigenvector method for one input; every result
//!   carries its own independent check (recomputed, matched poles; eigenvector conditioning;
//!   typed warnings).
//! * [`place_partial`]: move only chosen modes and provably keep the others, from the left
//!   eigenvectors of the moved modes; what large networks need.
//! * [`observer_gain`]: the observer gain `K` with `eig(-(L + K C_O)) = poles` by duality.
//! * [`separation_check`]: the spectrum of the observer-based closed loop is the union of the
//!   controller's and the observer's.
//! * [`distributed_observers`]: Theorem 3, one local observer per actuation node; and
//!   [`distributed_consensus_observers`], the consensus variant, certified Hurwitz.
//! * [`pbh`]: PBH controllability / observability margins.
//!
//! All algorithms are generic over the linear-algebra [`Backend`](obsblock_linalg::Backend).
//!
//! # Example: the paper's observer
//! ```
//! use nalgebra::DMatrix;
//! use obsblock_linalg::{Nalgebra, C64};
//! use obsblock_observer::{observer_gain, PlaceParams};
//!
//! // The 11-node network of Section IV (undirected, unit weights), sensors at nodes 6, 7, 8.
//! let edges = [(1, 4), (2, 3), (3, 4), (3, 5), (4, 6), (5, 6), (6, 7), (7, 8), (7, 9), (7, 10),
//!              (8, 9), (9, 10), (10, 11)];
//! let mut l = DMatrix::<f64>::zeros(11, 11);
//! for (i, k) in edges {
//!     let (i, k) = (i - 1, k - 1);
//!     l[(i, k)] -= 1.0; l[(k, i)] -= 1.0; l[(i, i)] += 1.0; l[(k, k)] += 1.0;
//! }
//! let mut c_o = DMatrix::<f64>::zeros(3, 11);
//! for (row, node) in [6, 7, 8].into_iter().enumerate() {
//!     c_o[(row, node - 1)] = 1.0;
//! }
//! let poles: Vec<C64> = (1..=11).map(|k| C64::new(-(k as f64), 0.0)).collect();
//! let obs = observer_gain(&Nalgebra, &l, &c_o, Some(&poles), &PlaceParams::default()).unwrap();
//! assert!(obs.max_rel_error < 1e-8);
//! assert_eq!(obs.k.shape(), (11, 3));
//! ```

mod error;
mod params;
pub mod pbh;
mod place;
mod poles;
mod util;

pub use consensus::{ConsensusDesign, ConsensusObserver, distributed_consensus_observers};
pub use distributed::{
    DistributedDesign, LocalObserver, SEPARATION_CHECK_LIMIT, distributed_observers, local_sensors,
    output_matrix,
};
pub use error::{PlaceError, PlaceWarning};
pub use modal::{ModalSet, modes_slower_than, slowest_modes};
pub use observer::{
    LocalFailure, ObserverDesign, ObserverError, ObserverPoles, default_poles, observer_gain,
    observer_gain_partial,
};
pub use params::{PlaceMethod, PlaceParams};
pub use partial::{KeptCheck, MODAL_RESIDUAL_TOL, PartialPlacement, place_partial, place_slowest};
pub use place::{Placement, place};
pub use separation::{SeparationReport, augmented_check, separation_check};

mod consensus;
mod distributed;
mod modal;
mod observer;
mod partial;
mod separation;
