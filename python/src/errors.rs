//! Library errors as the package's Python exceptions (defined in `obsblock/_errors.py`), and
//! panics caught before they reach the interpreter.

use std::panic::{AssertUnwindSafe, catch_unwind};

use obsblock::pipeline::PipelineError;
use pyo3::prelude::*;

/// A failure on the Rust side, before it becomes a Python exception (built once the GIL is
/// held again).
pub enum Failure {
    /// A library error.
    Pipeline(PipelineError),
    /// A panic: a bug in obsblock.
    Panic(String),
}

impl From<PipelineError> for Failure {
    fn from(e: PipelineError) -> Self {
        Self::Pipeline(e)
    }
}

/// Bad input, in the caller's terms.
pub fn bad(message: impl Into<String>) -> Failure {
    Failure::Pipeline(PipelineError::bad_input(message))
}

/// Run `f` with the GIL released, catching a panic.
pub fn detached<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, Failure> + Send,
) -> PyResult<T> {
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
            let text = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(Failure::Panic(text))
        })
    });
    outcome.map_err(|f| raise(py, f))
}

/// The Python exception for a failure.
pub fn raise(py: Python<'_>, failure: Failure) -> PyErr {
    let (class, message, kind, hint, report) = match &failure {
        Failure::Pipeline(e) => {
            let report = match e {
                PipelineError::NothingDesigned { report, .. } => serde_json::to_string(report).ok(),
                _ => None,
            };
            let class = match e.kind() {
                "infeasible" => "InfeasibleError",
                "too_costly" => "TooCostlyError",
                _ => "ObsblockError",
            };
            (class, e.to_string(), e.kind(), e.hint(), report)
        }
        Failure::Panic(text) => (
            "InternalError",
            format!("internal error in obsblock (a bug; please report it with the input): {text}"),
            "internal",
            None,
            None,
        ),
    };
    let built = py
        .import("obsblock._errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1((message, kind, hint, report)));
    match built {
        Ok(exception) => PyErr::from_value(exception),
        Err(e) => e,
    }
}
