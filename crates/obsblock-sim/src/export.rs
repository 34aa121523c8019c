//! Traces as CSV (one row per sample, labelled columns) and JSON.
//!
//! CSV columns, all indices 1-based: `t`, `x1..xn` (node states; `x{k}` of the recorded nodes
//! with [`crate::Record::Nodes`], none with [`crate::Record::Outputs`]), for each observer i
//! `xhat{i}_1..xhat{i}_n` (estimates) and `e{i}_1..e{i}_n` (estimation errors; full records
//! only), `u1..uq` (inputs in actuator order), `yO1..yOh` (operator's outputs in sensor order),
//! `yA1..yAm` (adversary's outputs in compromised-node order), `enorm{i}` (`||e_i||_2`). Which
//! node each input or output belongs to is in the JSON's `labels`.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::DMatrix;
use serde_json::{Value, json};

use crate::SimError;
use crate::trace::Trace;

/// The columns of a matrix (one per sample) as lists.
fn columns(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.column_iter()
        .map(|c| c.iter().copied().collect())
        .collect()
}

/// Write `contents` to `path`, with a typed error.
pub(crate) fn write_file(path: &Path, contents: &[u8]) -> Result<(), SimError> {
    std::fs::write(path, contents).map_err(|e| SimError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

impl Trace {
    /// The CSV header (see the module docs).
    pub fn csv_header(&self) -> Vec<String> {
        let full = self.estimates(0).is_some();
        let mut h = vec!["t".to_string()];
        h.extend(self.state_nodes.iter().map(|k| format!("x{}", k + 1)));
        if full {
            for i in 1..=self.observers() {
                h.extend((1..=self.nodes).map(|k| format!("xhat{i}_{k}")));
                h.extend((1..=self.nodes).map(|k| format!("e{i}_{k}")));
            }
        }
        h.extend((1..=self.inputs.nrows()).map(|k| format!("u{k}")));
        h.extend((1..=self.operator_outputs.nrows()).map(|k| format!("yO{k}")));
        h.extend((1..=self.adversary_outputs.nrows()).map(|k| format!("yA{k}")));
        h.extend((1..=self.observers()).map(|i| format!("enorm{i}")));
        h
    }

    /// The trace as CSV text, one row per sample.
    pub fn to_csv(&self) -> String {
        let mut out = self.csv_header().join(",");
        out.push('\n');
        let estimates: Vec<DMatrix<f64>> = (0..self.observers())
            .filter_map(|i| self.estimates(i))
            .collect();
        for k in 0..self.samples() {
            let mut row = vec![self.t[k]];
            row.extend(self.states.column(k).iter());
            for (e, xhat) in self.errors.iter().zip(&estimates) {
                row.extend(xhat.column(k).iter());
                row.extend(e.column(k).iter());
            }
            row.extend(self.inputs.column(k).iter());
            row.extend(self.operator_outputs.column(k).iter());
            row.extend(self.adversary_outputs.column(k).iter());
            row.extend(self.error_norms.iter().map(|e| e[k]));
            for (j, v) in row.iter().enumerate() {
                if j > 0 {
                    out.push(',');
                }
                let _ = write!(out, "{v}");
            }
            out.push('\n');
        }
        out
    }

    /// The trace as JSON: `t`, `x` (one list per sample, of the nodes `state_nodes` names),
    /// `observers` (each with `estimate`, `error`, `error_norm`), `u`, `y_O`, `y_A` and node
    /// `labels`.
    pub fn to_json(&self) -> Value {
        let observers: Vec<Value> = (0..self.observers())
            .map(|i| {
                let mut o = json!({ "observer": i + 1, "error_norm": self.error_norms[i] });
                if let Some(xhat) = self.estimates(i) {
                    o["error"] = json!(columns(&self.errors[i]));
                    o["estimate"] = json!(columns(&xhat));
                }
                o
            })
            .collect();
        let mut v = json!({
            "loop": self.kind,
            "nodes": self.nodes,
            "t": self.t,
            "observers": observers,
            "u": columns(&self.inputs),
            "y_O": columns(&self.operator_outputs),
            "y_A": columns(&self.adversary_outputs),
            "labels": self.labels,
        });
        if !self.state_nodes.is_empty() {
            v["x"] = json!(columns(&self.states));
            v["state_nodes"] = json!(self.state_nodes.iter().map(|k| k + 1).collect::<Vec<_>>());
        }
        v
    }

    /// Write the CSV to `path`.
    pub fn write_csv(&self, path: &Path) -> Result<(), SimError> {
        write_file(path, self.to_csv().as_bytes())
    }

    /// Write the JSON to `path`.
    pub fn write_json(&self, path: &Path) -> Result<(), SimError> {
        let text = serde_json::to_string(&self.to_json()).map_err(|e| SimError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        write_file(path, text.as_bytes())
    }
}
