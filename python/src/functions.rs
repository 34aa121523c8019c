//! The bound library calls. Each parses its arguments with the GIL held, computes with it
//! released ([`detached`]), and builds its Python result with it held again.

use nalgebra::DMatrix;
use numpy::ndarray::{Array2, Array3};
use numpy::{Complex64, IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use obsblock::pipeline::{self, DesignOptions, PlaceOptions, SimulateOptions, Simulation, Start};
use obsblock_graph::Scenario;
use pyo3::prelude::*;
use pyo3::types::{PyComplex, PyDict};

use crate::args::{Choices, choice, scenario};
use crate::errors::{Failure, bad, detached};

fn to_json<T: serde::Serialize>(value: &T) -> Result<String, Failure> {
    serde_json::to_string(value).map_err(|e| bad(format!("the report could not be written: {e}")))
}

/// Design the controllers of a scenario: the report of `obsblock design --json`, as JSON text.
#[pyfunction]
#[pyo3(signature = (
    scenario_text, is_json, *, approach=None, engine=None, backend=None, mode_index=None,
    lambda_p=None, block=None, block_count=None, block_among=None, blocking=None, sensors=None,
    direction=None, formula=None, full=false, robustness=false, lu_flop_limit=None,
    dense_flop_limit=None, solver=None
))]
#[allow(clippy::too_many_arguments)]
pub fn design(
    py: Python<'_>,
    scenario_text: &str,
    is_json: bool,
    approach: Option<&str>,
    engine: Option<&str>,
    backend: Option<&str>,
    mode_index: Option<usize>,
    lambda_p: Option<(f64, f64)>,
    block: Option<Vec<usize>>,
    block_count: Option<usize>,
    block_among: Option<usize>,
    blocking: Option<&str>,
    sensors: Option<Vec<usize>>,
    direction: Option<&str>,
    formula: Option<&str>,
    full: bool,
    robustness: bool,
    lu_flop_limit: Option<f64>,
    dense_flop_limit: Option<f64>,
    solver: Option<&str>,
) -> PyResult<String> {
    let choices = Choices {
        backend,
        mode_index,
        lambda_p,
        block,
        block_count,
        block_among,
        blocking,
        sensors,
        direction,
        dense_flop_limit,
    };
    detached(py, || {
        let (scenario, label) = scenario(scenario_text, is_json)?;
        let defaults = DesignOptions::default();
        let options = DesignOptions {
            approach: choice("approach", approach)?.unwrap_or(defaults.approach),
            engine: choice("engine", engine)?.unwrap_or(defaults.engine),
            formula: choice("formula", formula)?.unwrap_or(defaults.formula),
            full,
            robustness,
            lu_flop_limit: lu_flop_limit.unwrap_or(defaults.lu_flop_limit),
            solver: choice("solver", solver)?.unwrap_or(defaults.solver),
            ..choices.options(&label)?
        };
        to_json(&pipeline::design(&scenario, &options)?)
    })
}

/// Design a gain with its leak Jacobian, then sample perturbed edge weights: the JSON of
/// `obsblock robustness --json`, `{"design", "monte_carlo"}`.
#[pyfunction]
#[pyo3(signature = (
    scenario_text, is_json, *, approach=None, backend=None, mode_index=None, lambda_p=None,
    block=None, blocking=None, sensors=None, direction=None, relative_error=None, samples=None,
    seed=None, dense_flop_limit=None
))]
#[allow(clippy::too_many_arguments)]
pub fn robustness(
    py: Python<'_>,
    scenario_text: &str,
    is_json: bool,
    approach: Option<&str>,
    backend: Option<&str>,
    mode_index: Option<usize>,
    lambda_p: Option<(f64, f64)>,
    block: Option<Vec<usize>>,
    blocking: Option<&str>,
    sensors: Option<Vec<usize>>,
    direction: Option<&str>,
    relative_error: Option<f64>,
    samples: Option<usize>,
    seed: Option<u64>,
    dense_flop_limit: Option<f64>,
) -> PyResult<String> {
    let choices = Choices {
        backend,
        mode_index,
        lambda_p,
        block,
        block_count: None,
        block_among: None,
        blocking,
        sensors,
        direction,
        dense_flop_limit,
    };
    detached(py, || {
        let (scenario, label) = scenario(scenario_text, is_json)?;
        let defaults = pipeline::RobustnessOptions::default();
        let approach = match approach {
            None | Some("state") => pipeline::Approach::State,
            Some("output") => pipeline::Approach::Output,
            Some(other) => {
                return Err(bad(format!(
                    "approach must be state or output (the gain held fixed), not `{other}`"
                )));
            }
        };
        let options = pipeline::RobustnessOptions {
            design: DesignOptions {
                approach,
                ..choices.options(&label)?
            },
            monte_carlo: pipeline::MonteCarloParams {
                relative_error: relative_error.unwrap_or(defaults.monte_carlo.relative_error),
                samples: samples.unwrap_or(defaults.monte_carlo.samples),
                seed: seed.unwrap_or(defaults.monte_carlo.seed),
            },
        };
        to_json(&pipeline::robustness(&scenario, &options, &|_| {})?)
    })
}

