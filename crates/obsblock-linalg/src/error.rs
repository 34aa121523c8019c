//! The error type of every fallible linear-algebra operation.

use std::fmt;

/// What went wrong in a decomposition or solve. Messages say what was wrong and what to try.
#[derive(Debug, Clone, PartialEq)]
pub enum LinalgError {
    /// The operation needs a square matrix.
    NotSquare {
        /// Which operation.
        operation: &'static str,
        /// Rows of the input.
        rows: usize,
        /// Columns of the input.
        cols: usize,
    },
    /// The operation got a matrix with no rows or no columns.
    Empty {
        /// Which operation.
        operation: &'static str,
    },
    /// Operand shapes do not fit together.
    DimensionMismatch {
        /// Which operation.
        operation: &'static str,
        /// The shape expected, as text (e.g. "b with 5 rows").
        expected: String,
        /// The shape found.
        found: String,
    },
    /// An input entry is NaN or infinite.
    NonFinite {
        /// Which operation.
        operation: &'static str,
        /// Row of the first offending entry (0-based).
        row: usize,
        /// Column of the first offending entry (0-based).
        col: usize,
    },
    /// The matrix is singular to working precision (a zero or tiny pivot).
    Singular {
        /// Which operation.
        operation: &'static str,
        /// Estimated reciprocal condition number (0 for an exactly zero pivot).
        rcond: f64,
    },
    /// An iterative algorithm did not converge.
    NoConvergence {
        /// Which operation.
        operation: &'static str,
        /// Iterations spent (0: not reported, as by faer).
        iterations: usize,
    },
}

impl fmt::Display for LinalgError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotSquare {
                operation,
                rows,
                cols,
            } => {
                write!(f, "{operation}: needs a square matrix, got {rows} x {cols}")
            }
            Self::Empty { operation } => write!(f, "{operation}: the matrix is empty"),
            Self::DimensionMismatch {
                operation,
                expected,
                found,
            } => {
                write!(f, "{operation}: expected {expected}, found {found}")
            }
            Self::NonFinite {
                operation,
                row,
                col,
            } => write!(
                f,
                "{operation}: entry ({}, {}) is not finite (NaN or infinity); check the input data",
                row + 1,
                col + 1
            ),
            Self::Singular { operation, rcond } => write!(
                f,
                "{operation}: the matrix is singular to working precision (reciprocal condition about {rcond:.1e})"
            ),
            Self::NoConvergence {
                operation,
                iterations: 0,
            } => write!(
                f,
                "{operation}: did not converge; the matrix may be badly scaled"
            ),
            Self::NoConvergence {
                operation,
                iterations,
            } => write!(
                f,
                "{operation}: did not converge after {iterations} iterations; the matrix may be badly scaled"
            ),
        }
    }
}

impl std::error::Error for LinalgError {}
