//! Observability blocking on large sparse networks: the mathematics of `obsblock-assign` (the
//! null-space step, the low-rank state feedback `F2 = g w_p^T / (w_p^T vhat)`, Algorithm 1's
//! `F1`, residual certificates) without any dense `n x n` matrix and without a full
//! eigendecomposition.
//!
//! * [`SparsePlant`]: `L` in CSR (from [`obsblock_graph::Network::laplacian_csr`], `O(edges)`)
//!   with actuators, sensors and compromised nodes.
//! * [`SparseModes`]: the few eigenpairs needed (`lambda_p` with right and left eigenvectors, the
//!   `h` modes of `Lambda_D`, the `k` slowest for partial observer placement) by thick-restart
//!   Lanczos on `L` (symmetric) or shift-invert Arnoldi on a sparse LU of `L - sigma I`; the
//!   slowest window of a directed `L` also by Arnoldi on `L` and `L^T` with products alone
//!   ([`EigenMethod::Arnoldi`], what designs and `obsblock check` take where the LU would fill
//!   in).
//! * [`SparseDesign`]: `lambda_p` by index from the low end or by target value, the null-space step
//!   by bordered solves (deflated conjugate gradients for a symmetric `L`; for a directed one
//!   Gauss–Seidel-preconditioned GMRES by products, or a sparse LU of the bordered matrix while its
//!   factors are affordable: [`SolverPath`]),
//!   then [`SparseDesign::state_feedback`] ([`LowRankGain`], applied in `O(n)`) and
//!   [`SparseDesign::output_feedback`].
//! * [`Certificate`]: `||L_cl vhat - lambda_p vhat||`, `||C_A vhat||`, the PBH residual and the
//!   eigen-residuals of the kept computed modes, all `O(nnz)`.
//!
//! What stays dense, behind [`DENSE_LIMIT`] ([`SparseError::DenseTooLarge`] above it): full pole
//! placement (the observer layer works on dense `L`), the full-formula `F2`, the closed-loop
//! spectrum ([`closed_loop_spectrum`]). Results agree with the dense path (same `h` rule, same
//! normalisation of `vhat`) to about `1e-10` relative where both run.
//!
//! # Example: block the slowest nontrivial mode of a small-world network
//! ```
//! use obsblock_graph::{Rng, generate::watts_strogatz};
//! use obsblock_sparse::{SparseDesign, SparseParams, SparsePlant};
//!
//! let net = watts_strogatz(&mut Rng::seed_from_u64(7), 2000, 6, 0.1).unwrap();
//! let plant = SparsePlant::from_network(&net, &[3, 500, 1200], &[], &[700, 1500]).unwrap();
//! let design = SparseDesign::new(plant, &SparseParams::default()).unwrap();
//! let sf = design.state_feedback().unwrap();
//! assert_eq!(sf.gain.rank(), 1);
//! assert!(sf.certificate.passes(1e-10));
//! assert!(design.step.vhat[700].norm() < 1e-12); // invisible at the compromised nodes
//! ```

mod arnoldi;
mod basis;
mod bordered;
mod certificate;
mod deflated;
mod dense;
mod design;
mod error;
mod gain;
mod gauss_seidel;
mod gmres;
mod kernel;
mod lanczos;
mod leak;
mod lu;
mod modes;
mod null_space;
mod output_feedback;
mod plant;

pub use arnoldi::ArnoldiParams;
pub use certificate::Certificate;
pub use deflated::CgParams;
pub use dense::{DENSE_LIMIT, closed_loop_spectrum, dense_laplacian};
pub use design::{
    BlockingChoice, GAP_TOLERANCE, LU_FLOP_LIMIT, LU_NODE_LIMIT, SolverPath, SparseBlockedMode,
    SparseDesign, SparseModeChoice, SparseOutputFeedback, SparseParams, SparseStateFeedback,
};
pub use error::SparseError;
pub use gain::LowRankGain;
pub use gmres::{GmresParams, Preconditioner};
pub use lanczos::{LanczosParams, SymmetricModes, smallest_symmetric};
pub use lu::LuCost;
pub use modes::{EigenMethod, EigenParams, ModeWindow, SHIFT_INVERT_PRODUCTS, SparseModes};
pub use null_space::{SparseNullSpace, SparseNullSpaceParams};
pub use plant::SparsePlant;

#[cfg(test)]
mod tests;