/// What a scenario allows before designing: the report of `obsblock check --json`, as JSON text.
#[pyfunction]
#[pyo3(signature = (
    scenario_text, is_json, *, backend=None, dense_flop_limit=None, modes=None, engine=None,
    slowest=None, lu_flop_limit=None, solver=None
))]
#[allow(clippy::too_many_arguments)]
pub fn check(
    py: Python<'_>,
    scenario_text: &str,
    is_json: bool,
    backend: Option<&str>,
    dense_flop_limit: Option<f64>,
    modes: Option<usize>,
    engine: Option<&str>,
    slowest: Option<usize>,
    lu_flop_limit: Option<f64>,
    solver: Option<&str>,
) -> PyResult<String> {
    detached(py, || {
        let (scenario, label) = scenario(scenario_text, is_json)?;
        let defaults = pipeline::CheckOptions::default();
        let options = pipeline::CheckOptions {
            backend: choice("backend", backend)?.unwrap_or_default(),
            dense_flop_limit: dense_flop_limit.unwrap_or(defaults.dense_flop_limit),
            modes,
            engine: choice("engine", engine)?.unwrap_or(defaults.engine),
            slowest: slowest.unwrap_or(defaults.slowest),
            lu_flop_limit: lu_flop_limit.unwrap_or(defaults.lu_flop_limit),
            solver: choice("solver", solver)?.unwrap_or(defaults.solver),
        };
        to_json(&pipeline::check_with(&scenario, &options, &label)?)
    })
}

/// Simulate a closed loop and the adversary check: numpy arrays, and the design report as JSON
/// text under `"design"`.
#[pyfunction]
#[pyo3(signature = (
    scenario_text, is_json, *, approach=None, engine=None, backend=None, mode_index=None,
    lambda_p=None, block=None, block_count=None, block_among=None, blocking=None, sensors=None,
    direction=None, t_end=None, dt=None, x0=None, x0_values=None, nodes=None,
    dense_flop_limit=None
))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario_text: &str,
    is_json: bool,
    approach: Option<&str>,
    engine: Option<&str>,
    backend: Option<&str>,
    mode_index: Option<usize>,
    lambda_p: Option<(f64, f64)>,
    block: Option<Vec<usize>>,
    block_count: Option<usize>,
    block_among: Option<usize>,
    blocking: Option<&str>,
    sensors: Option<Vec<usize>>,
    direction: Option<&str>,
    t_end: Option<f64>,
    dt: Option<f64>,
    x0: Option<&str>,
    x0_values: Option<Vec<f64>>,
    nodes: Option<Vec<usize>>,
    dense_flop_limit: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let choices = Choices {
        backend,
        mode_index,
        lambda_p,
        block,
        block_count,
        block_among,
        blocking,
        sensors,
        direction,
        dense_flop_limit,
    };
    let outcome = detached(py, || {
        let (scenario, label) = scenario(scenario_text, is_json)?;
        let start = match (x0, x0_values) {
            (_, Some(values)) => Start::Given(values),
            (None | Some("scenario"), None) => Start::Scenario,
            (Some("ramp"), None) => Start::Ramp,
            (Some("ones"), None) => Start::Ones,
            (Some("random"), None) => Start::Random,
            (Some(other), None) => {
                return Err(bad(format!(
                    "x0 must be an array of one value per node, or one of scenario, ramp, ones, \
                     random; not `{other}`"
                )));
            }
        };
        let design = choices.options(&label)?;
        let options = SimulateOptions {
            approach: choice("approach", approach)?.unwrap_or_default(),
            design: DesignOptions {
                engine: choice("engine", engine)?.unwrap_or(design.engine),
                ..design
            },
            t_end,
            dt,
            start,
            nodes,
        };
        let simulation = pipeline::simulate(&scenario, &options)?;
        let report = to_json(&simulation.report)?;
        let engine = to_json(&simulation.engine)?;
        Ok((simulation, report, engine))
    })?;
    simulation_dict(py, &outcome.0, outcome.1, outcome.2)
}

fn array2(m: &DMatrix<f64>) -> Array2<f64> {
    Array2::from_shape_fn(m.shape(), |(i, j)| m[(i, j)])
}

/// `count x rows x cols`, from matrices of one shape (`rows x cols` when there are none).
fn array3<'a>(
    ms: impl ExactSizeIterator<Item = &'a DMatrix<f64>>,
    rows: usize,
    cols: usize,
) -> Array3<f64> {
    let ms: Vec<&DMatrix<f64>> = ms.collect();
    Array3::from_shape_fn((ms.len(), rows, cols), |(k, i, j)| ms[k][(i, j)])
}

