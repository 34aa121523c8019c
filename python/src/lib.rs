//! `obsblock._obsblock`: the native half of the `obsblock` Python package. Each function binds
//! one library call of `obsblock::pipeline` (design, check, simulate, place) and releases the
//! GIL while it computes, so a thread pool runs designs in parallel. Reports cross as the same
//! JSON text that `--json` prints (the pure-Python half turns vectors and matrices into numpy
//! arrays); simulation traces and gains cross as numpy arrays directly.
//!
//! Failures raise the package's exceptions (`obsblock.ObsblockError`, a `ValueError`, and its
//! subclasses `InfeasibleError` and `TooCostlyError`); a panic, which is a bug, raises
//! `obsblock.InternalError` instead of aborting the interpreter.

use pyo3::prelude::*;

mod args;
mod errors;
mod functions;

/// The native module.
#[pymodule]
fn _obsblock(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(functions::design, m)?)?;
    m.add_function(wrap_pyfunction!(functions::check, m)?)?;
    m.add_function(wrap_pyfunction!(functions::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(functions::robustness, m)?)?;
    m.add_function(wrap_pyfunction!(functions::place, m)?)?;
    m.add_function(wrap_pyfunction!(functions::scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(functions::builtin_names, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
