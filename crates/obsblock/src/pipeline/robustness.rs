//! `--robustness`: the leak Jacobian of every blocked mode of a designed gain
//! ([`obsblock_assign::Leak`]: `Leak::compute` on the dense engine, `SparseDesign::leak` on the
//! sparse one), as a gain section's `robustness`.

use nalgebra::{DMatrix, DVector};
use obsblock_assign::{CRITICAL_EDGES, DesignError, Leak, Plant};
use obsblock_graph::Network;
use obsblock_linalg::{Backend, C64};
use obsblock_sparse::{CgParams, LowRankGain, SparseDesign, SparseError};

use super::report::{Complex, CriticalEdge, LeakJacobian, RobustnessReport};

/// The section of one gain: `leak(k)` is the leak of the `k`-th of `blocked` (index and
/// eigenvalue, the first first); `compromised` in plant order; the Jacobian itself only when
/// `show`.
fn section<E>(
    network: &Network,
    compromised: &[usize],
    blocked: &[(usize, C64)],
    show: bool,
    leak: impl Fn(usize) -> Result<Leak, E>,
) -> Result<RobustnessReport, E> {
    let mut reports = blocked
        .iter()
        .enumerate()
        .map(|(k, &(index, lambda))| {
            let leak = leak(k)?;
            Ok(mode_report(
                network,
                compromised,
                index,
                lambda,
                &leak,
                show,
            ))
        })
        .collect::<Result<Vec<_>, E>>()?;
    let mut first = reports.remove(0);
    first.also = reports;
    Ok(first)
}

/// The dense engine's section for the state-space gain `gain` (q x n) blocking `blocked`
/// (index, eigenvalue, `vhat`; the first first).
pub(crate) fn dense_section<B: Backend>(
    backend: &B,
    network: &Network,
    plant: &Plant,
    gain: &DMatrix<f64>,
    blocked: &[(usize, C64, &DVector<C64>)],
    show: bool,
) -> Result<RobustnessReport, DesignError> {
    let modes: Vec<(usize, C64)> = blocked.iter().map(|&(i, l, _)| (i, l)).collect();
    section(network, plant.compromised(), &modes, show, |k| {
        let (_, lambda, vhat) = blocked[k];
        Leak::compute(
            backend,
            network,
            plant,
            gain,
            (lambda, vhat),
            CRITICAL_EDGES,
        )
    })
}

/// The sparse engine's section for the gain `gain` of `design`, every blocked mode.
pub(crate) fn sparse_section(
    network: &Network,
    design: &SparseDesign,
    gain: &LowRankGain,
    show: bool,
) -> Result<RobustnessReport, SparseError> {
    let modes: Vec<(usize, C64)> = design.blocked().map(|(i, l, _)| (i, l)).collect();
    let cg = CgParams::default();
    section(network, design.plant.compromised(), &modes, show, |k| {
        design.leak(network, gain, k, CRITICAL_EDGES, &cg)
    })
}

fn mode_report(
    network: &Network,
    compromised: &[usize],
    index: usize,
    lambda: C64,
    leak: &Leak,
    show: bool,
) -> RobustnessReport {
    let edges = network.edges();
    let node = |row: usize| compromised[row] + 1;
    let j = &leak.jacobian;
    let jacobian = show.then(|| match lambda.im == 0.0 {
        true => LeakJacobian::Real(
            j.row_iter()
                .map(|r| r.iter().map(|z| z.re).collect())
                .collect(),
        ),
        false => LeakJacobian::Complex(
            j.row_iter()
                .map(|r| r.iter().map(|&z| Complex::from(z)).collect())
                .collect(),
        ),
    });
    RobustnessReport {
        mode: index + 1,
        lambda: lambda.into(),
        edges: show.then(|| edges.iter().map(|e| [e.from + 1, e.to + 1]).collect()),
        leak_jacobian: jacobian,
        worst_case_leak: leak.worst_case_leak,
        worst_node: node(leak.worst_row),
        solve_residual: leak.solve_residual,
        critical_edges: leak
            .critical_edges
            .iter()
            .map(|c| CriticalEdge {
                edge: c.edge + 1,
                from: edges[c.edge].from + 1,
                to: edges[c.edge].to + 1,
                weight: edges[c.edge].weight,
                node: node(c.row),
                sensitivity: c.sensitivity,
            })
            .collect(),
        also: Vec::new(),
    }
}

impl RobustnessReport {
    /// `max_s w_e |J[s][e]|` for every edge (scenario order), from the reported Jacobian and
    /// the scenario's `weights`; `None` when the Jacobian is not given (above the size limit).
    pub fn edge_sensitivities(&self, weights: &[f64]) -> Option<Vec<f64>> {
        let size = |e: usize| -> f64 {
            match self.leak_jacobian.as_ref() {
                Some(LeakJacobian::Real(rows)) => {
                    rows.iter().map(|r| r[e].abs()).fold(0.0, f64::max)
                }
                Some(LeakJacobian::Complex(rows)) => rows
                    .iter()
                    .map(|r| r[e].0.hypot(r[e].1))
                    .fold(0.0, f64::max),
                None => 0.0,
            }
        };
        self.leak_jacobian.as_ref()?;
        Some(
            weights
                .iter()
                .enumerate()
                .map(|(e, w)| w * size(e))
                .collect(),
        )
    }
}
