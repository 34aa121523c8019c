//! Observability blocking by eigenstructure assignment (the paper's Sections III-A and III-B, in
//! general node labelling).
//!
//! Given a network plant `x' = -L x + B u` with sensors `C_O` and compromised nodes `C_A`, choose a
//! mode `-lambda_p` and make it unobservable at the compromised nodes while keeping the rest of the
//! eigenstructure:
//!
//! * [`NullSpaceStep`]: `N = [N1; N2]` spanning `null([L - lambda_p I, B])`, a direction `h` in
//!   `null(N4)`, `vhat = N1 h` zero on the blocking set, `g = N2 h`;
//! * [`StateFeedback`]: `u = -F2 x` keeps every eigenvalue and every eigenvector but `v_p`
//!   (low-rank `F2 = g w_p^T / (w_p^T vhat)`, or the full formula);
//! * [`OutputFeedbackOutcome`]: `u = -F1 y_O` by Algorithm 1 keeps the `h` eigenvalues of
//!   `Lambda_D`, or says why no output feedback can (Corollary 2);
//! * [`BlockingSet`]: block at the compromised nodes, or at a minimum vertex cutset (Corollaries 1
//!   and 3) when there are too few actuators;
//! * [`Verification`]: independent residuals, PBH margins, closed-loop spectrum and stability;
//! * [`Leak`]: how fast the blocking leaks when the true edge weights differ from the model's
//!   (the first-order leak Jacobian and its worst case).
//!
//! Everything is generic over the linear-algebra [`Backend`](obsblock_linalg::Backend). Node
//! indices are 0-based in this API and 1-based in messages.
//!
//! # Example: the paper's Section IV
//! ```
//! use obsblock_assign::{BlockingDesign, DesignParams, ModeChoice, Plant};
//! use obsblock_graph::{Edge, Network};
//! use obsblock_linalg::{C64, Nalgebra};
//!
//! let edges = [(1, 4), (2, 3), (3, 4), (3, 5), (4, 6), (5, 6), (6, 7), (7, 8), (7, 9), (7, 10), (8, 9), (9, 10), (10, 11)];
//! let net = Network::from_edges(11, false, edges.iter().map(|&(i, k)| Edge::unit(i - 1, k - 1))).unwrap();
//! let plant = Plant::new(net.laplacian(), vec![0, 1], vec![5, 6, 7], vec![6, 8, 9, 10]).unwrap();
//! let params = DesignParams { mode: ModeChoice::Nearest(C64::new(0.1983, 0.0)), ..Default::default() };
//! let design = BlockingDesign::new(&Nalgebra, plant, &params).unwrap();
//! assert_eq!(design.mode.blocking.nodes, vec![5]); // blocked at the cutset {6}
//! let sf = design.state_feedback(&Nalgebra, &params).unwrap();
//! assert!((sf.gain.f2[(0, 1)] - 1.0513).abs() < 5e-5);
//! assert!(sf.verification.adversary_residual < 1e-12);
//! ```

mod blocking;
mod design;
mod direction;
mod error;
mod feasibility;
mod least_leak;
mod modes;
mod null_space;
mod output_feedback;
mod plant;
mod robustness;
mod scalar;
mod selection;
mod several;
mod spectrum;
mod state_feedback;
mod verify;

pub use blocking::{
    BlockingKind, BlockingRequest, BlockingRule, BlockingSet, actuators_needed,
    distance_to_spectrum, structure,
};
pub use design::{
    BlockedMode, BlockingDesign, DesignParams, SeveralModesDesign, StateFeedbackDesign,
};
pub use direction::{
    Direction, DirectionProblem, DirectionRule, RuleGains, factors_norm, normalized_direction,
};
pub use error::DesignError;
pub use feasibility::{ModeFeasibility, feasibility_map};
pub use least_leak::{
    LEAST_LEAK_EVALUATIONS, LeastLeak, SCREENED, STARTS, STEP_FLOOR, least_leak_direction,
};
pub use modes::{
    LAMBDA_D_EXTRA, LambdaDSearch, Modes, Unit, candidate_units, is_simple_nontrivial,
    lambda_d_window, search_lambda_d, slowest_nontrivial,
};
pub use null_space::{NullSpaceMethod, NullSpaceParams, NullSpaceStep};
pub use output_feedback::{
    Infeasibility, InfeasibilityKind, LambdaDChoice, OutputFeedback, OutputFeedbackOutcome,
    OutputFeedbackParams, SensedMode, blocked_column, forced_members, precheck, real_gain,
    sensing_condition, solve_f1,
};
pub use plant::{Plant, check_roles};
pub use robustness::{
    CRITICAL_EDGES, EdgeSensitivity, Leak, MonteCarloLeak, MonteCarloParams,
    NEGLIGIBLE_SENSITIVITY, leak_inputs_fit, monte_carlo_leak, perturbed_eigenvector,
};
pub use selection::{
    EXACT_SEARCH_LIMIT, LeastGainSets, RANKED_SETS, SearchMethod, SetGain, least_gain_sets, subsets,
};
pub use several::{
    COUPLING_CONDITION_LIMIT, ModeStep, SeveralModesFactors, SeveralModesFeedback, blockable_count,
    distinct_modes, several_modes_factors, several_modes_feedback,
};
pub use spectrum::{ModeChoice, Spectrum};
pub use state_feedback::{GainFormula, StateFeedback, low_rank_factors};
pub use verify::{
    ClosedLoop, Extra, KeptEigenvalue, MULTIPLICITY_TOLERANCE, Stability, Verification,
    VerifyParams, certificate_tolerance,
};
