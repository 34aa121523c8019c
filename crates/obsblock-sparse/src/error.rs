//! Typed errors of the sparse path. Messages name nodes 1-based and say what to do.

use std::fmt;

use obsblock_linalg::LinalgError;

/// Everything that can go wrong on the sparse path.
#[derive(Debug, Clone, PartialEq)]
pub enum SparseError {
    /// The plant is malformed (sizes, node ids, non-finite entries).
    InvalidPlant {
        /// What is wrong.
        reason: String,
    },
    /// The request would need a dense `n x n` matrix above the documented limit.
    DenseTooLarge {
        /// What needed the dense matrix.
        what: &'static str,
        /// Network size.
        n: usize,
        /// The limit ([`crate::DENSE_LIMIT`] unless overridden).
        limit: usize,
    },
    /// The requested mode index exceeds the number of modes.
    NoSuchMode {
        /// 1-based index requested.
        index: usize,
        /// Number of modes.
        modes: usize,
    },
    /// The request is outside what this path supports (e.g. an interior target on the Lanczos path).
    Unsupported {
        /// What and what to do instead.
        reason: String,
    },
    /// The LU path's factors would fill in past [`crate::SparseParams::lu_flop_limit`]
    /// (estimated by [`crate::LuCost`] before factoring).
    FactorsTooCostly {
        /// Estimated operations of one real factorization.
        flops: f64,
        /// Estimated entries of the factors.
        entries: f64,
        /// The limit.
        limit: f64,
    },
    /// A working array could not be allocated (an address-space limit, or a size beyond any
    /// machine); the message names it and its size.
    OutOfMemory {
        /// What needed the memory: "the Lanczos basis (40 vectors of 10000000 entries)", ...
        what: String,
        /// Bytes asked for.
        bytes: f64,
    },
    /// A Krylov iteration did not reach its tolerance.
    NotConverged {
        /// Which iteration.
        what: &'static str,
        /// Iterations (or matrix-vector products) spent.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
    },
    /// Restarted GMRES made no progress over a cycle, or too little to reach its goal within
    /// its iteration limit: more iterations will not help.
    Stagnated {
        /// Which solve.
        what: &'static str,
        /// Iterations spent.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
        /// Basis vectors per cycle ([`crate::GmresParams::restart`]).
        restart: usize,
    },
    /// The Newton steps on a blocked mode's eigenpair (directed `L`, or a mode by value) did not
    /// reach the eigensolver's tolerance, or moved the eigenvalue towards another mode.
    RefinementFailed {
        /// The eigenvalue before the Newton steps.
        lambda: obsblock_linalg::C64,
        /// Relative residual reached (the larger of right and left).
        residual: f64,
        /// The tolerance it had to meet ([`crate::ArnoldiParams::tolerance`]).
        tolerance: f64,
        /// How far the steps moved the eigenvalue.
        moved: f64,
        /// Its distance to the nearest other computed mode before the steps.
        gap: f64,
    },
    /// A sparse factorization failed (exactly singular shifted matrix, out of memory).
    Factorization {
        /// What failed.
        reason: String,
    },
    /// `C_O V_h` is singular: output feedback cannot block with these sensors.
    SingularSensing {
        /// Reciprocal condition number of `C_O V_h`.
        reciprocal_condition: f64,
    },
    /// A dense kernel failed.
    Linalg(LinalgError),
    /// A step shared with the dense engine refused (e.g. the blocking-set rule).
    Design(obsblock_assign::DesignError),
}

impl fmt::Display for SparseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidPlant { reason } => write!(f, "invalid plant: {reason}"),
            Self::DenseTooLarge { what, n, limit } => write!(
                f,
                "{what} needs a dense {n} x {n} matrix, above the limit of {limit} nodes \
                 ({:.1} GiB); use the sparse low-rank design, or raise the limit explicitly",
                (*n as f64).powi(2) * 8.0 / (1u64 << 30) as f64
            ),
            Self::NoSuchMode { index, modes } => {
                write!(
                    f,
                    "mode {index} does not exist: the network has {modes} modes"
                )
            }
            Self::Unsupported { reason } => write!(f, "not supported on the sparse path: {reason}"),
            Self::FactorsTooCostly {
                flops,
                entries,
                limit,
            } => write!(
                f,
                "the LU path would spend about {flops:.1e} operations per factorization ({entries:.1e} factor \
                 entries, {:.1} GiB) on this network, above the limit of {limit:.1e}: without small vertex \
                 separators the factors fill in; choose the mode by index to design by products (nothing is \
                 factored), or use the dense path (up to {} nodes) or raise the limit \
                 (SparseParams::lu_flop_limit)",
                entries * 16.0 / (1u64 << 30) as f64,
                crate::DENSE_LIMIT
            ),
            Self::OutOfMemory { what, bytes } => write!(
                f,
                "{what} needs {:.2} GiB, and the system refused to allocate it; free memory, raise \
                 the process's memory limit, or design a smaller network",
                bytes / (1u64 << 30) as f64
            ),
            Self::NotConverged {
                what,
                iterations,
                residual,
            } => write!(
                f,
                "{what} did not converge in {iterations} iterations (relative residual {residual:.2e}); \
                 raise the iteration limit or loosen the tolerance"
            ),
            Self::Stagnated {
                what,
                iterations,
                residual,
                restart,
            } => write!(
                f,
                "{what} stagnated: restarted GMRES({restart}) reached a relative residual of \
                 {residual:.2e} after {iterations} iterations and, at its rate over its last cycles, \
                 would not reach its goal within its iteration limit; the bordered matrix at \
                 lambda_p is too ill-conditioned for it (many slow modes crowding near lambda_p, as \
                 in random directed networks of 10^6 nodes): use the LU where its factors fit \
                 (--solver lu, SolverPath::Lu), or a larger restart, more kept corrections or the \
                 other preconditioner (SparseParams::gmres)"
            ),
            Self::RefinementFailed {
                lambda,
                residual,
                tolerance,
                moved,
                gap,
            } => write!(
                f,
                "Newton steps on the eigenpair of {} reached a relative residual of {residual:.2e} \
                 (goal {tolerance:.1e}) and moved the eigenvalue by {moved:.2e}, against a gap of \
                 {gap:.2e} to the nearest other computed mode (at most a quarter of it is allowed): \
                 the mode is too close to another or too ill-conditioned for them; use the LU where \
                 its factors fit (--solver lu, SolverPath::Lu), or a tighter eigensolver tolerance \
                 (ArnoldiParams::tolerance)",
                fmt_c(*lambda)
            ),
            Self::Factorization { reason } => write!(f, "sparse factorization failed: {reason}"),
            Self::SingularSensing {
                reciprocal_condition,
            } => write!(
                f,
                "C_O V_h is singular (reciprocal condition {reciprocal_condition:.2e}): condition 3 of Theorem 1 fails; \
                 move or add sensors, or use state feedback with an observer"
            ),
            Self::Linalg(e) => write!(f, "dense kernel failed: {e}"),
            Self::Design(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SparseError {}

impl From<obsblock_assign::DesignError> for SparseError {
    fn from(e: obsblock_assign::DesignError) -> Self {
        Self::Design(e)
    }
}

impl From<LinalgError> for SparseError {
    fn from(e: LinalgError) -> Self {
        Self::Linalg(e)
    }
}

/// Complex numbers in messages: the one style of [`obsblock_linalg::format`].
pub(crate) use obsblock_linalg::format::complex as fmt_c;
