//! The error type of every fallible simulation operation.
//!
//! Messages say what was wrong and what to do; node, observer and sample numbers in messages are
//! 1-based, as in the paper and in every file obsblock writes.

use std::fmt;

use obsblock_linalg::LinalgError;

/// What went wrong while setting up or running a simulation.
#[derive(Debug, Clone, PartialEq)]
pub enum SimError {
    /// The initial state has the wrong number of entries.
    InitialStateLength {
        /// Number of nodes of the network.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// An observer's initial estimate has the wrong number of entries.
    EstimateLength {
        /// Observer number (1-based).
        observer: usize,
        /// Number of nodes of the network.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// The number of observer initial estimates does not match the number of observers.
    EstimateCount {
        /// Observers of the closed loop.
        expected: usize,
        /// Initial estimates given.
        found: usize,
    },
    /// An input holds NaN or an infinity.
    NonFinite {
        /// Which input (e.g. `"x(0)"`, `"observer gain K"`).
        what: String,
        /// Position of the first offending entry, as text with 1-based indices.
        at: String,
    },
    /// Matrix or vector shapes do not fit together.
    DimensionMismatch {
        /// Which input.
        what: String,
        /// The shape expected.
        expected: String,
        /// The shape found.
        found: String,
    },
    /// A time step that is zero, negative or not finite.
    InvalidStep {
        /// The step given.
        dt: f64,
    },
    /// A time span that ends before (or where) it starts, or is not finite.
    InvalidTimeSpan {
        /// Start time.
        start: f64,
        /// End time.
        end: f64,
    },
    /// Sample times that are not strictly increasing.
    NonIncreasingTimes {
        /// Sample number (1-based) of the first time not larger than its predecessor.
        sample: usize,
    },
    /// A time grid with no samples, or one with more samples than a simulation can hold.
    GridSize {
        /// Samples requested.
        samples: f64,
    },
    /// A tolerance or integrator option outside its valid range.
    InvalidOption {
        /// Which option.
        what: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// A rank-one gain `g w^T / (w^T vhat)` whose denominator vanishes.
    DegenerateRankOne {
        /// The value of `w^T vhat`.
        denominator: f64,
    },
    /// The adaptive integrator's step fell below what double precision can resolve.
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
        /// Step size at failure.
        h: f64,
    },
    /// The adaptive integrator needed more steps than allowed.
    TooManySteps {
        /// Time reached.
        t: f64,
        /// Steps taken.
        steps: usize,
    },
    /// The simulated state overflowed (the loop is unstable or the data are wrong).
    Diverged {
        /// Time at which a non-finite state appeared.
        t: f64,
    },
    /// The operation needs a loop with observers and this one has none (or the other way round).
    WrongLoop {
        /// What was asked.
        what: &'static str,
        /// Which kind of loop was given.
        found: &'static str,
    },
    /// The matrix exponential overflowed double precision (the matrix times the step is too large).
    ExponentialOverflow {
        /// 1-norm of the matrix that was exponentiated.
        norm: f64,
    },
    /// A decomposition failed.
    Linalg(LinalgError),
    /// Writing a trace or figure failed.
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InitialStateLength { expected, found } => write!(
                f,
                "the initial state x(0) has {found} entries but the network has {expected} nodes; give one value per node"
            ),
            Self::EstimateLength {
                observer,
                expected,
                found,
            } => write!(
                f,
                "the initial estimate of observer {observer} has {found} entries but the network has {expected} nodes; give one value per node"
            ),
            Self::EstimateCount { expected, found } => write!(
                f,
                "{found} observer initial estimates given but the loop has {expected} observers; give one per observer or none (zero estimates)"
            ),
            Self::NonFinite { what, at } => {
                write!(
                    f,
                    "{what} has a non-finite value (NaN or infinity) at {at}; check the input data"
                )
            }
            Self::DimensionMismatch {
                what,
                expected,
                found,
            } => {
                write!(f, "{what}: expected {expected}, found {found}")
            }
            Self::InvalidStep { dt } => {
                write!(
                    f,
                    "the time step must be positive and finite, got {dt}; pass a step such as 0.01"
                )
            }
            Self::InvalidTimeSpan { start, end } => write!(
                f,
                "the simulation must end after it starts, got start {start} and end {end}; pass an end time larger than the start"
            ),
            Self::NonIncreasingTimes { sample } => write!(
                f,
                "sample time {sample} is not larger than the one before it; sample times must be finite and strictly increasing"
            ),
            Self::GridSize { samples } => write!(
                f,
                "the time grid would have {samples} samples; use between 1 and 10^8 samples (a larger step or a shorter span)"
            ),
            Self::InvalidOption { what, reason } => write!(f, "invalid {what}: {reason}"),
            Self::DegenerateRankOne { denominator } => write!(
                f,
                "the rank-one gain g w^T / (w^T vhat) is undefined: w^T vhat = {denominator:e}; the blocked eigenvector must not be orthogonal to the left eigenvector"
            ),
            Self::StepSizeUnderflow { t, h } => write!(
                f,
                "the adaptive integrator's step fell to {h:e} at t = {t}; the loop is too stiff for an explicit method (large observer gains): use exact propagation"
            ),
            Self::TooManySteps { t, steps } => write!(
                f,
                "the adaptive integrator took {steps} steps and only reached t = {t}; the loop is stiff (large gains) or the span long: raise max_steps, loosen tolerances or use exact propagation"
            ),
            Self::Diverged { t } => write!(
                f,
                "the simulated state became non-finite at t = {t}; the closed loop is unstable or its gains are wrong"
            ),
            Self::WrongLoop { what, found } => {
                write!(f, "{what} is not available for a {found} loop")
            }
            Self::ExponentialOverflow { norm } => write!(
                f,
                "the matrix exponential overflowed (1-norm {norm:e}): the closed loop grows too fast over one step; use a smaller step or check the gains"
            ),
            Self::Linalg(e) => write!(f, "linear algebra failed: {e}"),
            Self::Io { path, message } => write!(f, "cannot write {path}: {message}"),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Linalg(e) => Some(e),
            _ => None,
        }
    }
}

impl From<LinalgError> for SimError {
    fn from(e: LinalgError) -> Self {
        Self::Linalg(e)
    }
}

/// Check every entry of a matrix is finite; `what` names the input in the error.
pub(crate) fn check_finite_matrix(what: &str, m: &nalgebra::DMatrix<f64>) -> Result<(), SimError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(SimError::NonFinite {
                    what: what.to_string(),
                    at: format!("row {}, column {}", i + 1, j + 1),
                });
            }
        }
    }
    Ok(())
}

/// Check every entry of a vector is finite; `what` names the input in the error.
pub(crate) fn check_finite_vector(what: &str, v: &[f64]) -> Result<(), SimError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(SimError::NonFinite {
            what: what.to_string(),
            at: format!("entry {}", i + 1),
        }),
        None => Ok(()),
    }
}

/// Check a matrix has the given shape; `what` names the input in the error.
pub(crate) fn check_shape(
    what: &str,
    m: &nalgebra::DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), SimError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(SimError::DimensionMismatch {
            what: what.to_string(),
            expected: format!("{rows} x {cols}"),
            found: format!("{} x {}", m.nrows(), m.ncols()),
        });
    }
    Ok(())
}
