//! [`PipelineError`]: why a design produced no report, in the user's terms, with a machine kind
//! (`--json` prints `{"error": {"kind", "message", "hint"}}`).

use std::fmt;

use obsblock_assign::DesignError;
use obsblock_sparse::SparseError;

/// Why the pipeline could not produce a design.
#[derive(Debug, Clone)]
pub enum PipelineError {
    /// The scenario or an option is invalid (nothing was computed).
    BadInput {
        /// What is wrong.
        message: String,
        /// What to do about it, when there is something to say.
        hint: Option<String>,
    },
    /// A dense computation would cost more than its budget (estimated from the sizes before
    /// anything ran; [`super::DENSE_FLOP_LIMIT`] unless raised).
    TooCostly {
        /// What would have run.
        what: String,
        /// Its estimated operations.
        flops: f64,
        /// The budget.
        limit: f64,
    },
    /// The dense engine refused or failed.
    Dense(DesignError),
    /// The sparse engine refused or failed.
    Sparse(SparseError),
    /// Every approach asked for failed; the report says why for each.
    NothingDesigned {
        /// The reasons, one per approach.
        reasons: String,
        /// The report with every failure.
        report: Box<super::DesignReport>,
    },
}

impl PipelineError {
    /// A stable machine-readable kind: `bad_input`, `infeasible`, `too_costly`, `failed`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::BadInput { .. } => "bad_input",
            Self::TooCostly { .. } => "too_costly",
            Self::Dense(DesignError::InvalidPlant { .. } | DesignError::InvalidModes { .. })
            | Self::Sparse(SparseError::Design(DesignError::InvalidModes { .. })) => "bad_input",
            Self::Sparse(
                SparseError::FactorsTooCostly { .. }
                | SparseError::DenseTooLarge { .. }
                | SparseError::OutOfMemory { .. },
            ) => "too_costly",
            Self::Sparse(SparseError::InvalidPlant { .. }) => "bad_input",
            Self::NothingDesigned { .. } => "infeasible",
            Self::Dense(_) | Self::Sparse(_) => "infeasible",
        }
    }

    /// What the user can do about it, when there is something to say.
    pub fn hint(&self) -> Option<String> {
        match self {
            Self::Sparse(SparseError::FactorsTooCostly { flops, .. }) => Some(format!(
                "an LU operation limit of {:.0e} (--lu-flop-limit; lu_flop_limit= in Python) takes it on \
                 anyway; for scale, a directed random network of 10^4 nodes (1.2e11) designs in about \
                 90 s on 2 cores",
                flops * 1.01
            )),
            Self::TooCostly { flops, .. } => Some(format!(
                "a dense operation limit of {:.0e} (--dense-flop-limit; dense_flop_limit= in \
                 Python) takes it on anyway; state and output feedback of large networks are the \
                 sparse engine's (--path sparse)",
                flops * 1.01
            )),
            Self::BadInput { hint, .. } => hint.clone(),
            Self::NothingDesigned { .. } => Some(
                "a check of the scenario (`obsblock check`; obsblock.check in Python) shows \
                 controllability, observability and the cutset"
                    .into(),
            ),
            _ => None,
        }
    }
}

impl fmt::Display for PipelineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadInput { message, .. } => write!(f, "{message}"),
            Self::TooCostly { what, flops, limit } => write!(
                f,
                "{what} would take about {flops:.1e} operations (about {} s on 2 cores), above \
                 the limit of {}",
                obsblock_linalg::format::real((flops / super::cost::OPERATIONS_PER_SECOND).round()),
                obsblock_linalg::format::real(*limit)
            ),
            Self::Dense(e) => write!(f, "{e}"),
            Self::Sparse(e) => write!(f, "{e}"),
            Self::NothingDesigned { reasons, .. } => {
                write!(f, "no approach could be designed: {reasons}")
            }
        }
    }
}

impl std::error::Error for PipelineError {}

impl PipelineError {
    /// Bad input without a hint.
    pub fn bad_input(message: impl Into<String>) -> Self {
        Self::BadInput {
            message: message.into(),
            hint: None,
        }
    }

    /// Bad input, and what to do about it.
    pub fn bad_input_with_hint(message: impl Into<String>, hint: impl Into<String>) -> Self {
        Self::BadInput {
            message: message.into(),
            hint: Some(hint.into()),
        }
    }
}

impl From<DesignError> for PipelineError {
    fn from(e: DesignError) -> Self {
        Self::Dense(e)
    }
}

impl From<SparseError> for PipelineError {
    fn from(e: SparseError) -> Self {
        Self::Sparse(e)
    }
}
