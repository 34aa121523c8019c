//! Typed errors and warnings of pole placement. Messages say what is wrong and what to do.

use std::fmt;

use obsblock_linalg::{C64, LinalgError};

/// Why a pole placement could not be computed.
#[derive(Debug, Clone, PartialEq)]
pub enum PlaceError {
    /// Matrix shapes do not fit together.
    DimensionMismatch {
        /// What does not fit, in words.
        what: String,
    },
    /// An input matrix has a NaN or infinite entry.
    NonFinite {
        /// Which matrix (`"A"`, `"B"`, `"L"`, `"C_O"`, ...).
        matrix: &'static str,
        /// Row of the entry, 1-based.
        row: usize,
        /// Column of the entry, 1-based.
        col: usize,
    },
    /// A requested pole is NaN or infinite.
    NonFinitePole {
        /// Position in the requested list, 1-based.
        index: usize,
    },
    /// The number of poles does not match the number of states (or of moved modes).
    PoleCount {
        /// How many poles are needed.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// A complex pole has no conjugate partner: a real gain cannot place it.
    NotSelfConjugate {
        /// The pole without partner.
        pole: C64,
    },
    /// A pole is repeated more often than the number of independent inputs allows.
    Multiplicity {
        /// The repeated pole.
        pole: C64,
        /// How often it was requested.
        multiplicity: usize,
        /// The rank of B (the largest admissible multiplicity).
        rank: usize,
    },
    /// A mode of A cannot be moved by B (PBH test), so no gain places all poles.
    Uncontrollable {
        /// The eigenvalue of A (the mode) that B does not reach.
        mode: C64,
        /// Its PBH margin `sigma_min([A - mode I, B]) / scale`.
        margin: f64,
        /// The margin below which a mode counts as uncontrollable.
        threshold: f64,
    },
    /// Eigenpairs supplied for partial placement are inconsistent with A.
    ModalData {
        /// What is inconsistent.
        what: String,
    },
    /// The closed-loop eigenvector matrix is numerically singular: these poles cannot be placed
    /// through these inputs in double precision (typical for many poles and few inputs).
    IllConditioned {
        /// Estimated condition number of the eigenvector matrix (at least `1 / eps`).
        eigenvector_condition: f64,
    },
    /// `PlaceParams::strict` was set and the result carries a warning.
    Inaccurate {
        /// The warning that made the result unacceptable.
        warning: PlaceWarning,
    },
    /// A decomposition failed.
    Linalg(LinalgError),
    /// A decomposition returned a result that fails its own residual check (a backend defect).
    BackendInconsistent {
        /// Which check failed, with the numbers.
        what: String,
    },
}

impl fmt::Display for PlaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DimensionMismatch { what } => write!(f, "dimension mismatch: {what}"),
            Self::NonFinite { matrix, row, col } => {
                write!(
                    f,
                    "{matrix} has a non-finite entry (NaN or infinity) at row {row}, column {col}"
                )
            }
            Self::NonFinitePole { index } => write!(f, "requested pole {index} is not finite"),
            Self::PoleCount { expected, found } => {
                write!(
                    f,
                    "{found} poles given but {expected} are needed (one per state or moved mode)"
                )
            }
            Self::NotSelfConjugate { pole } => write!(
                f,
                "pole {} has no complex-conjugate partner; a real gain can only place self-conjugate sets \
                 (add {})",
                fmt_c(*pole),
                fmt_c(pole.conj())
            ),
            Self::Multiplicity {
                pole,
                multiplicity,
                rank,
            } => write!(
                f,
                "pole {} is requested {multiplicity} times but B has rank {rank}; with a diagonalisable \
                 closed loop a pole can repeat at most rank(B) times (spread the poles slightly)",
                fmt_c(*pole)
            ),
            Self::Uncontrollable {
                mode,
                margin,
                threshold,
            } => write!(
                f,
                "the mode at {} cannot be moved: PBH margin {margin:.2e} is below {threshold:.1e} \
                 (the pair is uncontrollable there; add an input that reaches this mode, or keep it with \
                 partial placement)",
                fmt_c(*mode)
            ),
            Self::IllConditioned {
                eigenvector_condition,
            } => write!(
                f,
                "full placement is hopelessly ill-conditioned here: the closed-loop eigenvector matrix is \
                 singular to working precision (condition about {eigenvector_condition:.1e}); move only the slow \
                 modes with partial placement (`obsblock place --partial`, `place_partial`), use more inputs, or \
                 cluster the poles less"
            ),
            Self::ModalData { what } => write!(f, "inconsistent modal data: {what}"),
            Self::Inaccurate { warning } => {
                write!(f, "placement rejected (strict mode): {warning}")
            }
            Self::Linalg(e) => write!(f, "linear algebra failure: {e}"),
            Self::BackendInconsistent { what } => {
                write!(
                    f,
                    "the linear-algebra backend returned an inconsistent result ({what}); try the other backend"
                )
            }
        }
    }
}

