//! Simulation traces: time, states, estimates, estimation errors, inputs and outputs, per sample.

use nalgebra::{DMatrix, DVector};

use crate::SimError;
use crate::closed_loop::ClosedLoop;
use crate::network::selected_node;
use crate::operator::LinearOperator;

/// What a simulation keeps at each sample.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Record {
    /// Everything: states and every observer's estimation errors as well as inputs and outputs.
    #[default]
    Full,
    /// Inputs, outputs and estimation-error norms only (for large networks).
    Outputs,
    /// What [`Record::Outputs`] keeps, and the states of these nodes (0-based; kept sorted,
    /// each once): a few traces of a large network.
    Nodes(Vec<usize>),
}

impl Record {
    /// The nodes whose states are kept, sorted (every node for [`Record::Full`]), after checking
    /// them against a network of `n` nodes.
    pub(crate) fn state_nodes(&self, n: usize) -> Result<Vec<usize>, SimError> {
        match self {
            Self::Full => Ok((0..n).collect()),
            Self::Outputs => Ok(Vec::new()),
            Self::Nodes(nodes) => {
                if let Some(&bad) = nodes.iter().find(|&&k| k >= n) {
                    return Err(SimError::DimensionMismatch {
                        what: "nodes to record".into(),
                        expected: format!("nodes in 1..={n}"),
                        found: format!("node {}", bad + 1),
                    });
                }
                let mut nodes = nodes.clone();
                nodes.sort_unstable();
                nodes.dedup();
                Ok(nodes)
            }
        }
    }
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
    /// `x(t_k)` of the nodes [`Trace::state_nodes`] names, one row each (n x K with
    /// [`Record::Full`], 0 x K with [`Record::Outputs`]).
    pub states: DMatrix<f64>,
    /// The node (0-based) of each row of [`Trace::states`], ascending.
    pub state_nodes: Vec<usize>,
    /// Estimation errors `e_i(t_k) = x - xhat_i`, one n x K matrix per observer (0 x K unless
    /// [`Record::Full`]).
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

    /// Whether every node's state is kept (so row k of [`Trace::states`] is node k).
    pub fn has_all_states(&self) -> bool {
        self.states.nrows() == self.nodes
    }

    /// Observer i's estimates `xhat_i = x - e_i` (n x K); `None` without full records.
    pub fn estimates(&self, observer: usize) -> Option<DMatrix<f64>> {
        let e = self.errors.get(observer)?;
        (self.has_all_states() && e.nrows() == self.nodes).then(|| &self.states - e)
    }

    /// The state at sample k, when every node's state is kept.
    pub fn state(&self, k: usize) -> Option<DVector<f64>> {
        (self.has_all_states() && k < self.samples()).then(|| self.states.column(k).into_owned())
    }
}

/// A sample of a loop without observers, given by the state entries it reads (sorted) and the
/// values of the loop's input functionals ([`ClosedLoop::input_dots`]): what the adaptive
/// integrator interpolates instead of the whole state.
pub(crate) struct Sampled<'a> {
    /// The state entries read, ascending.
    pub entries: &'a [usize],
    /// `x` at those entries.
    pub values: &'a [f64],
    /// The input functionals' values.
    pub dots: &'a [f64],
}

impl Sampled<'_> {
    /// `x_j`; `j` must be one of the entries.
    pub fn x(&self, j: usize) -> f64 {
        self.entries
            .binary_search(&j)
            .map_or(f64::NAN, |k| self.values[k])
    }
}

/// Collects samples of a closed loop's block state.
pub(crate) struct Recorder<'a, M> {
    cl: &'a ClosedLoop<M>,
    full: bool,
    state_nodes: Vec<usize>,
    t: Vec<f64>,
    states: Vec<f64>,
    errors: Vec<Vec<f64>>,
    error_norms: Vec<Vec<f64>>,
    inputs: Vec<f64>,
    y_o: Vec<f64>,
    y_a: Vec<f64>,
}

impl<'a, M: LinearOperator> Recorder<'a, M> {
    /// A recorder of `samples` samples, after checking `record`'s nodes.
    pub(crate) fn new(
        cl: &'a ClosedLoop<M>,
        record: &Record,
        samples: usize,
    ) -> Result<Self, SimError> {
        let n = cl.nodes();
        let p = cl.observers();
        let full = *record == Record::Full;
        let state_nodes = record.state_nodes(n)?;
        Ok(Self {
            cl,
            full,
            t: Vec::with_capacity(samples),
            states: Vec::with_capacity(state_nodes.len() * samples),
            state_nodes,
            errors: vec![Vec::with_capacity(if full { n * samples } else { 0 }); p],
            error_norms: vec![Vec::with_capacity(samples); p],
            inputs: Vec::new(),
            y_o: Vec::new(),
            y_a: Vec::new(),
        })
    }

    /// The loop being recorded.
    pub(crate) fn closed_loop(&self) -> &'a ClosedLoop<M> {
        self.cl
    }

    /// The state entries a [`Sampled`] sample must give: the recorded nodes, the sensors and the
    /// compromised nodes, ascending.
    pub(crate) fn entries(&self) -> Vec<usize> {
        let net = self.cl.network();
        let mut e: Vec<usize> = self
            .state_nodes
            .iter()
            .copied()
            .chain(net.c_o_sparse.columns())
            .chain(net.c_a_sparse.columns())
            .collect();
        e.sort_unstable();
        e.dedup();
        e
    }

    /// A sample from the whole block state `z`.
    pub(crate) fn push(&mut self, t: f64, z: &[f64]) {
        let n = self.cl.nodes();
        self.t.push(t);
        if self.full {
            self.states.extend_from_slice(&z[..n]);
        } else {
            self.states.extend(self.state_nodes.iter().map(|&k| z[k]));
        }
        for i in 0..self.cl.observers() {
            let e = &z[n * (1 + i)..n * (2 + i)];
            self.error_norms[i].push(e.iter().map(|v| v * v).sum::<f64>().sqrt());
            if self.full {
                self.errors[i].extend_from_slice(e);
            }
        }
        self.inputs.extend(self.cl.input(z));
        self.y_o.extend(self.cl.operator_output(z));
        self.y_a.extend(self.cl.adversary_output(z));
    }

    /// A sample of a loop without observers from the entries [`Recorder::entries`] names.
    pub(crate) fn push_sampled(&mut self, t: f64, s: &Sampled<'_>) {
        debug_assert_eq!(self.cl.observers(), 0);
        self.t.push(t);
        self.states.extend(self.state_nodes.iter().map(|&k| s.x(k)));
        let net = self.cl.network();
        self.inputs
            .extend(self.cl.input_sampled(&|j| s.x(j), s.dots));
        self.y_o.extend(net.c_o_sparse.mul_at(&|j| s.x(j)));
        self.y_a.extend(net.c_a_sparse.mul_at(&|j| s.x(j)));
    }

    pub(crate) fn finish(self) -> Trace {
        let k = self.t.len();
        let net = self.cl.network();
        let n = self.cl.nodes();
        let error_rows = if self.full { n } else { 0 };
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
            states: DMatrix::from_vec(self.state_nodes.len(), k, self.states),
            state_nodes: self.state_nodes,
            errors: self
                .errors
                .into_iter()
                .map(|e| DMatrix::from_vec(error_rows, k, e))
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
