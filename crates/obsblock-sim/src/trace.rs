//! Simulation traces: time, states, estimates, estimation errors, inputs and outputs, per sample.

use nalgebra::{DMatrix, DVector};

use crate::closed_loop::ClosedLoop;
use crate::network::selected_node;
use crate::operator::LinearOperator;

/// What a simulation keeps at each sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Record {
    /// Everything: states and every observer's estimation errors as well as inputs and outputs.
    #[default]
    Full,
    /// Inputs, outputs and estimation-error norms only (for large networks).
    Outputs,
}

/// Which node each input, sensor, compromised output and observer belongs to (1-based), when the
/// matrices are selectors; `None` for a row or column that is not a unit vector.
#[derive(Debug, Clone, PartialEq, Eq, Default, serde::Serialize)]
pub struct NodeLabels {
    /// Actuation node of each input (column of `B`).
    pub inputs: Vec<Option<usize>>,
    /// Sensor node of each operator output (row of `C_O`).
    pub sensors: Vec<Option<usize>>,
    /// Compromised node of each adversary output (row of `C_A`).
    pub compromised: Vec<Option<usize>>,
}

/// A simulated trajectory. Matrices have one column per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Which loop (`open`, `output feedback`, ...).
    pub kind: &'static str,
    /// Number of nodes n.
    pub nodes: usize,
    /// Sample times.
    pub t: Vec<f64>,
    /// `x(t_k)`, n x K (0 x K with [`Record::Outputs`]).
    pub states: DMatrix<f64>,
    /// Estimation errors `e_i(t_k) = x - xhat_i`, one n x K matrix per observer (empty with
    /// [`Record::Outputs`]).
    pub errors: Vec<DMatrix<f64>>,
    /// `||e_i(t_k)||_2`, one list per observer.
    pub error_norms: Vec<Vec<f64>>,
    /// Inputs `u(t_k)`, q x K.
    pub inputs: DMatrix<f64>,
    /// Operator's outputs `y_O(t_k)`, h x K.
    pub operator_outputs: DMatrix<f64>,
    /// Adversary's outputs `y_A(t_k)`, m x K.
    pub adversary_outputs: DMatrix<f64>,
    /// Node of each input, sensor and compromised output.
    pub labels: NodeLabels,
}

impl Trace {
    /// The first sample time from which every observer's estimation error stays at or below
    /// `fraction` of its initial value; `None` when some error is still above it at the end.
    pub fn convergence_time(&self, fraction: f64) -> Option<f64> {
        let mut from = 0;
        for k in 0..self.t.len() {
            let above = self
                .error_norms
                .iter()
                .any(|e| e[k] > fraction * e[0].max(f64::MIN_POSITIVE));
            if above {
                from = k + 1;
            }
        }
        self.t.get(from).copied()
    }

    /// Number of samples K.
    pub fn samples(&self) -> usize {
        self.t.len()
    }

    /// Number of observers.
    pub fn observers(&self) -> usize {
        self.error_norms.len()
    }

    /// Observer i's estimates `xhat_i = x - e_i` (n x K); `None` without full records.
    pub fn estimates(&self, observer: usize) -> Option<DMatrix<f64>> {
        let e = self.errors.get(observer)?;
        (self.states.nrows() == self.nodes).then(|| &self.states - e)
    }

    /// The state at sample k, when recorded.
    pub fn state(&self, k: usize) -> Option<DVector<f64>> {
        (self.states.nrows() == self.nodes && k < self.samples())
            .then(|| self.states.column(k).into_owned())
    }
}

/// Collects samples of a closed loop's block state.
pub(crate) struct Recorder<'a, M> {
    cl: &'a ClosedLoop<M>,
    record: Record,
    t: Vec<f64>,
    states: Vec<f64>,
    errors: Vec<Vec<f64>>,
    error_norms: Vec<Vec<f64>>,
    inputs: Vec<f64>,
    y_o: Vec<f64>,
    y_a: Vec<f64>,
}

impl<'a, M: LinearOperator> Recorder<'a, M> {
    pub(crate) fn new(cl: &'a ClosedLoop<M>, record: Record, samples: usize) -> Self {
        let n = cl.nodes();
        let p = cl.observers();
        let full = record == Record::Full;
        Self {
            cl,
            record,
            t: Vec::with_capacity(samples),
            states: Vec::with_capacity(if full { n * samples } else { 0 }),
            errors: vec![Vec::with_capacity(if full { n * samples } else { 0 }); p],
            error_norms: vec![Vec::with_capacity(samples); p],
            inputs: Vec::new(),
            y_o: Vec::new(),
            y_a: Vec::new(),
        }
    }

    pub(crate) fn push(&mut self, t: f64, z: &[f64]) {
        let n = self.cl.nodes();
        self.t.push(t);
        if self.record == Record::Full {
            self.states.extend_from_slice(&z[..n]);
        }
        for i in 0..self.cl.observers() {
            let e = &z[n * (1 + i)..n * (2 + i)];
            self.error_norms[i].push(e.iter().map(|v| v * v).sum::<f64>().sqrt());
            if self.record == Record::Full {
                self.errors[i].extend_from_slice(e);
            }
        }
        self.inputs.extend(self.cl.input(z));
        self.y_o.extend(self.cl.operator_output(z));
        self.y_a.extend(self.cl.adversary_output(z));
    }

    pub(crate) fn finish(self) -> Trace {
        let k = self.t.len();
        let net = self.cl.network();
        let n = self.cl.nodes();
        let rows = if self.record == Record::Full { n } else { 0 };
        let labels = NodeLabels {
            inputs: net
                .b()
                .column_iter()
                .map(|c| selected_node(c.iter().copied()).map(|i| i + 1))
                .collect(),
            sensors: net
                .c_o()
                .row_iter()
                .map(|r| selected_node(r.iter().copied()).map(|i| i + 1))
                .collect(),
            compromised: net
                .c_a()
                .row_iter()
                .map(|r| selected_node(r.iter().copied()).map(|i| i + 1))
                .collect(),
        };
        Trace {
            kind: self.cl.controller().kind(),
            nodes: n,
            states: DMatrix::from_vec(rows, k, self.states),
            errors: self
                .errors
                .into_iter()
                .map(|e| DMatrix::from_vec(rows, k, e))
                .collect(),
            error_norms: self.error_norms,
            inputs: DMatrix::from_vec(net.inputs(), k, self.inputs),
            operator_outputs: DMatrix::from_vec(net.c_o().nrows(), k, self.y_o),
            adversary_outputs: DMatrix::from_vec(net.c_a().nrows(), k, self.y_a),
            t: self.t,
            labels,
        }
    }
}