fn complex_array<'py>(
    py: Python<'py>,
    zs: &[obsblock_linalg::C64],
) -> Bound<'py, PyArray1<Complex64>> {
    let values: Vec<Complex64> = zs.iter().map(|z| Complex64::new(z.re, z.im)).collect();
    PyArray1::from_vec(py, values)
}

fn simulation_dict<'py>(
    py: Python<'py>,
    s: &Simulation,
    report: String,
    engine: String,
) -> PyResult<Bound<'py, PyDict>> {
    let t = &s.trace;
    let (n, k) = (t.nodes, t.t.len());
    let out = PyDict::new(py);
    out.set_item("approach", s.approach)?;
    out.set_item("t", t.t.clone().into_pyarray(py))?;
    out.set_item("states", array2(&t.states).into_pyarray(py))?;
    let state_nodes: Vec<usize> = t.state_nodes.iter().map(|k| k + 1).collect();
    out.set_item("state_nodes", state_nodes.into_pyarray(py))?;
    out.set_item(
        "estimation_errors",
        array3(
            t.errors.iter(),
            t.errors.first().map_or(n, |e| e.nrows()),
            k,
        )
        .into_pyarray(py),
    )?;
    let norms = Array2::from_shape_fn((t.error_norms.len(), k), |(i, j)| t.error_norms[i][j]);
    out.set_item("estimation_error_norm", norms.into_pyarray(py))?;
    out.set_item("inputs", array2(&t.inputs).into_pyarray(py))?;
    out.set_item(
        "operator_outputs",
        array2(&t.operator_outputs).into_pyarray(py),
    )?;
    out.set_item(
        "adversary_outputs",
        array2(&t.adversary_outputs).into_pyarray(py),
    )?;
    out.set_item("convergence_time", s.convergence_time())?;
    out.set_item(
        "lambda_p",
        PyComplex::from_doubles(py, s.lambda_p.re, s.lambda_p.im),
    )?;
    match &s.eigenvalues {
        Some((open, closed)) => {
            let eigenvalues = PyDict::new(py);
            eigenvalues.set_item("open_loop", complex_array(py, open))?;
            eigenvalues.set_item("closed_loop", complex_array(py, closed))?;
            out.set_item("eigenvalues", eigenvalues)?;
        }
        None => out.set_item("eigenvalues", py.None())?,
    }
    out.set_item("engine", engine)?;
    let c = &s.check;
    let adversary = PyDict::new(py);
    adversary.set_item("max_output_difference", c.adversary_difference)?;
    adversary.set_item("operator_output_difference", c.operator_difference)?;
    adversary.set_item("state_difference", c.state_difference)?;
    adversary.set_item("open_loop_output_difference", c.open_loop_difference)?;
    adversary.set_item("shift", c.shift)?;
    adversary.set_item("gap", c.adversary_gap.clone().into_pyarray(py))?;
    adversary.set_item("open_loop_gap", c.open_loop_gap.clone().into_pyarray(py))?;
    let m = t.adversary_outputs.nrows();
    let outputs =
        |runs: &[obsblock::sim::Trace; 2]| array3(runs.iter().map(|r| &r.adversary_outputs), m, k);
    adversary.set_item("closed_loop_outputs", outputs(&c.closed).into_pyarray(py))?;
    adversary.set_item("open_loop_outputs", outputs(&c.open).into_pyarray(py))?;
    out.set_item("adversary", adversary)?;
    out.set_item("design", report)?;
    Ok(out)
}

/// Pole placement: the report of `obsblock place --json` (JSON text), whose `gain` is `K` with
/// `eig(A - B K) = poles`.
#[pyfunction]
#[pyo3(signature = (a, b, poles, *, partial=false, backend=None))]
pub fn place<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    poles: PyReadonlyArray1<'py, Complex64>,
    partial: bool,
    backend: Option<&str>,
) -> PyResult<String> {
    let matrix = |m: &PyReadonlyArray2<'py, f64>| {
        let v = m.as_array();
        DMatrix::from_fn(v.nrows(), v.ncols(), |i, j| v[[i, j]])
    };
    let (a, b) = (matrix(&a), matrix(&b));
    let poles: Vec<obsblock_linalg::C64> = poles
        .as_array()
        .iter()
        .map(|z| obsblock_linalg::C64::new(z.re, z.im))
        .collect();
    detached(py, || {
        let options = PlaceOptions {
            partial,
            backend: choice("backend", backend)?.unwrap_or_default(),
        };
        to_json(&pipeline::place(&a, &b, &poles, &options)?)
    })
}

/// A scenario (name, path or JSON text) validated and written back as scenario-file JSON.
#[pyfunction]
pub fn scenario_json(py: Python<'_>, scenario_text: &str, is_json: bool) -> PyResult<String> {
    detached(py, || {
        Ok(scenario(scenario_text, is_json)?.0.to_json_string_pretty())
    })
}

/// The built-in scenario names.
#[pyfunction]
pub fn builtin_names() -> Vec<&'static str> {
    Scenario::builtin_names()
}
