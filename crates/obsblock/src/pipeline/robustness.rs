//! `--robustness`: the leak Jacobian of every blocked mode of a designed gain
//! ([`obsblock_assign::Leak`]: `Leak::compute` on the dense engine, `SparseDesign::leak` on the
//! sparse one), as a gain section's `robustness`.

use nalgebra::{DMatrix, DVector};
use obsblock_assign::{CRITICAL_EDGES, Leak, Plant};
use obsblock_graph::Network;
use obsblock_linalg::{Backend, C64};
use obsblock_sparse::{LowRankGain, SparseDesign, SparseParams};

use super::report::{Complex, CriticalEdge, LeakJacobian, RobustnessReport};

/// The section of the `what` gain: `leak(k)` is the leak of the `k`-th of `modes` (index and
/// eigenvalue, the first first); `compromised` in plant order; the Jacobian itself only when
/// `show`. `None` for no modes, or when the first mode's leak fails (a warning says why); a
/// further mode's failure leaves it out of `also`, with a warning.
fn section<E: std::fmt::Display>(
    (network, compromised): (&Network, &[usize]),
    modes: &[(usize, C64)],
    (what, show): (&str, bool),
    leak: impl Fn(usize) -> Result<Leak, E>,
    warnings: &mut Vec<String>,
) -> Option<RobustnessReport> {
    let report = |k: usize| -> Result<RobustnessReport, E> {
        let (index, lambda) = modes[k];
        Ok(mode_report(
            network,
            compromised,
            index,
            lambda,
            &leak(k)?,
            show,
        ))
    };
    if modes.is_empty() {
        return None;
    }
    let mut main = match report(0) {
        Ok(main) => main,
        Err(e) => {
            warnings.push(format!("the robustness of the {what} is not computed: {e}"));
            return None;
        }
    };
    for (k, &(index, _)) in modes.iter().enumerate().skip(1) {
        match report(k) {
            Ok(r) => main.also.push(r),
            Err(e) => warnings.push(format!(
                "the leak of blocked mode {} is not computed (left out of `also`): {e}",
                index + 1
            )),
        }
    }
    Some(main)
}

/// A blocked mode of the dense engine: index, eigenvalue, `vhat`.
pub(crate) type DenseMode<'a> = (usize, C64, &'a DVector<C64>);

/// The dense engine's section for the state-space gain `gain` (q x n) blocking `blocked`
/// (the first first; `None` for none).
pub(crate) fn dense_section<B: Backend>(
    backend: &B,
    (network, plant): (&Network, &Plant),
    gain: &DMatrix<f64>,
    blocked: &[DenseMode<'_>],
    shown: (&str, bool),
    warnings: &mut Vec<String>,
) -> Option<RobustnessReport> {
    let modes: Vec<(usize, C64)> = blocked.iter().map(|&(i, l, _)| (i, l)).collect();
    let leak = |k: usize| {
        let (_, lambda, vhat) = blocked[k];
        Leak::compute(
            backend,
            network,
            plant,
            gain,
            (lambda, vhat),
            CRITICAL_EDGES,
        )
    };
    section(
        (network, plant.compromised()),
        &modes,
        shown,
        leak,
        warnings,
    )
}

/// The sparse engine's section for the gain `gain` of `design`, every blocked mode.
pub(crate) fn sparse_section(
    network: &Network,
    design: &SparseDesign,
    gain: &LowRankGain,
    shown: (&str, bool),
    warnings: &mut Vec<String>,
) -> Option<RobustnessReport> {
    let modes: Vec<(usize, C64)> = design.blocked().map(|(i, l, _)| (i, l)).collect();
    let params = SparseParams::default();
    let leak = |k: usize| design.leak(network, gain, k, CRITICAL_EDGES, &params);
    section(
        (network, design.plant.compromised()),
        &modes,
        shown,
        leak,
        warnings,
    )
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A further mode whose leak fails is left out with a warning; the first mode's failure drops
    /// the section, with a warning.
    #[test]
    fn a_further_modes_failure_is_a_warning() {
        let edges = [
            obsblock_graph::Edge::new(0, 1, 1.0),
            obsblock_graph::Edge::new(1, 2, 1.0),
        ];
        let network = Network::from_edges(3, false, edges).unwrap();
        let v = DVector::from_vec(vec![
            C64::new(1.0, 0.0),
            C64::new(0.0, 0.0),
            C64::new(-1.0, 0.0),
        ]);
        let y = DMatrix::from_element(4, 1, C64::new(0.5, 0.0));
        let ok = || Leak::from_adjoint(&network, &v, &y, 0.0, 3);
        let modes = [(1, C64::new(1.0, 0.0)), (2, C64::new(3.0, 0.0))];
        let mut warnings = Vec::new();
        let leak = |k: usize| if k == 1 { Err("boom") } else { Ok(ok()) };
        let at = (&network, &[2][..]);
        let report = section(at, &modes, ("gain", true), leak, &mut warnings).unwrap();
        assert!(report.also.is_empty());
        assert!(
            warnings.len() == 1 && warnings[0].contains("mode 3") && warnings[0].contains("boom")
        );
        let fails = |_k: usize| -> Result<Leak, &str> { Err("first") };
        let failed = section(at, &modes[..1], ("gain", true), fails, &mut warnings);
        assert!(failed.is_none());
        assert!(warnings[1].contains("robustness of the gain is not computed: first"));
        let none = section(at, &[], ("gain", true), fails, &mut warnings);
        assert!(none.is_none() && warnings.len() == 2);
    }
}
