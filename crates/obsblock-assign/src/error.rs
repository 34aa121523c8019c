//! Why a design could not be computed: every variant names the theorem condition that fails and
//! what the user can do about it. Node ids in messages are 1-based, as in files and the paper.

use std::fmt;

use obsblock_linalg::{C64, LinalgError};

/// A design request that cannot be carried out.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignError {
    /// The plant description itself is inconsistent (shape, node index, repeated or empty set).
    InvalidPlant {
        /// What is wrong.
        reason: String,
    },
    /// A decomposition failed.
    Linalg(LinalgError),
    /// The mode index asked for does not exist.
    NoSuchMode {
        /// The 1-based index asked for.
        index: usize,
        /// How many modes there are.
        modes: usize,
    },
    /// An eigenvalue that the design relies on is not simple (Theorems 1-3, condition 1).
    ModeNotSimple {
        /// Which eigenvalue.
        lambda: C64,
        /// Distance to the nearest other eigenvalue.
        gap: f64,
        /// The smallest acceptable gap (relative tolerance times `||L||`).
        tolerance: f64,
        /// Which role the eigenvalue plays (`"lambda_p"`, `"a member of Lambda_D"`).
        role: &'static str,
    },
    /// The mode to block is not controllable from the actuators (condition 4, PBH at `lambda_p`).
    Uncontrollable {
        /// The eigenvalue of `L` whose mode `-lambda` cannot be moved.
        lambda: C64,
        /// `||B^T w_p||` for the unit left eigenvector `w_p`.
        margin: f64,
        /// The threshold below which the margin counts as zero.
        tolerance: f64,
    },
    /// Fewer actuators than the theorem needs for this blocking set (condition 2).
    TooFewActuators {
        /// Actuators available.
        have: usize,
        /// Actuators needed for the requested blocking set.
        need: usize,
        /// Size of the requested blocking set.
        blocking_set: usize,
        /// Whether `lambda_p` is complex (which needs one more actuator).
        complex: bool,
        /// Actuators a minimum vertex cutset would need instead, if one exists.
        cutset_would_need: Option<usize>,
    },
    /// No vertex cutset separates the actuators from the compromised nodes.
    NoCutset {
        /// Why (from the graph crate).
        reason: String,
    },
    /// `lambda_p` is an eigenvalue of `L[V_2, V_2]`, so blocking at the cutset does not block at the
    /// compromised nodes (Corollaries 1 and 3).
    ModeInSubnetwork {
        /// The eigenvalue.
        lambda: C64,
        /// Distance from `lambda` to the spectrum of `L[V_2, V_2]`.
        distance: f64,
        /// The tolerance it was compared with.
        tolerance: f64,
        /// The nodes of `V_2` (0-based; printed 1-based).
        v2: Vec<usize>,
    },
    /// The null space of `N4` is trivial: no eigenvector of the closed loop at `lambda_p` can
    /// vanish on the blocking set with these actuators.
    NoBlockingDirection {
        /// The eigenvalue.
        lambda: C64,
        /// Smallest singular value of `N4` relative to its norm.
        sigma_min: f64,
    },
    /// The modified eigenvector has no component along `v_p` in the open-loop modal basis
    /// (`w_p^T vhat = 0`), so no state feedback can keep every other eigenvector.
    DegenerateEigenvector {
        /// The eigenvalue.
        lambda: C64,
        /// `|w_p^T vhat|` for unit vectors.
        overlap: f64,
    },
    /// The blocked modes' eigenvectors cannot all be kept apart from the other modes' (issue 14):
    /// the coupling matrix `W^T Vhat` of the several-mode gain is singular to working precision.
    CouplingSingular {
        /// The blocked eigenvalues, conjugates included.
        modes: Vec<C64>,
        /// Its 2-norm condition number (infinite when singular).
        condition: f64,
    },
    /// The list of modes to block cannot be used as given (empty, a mode twice, more modes than
    /// can be independent).
    InvalidModes {
        /// What is wrong.
        reason: String,
    },
    /// `Lambda_D` as given cannot be used.
    InvalidLambdaD {
        /// What is wrong.
        reason: String,
    },
}

/// Complex numbers in messages: the one style of [`obsblock_linalg::format`].
pub(crate) use obsblock_linalg::format::complex as fmt_c;