impl std::error::Error for PlaceError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Linalg(e) => Some(e),
            _ => None,
        }
    }
}

impl From<LinalgError> for PlaceError {
    fn from(e: LinalgError) -> Self {
        Self::Linalg(e)
    }
}

/// Something about a computed gain the caller must know; the gain is still returned.
#[derive(Debug, Clone, PartialEq)]
pub enum PlaceWarning {
    /// The achieved poles miss the requested ones by more than `PlaceParams::accuracy`.
    /// Typical for full placement of many poles through few inputs (e.g. an n = 40 network
    /// observed by 5 sensors): the eigenvector matrix is then so ill-conditioned that no
    /// double-precision gain does better. Partial placement of the slow modes is the remedy.
    PolesMissed {
        /// Largest relative pole error.
        max_rel_error: f64,
        /// The accuracy that was asked for.
        accuracy: f64,
        /// Condition number of the closed-loop eigenvector matrix.
        eigenvector_condition: f64,
    },
    /// The error is within `accuracy` but larger than the conditioning predicts
    /// (`predicted` = first-order bound `c n eps cond(X) scale / |p|`).
    WorseThanPredicted {
        /// Largest relative pole error.
        max_rel_error: f64,
        /// The predicted bound.
        predicted: f64,
        /// Condition number of the closed-loop eigenvector matrix.
        eigenvector_condition: f64,
    },
    /// Partial placement changed modes it should have kept (the moved and kept eigenvalues are
    /// too close for their eigenvectors to separate, or the modal data were inaccurate).
    KeptModesMoved {
        /// Largest relative change of a kept eigenvalue (or the invariance residual when no dense
        /// check was done).
        max_rel_error: f64,
        /// The accuracy that was asked for.
        accuracy: f64,
    },
    /// The gain is large relative to the system: `norm > ratio * scale` (see `PlaceParams::gain_ratio`).
    LargeGain {
        /// Spectral norm of the gain.
        norm: f64,
        /// `ratio * max(norm(A), max |pole|)`, the threshold that was exceeded.
        threshold: f64,
    },
}

impl fmt::Display for PlaceWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::PolesMissed {
                max_rel_error,
                accuracy,
                eigenvector_condition,
            } => write!(
                f,
                "the achieved poles miss the requested ones by up to {max_rel_error:.2e} (relative), above \
                 the accuracy {accuracy:.1e}; the closed-loop eigenvector matrix has condition \
                 {eigenvector_condition:.2e}, so full placement is ill-conditioned here: move only the slow \
                 modes with partial placement (`obsblock place --partial`, `place_partial`) or use more inputs"
            ),
            Self::WorseThanPredicted {
                max_rel_error,
                predicted,
                eigenvector_condition,
            } => write!(
                f,
                "pole error {max_rel_error:.2e} exceeds the {predicted:.2e} predicted from the eigenvector \
                 condition {eigenvector_condition:.2e}; treat the gain with suspicion"
            ),
            Self::KeptModesMoved {
                max_rel_error,
                accuracy,
            } => write!(
                f,
                "modes that partial placement should keep moved by up to {max_rel_error:.2e} (relative), above \
                 {accuracy:.1e}; the moved and kept modes are not well separated (move whole clusters of \
                 close eigenvalues together)"
            ),
            Self::LargeGain { norm, threshold } => write!(
                f,
                "the gain has norm {norm:.2e}, above {threshold:.2e}; such gains amplify measurement noise \
                 and transients (choose slower poles, more inputs/sensors, or partial placement)"
            ),
        }
    }
}

/// Complex numbers in messages: the one style of [`obsblock_linalg::format`].
pub(crate) use obsblock_linalg::format::complex as fmt_c;