/// Format 0-based nodes as a 1-based set, e.g. `{1, 4}`.
pub(crate) fn fmt_nodes(nodes: &[usize]) -> String {
    let items: Vec<String> = nodes.iter().map(|k| (k + 1).to_string()).collect();
    format!("{{{}}}", items.join(", "))
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidPlant { reason } => write!(f, "invalid plant: {reason}"),
            Self::InvalidModes { reason } => write!(f, "{reason}"),
            Self::Linalg(e) => write!(f, "linear algebra failed: {e}"),
            Self::NoSuchMode { index, modes } => {
                write!(
                    f,
                    "mode index {index} does not exist: the network has {modes} modes (indices 1..={modes})"
                )
            }
            Self::ModeNotSimple {
                lambda,
                gap,
                tolerance,
                role,
            } => write!(
                f,
                "{role} = {} is not a simple eigenvalue to working precision (gap {gap:.3e} to the nearest other \
                 eigenvalue, tolerance {tolerance:.3e}); condition 1 of Theorems 1-3 (distinct eigenvalues) fails \
                 for it; choose another mode",
                fmt_c(*lambda)
            ),
            Self::Uncontrollable {
                lambda,
                margin,
                tolerance,
            } => write!(
                f,
                "the mode at lambda = {} is not controllable from the actuators (PBH margin ||B^T w_p|| = {margin:.3e} \
                 below {tolerance:.3e}); condition 4 of Theorems 1-3 fails; add an actuator where the left \
                 eigenvector is nonzero, or choose another mode",
                fmt_c(*lambda)
            ),
            Self::TooFewActuators {
                have,
                need,
                blocking_set,
                complex,
                cutset_would_need,
            } => {
                write!(
                    f,
                    "{have} actuator(s) cannot block a blocking set of {blocking_set} node(s): condition 2 needs \
                     q >= m + {} = {need} for a {} lambda_p",
                    if *complex { 2 } else { 1 },
                    if *complex { "complex" } else { "real" }
                )?;
                match cutset_would_need {
                    Some(k) => write!(
                        f,
                        "; blocking at a minimum vertex cutset (Corollaries 1 and 3) would need {k}"
                    ),
                    None => write!(
                        f,
                        "; no vertex cutset separates the actuators from the compromised nodes"
                    ),
                }
            }
            Self::NoCutset { reason } => write!(f, "no vertex cutset can be used: {reason}"),
            Self::ModeInSubnetwork {
                lambda,
                distance,
                tolerance,
                v2,
            } => write!(
                f,
                "lambda_p = {} is an eigenvalue of L[V_2, V_2] for V_2 = {} (distance {distance:.3e} <= {tolerance:.3e}), \
                 so blocking at the cutset would not hide it at the compromised nodes (Corollaries 1 and 3); \
                 block at the compromised nodes or choose another mode",
                fmt_c(*lambda),
                fmt_nodes(v2)
            ),
            Self::NoBlockingDirection { lambda, sigma_min } => write!(
                f,
                "no closed-loop eigenvector at lambda_p = {} can vanish on the blocking set: N4 has full column rank \
                 (relative smallest singular value {sigma_min:.3e}); add actuators or block at a smaller set",
                fmt_c(*lambda)
            ),
            Self::DegenerateEigenvector { lambda, overlap } => write!(
                f,
                "the blocked eigenvector at lambda_p = {} lies in the span of the other open-loop eigenvectors \
                 (|w_p^T vhat| = {overlap:.3e}), so no state feedback keeps all other eigenvectors; choose another mode",
                fmt_c(*lambda)
            ),
            Self::CouplingSingular { modes, condition } => write!(
                f,
                "the blocked eigenvectors at lambda = {} together lie too close to the span of the \
                 other open-loop eigenvectors (the coupling matrix W^T Vhat has condition number {}, \
                 above {:.0e}), so no state feedback blocks them all and keeps every other \
                 eigenvector; block fewer modes or other ones",
                modes
                    .iter()
                    .map(|z| fmt_c(*z))
                    .collect::<Vec<_>>()
                    .join(", "),
                if condition.is_finite() {
                    format!("{condition:.3e}")
                } else {
                    "infinite".into()
                },
                crate::COUPLING_CONDITION_LIMIT
            ),
            Self::InvalidLambdaD { reason } => write!(f, "Lambda_D: {reason}"),
        }
    }
}

impl std::error::Error for DesignError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Linalg(e) => Some(e),
            _ => None,
        }
    }
}

impl From<LinalgError> for DesignError {
    fn from(e: LinalgError) -> Self {
        Self::Linalg(e)
    }
}
