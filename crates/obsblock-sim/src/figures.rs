//! The figures a user wants to look at: estimation errors per state and per observer (the paper's
//! Figures 2 and 3), node states, the adversary's indistinguishable outputs, eigenvalues in
//! the complex plane before and after closing the loop, and the feasibility map (which modes can
//! be blocked, at what gain).

use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::SimError;
use crate::adversary::AdversaryCheck;
use crate::closed_loop::ClosedLoop;
use crate::operator::LinearOperator;
use crate::plot::{Color, Figure, Marker, Panel, Scale, Series};
use crate::trace::Trace;

const WIDTH: u32 = 1200;
const PANEL_HEIGHT: u32 = 440;

/// One line per row of `m` (a quantity per node over the samples).
fn rows_as_lines(
    t: &[f64],
    m: &nalgebra::DMatrix<f64>,
    label: impl Fn(usize) -> String,
) -> Vec<Series> {
    (0..m.nrows())
        .map(|r| {
            Series::line(
                label(r),
                t.iter().copied().zip(m.row(r).iter().copied()).collect(),
                Color::palette(r),
            )
        })
        .collect()
}

/// The name of observer i of a trace: `observer at node r` for a distributed loop.
fn observer_name(trace: &Trace, i: usize) -> String {
    match (trace.kind, trace.labels.inputs.get(i).copied().flatten()) {
        ("distributed", Some(node)) => format!("observer at node {node}"),
        ("distributed", None) => format!("observer {}", i + 1),
        _ => "observer".to_string(),
    }
}

/// Estimation errors `e_k(t) = x_k - xhat_k` per state, one panel per observer (Figure 2 for one
/// observer, Figure 3 for the distributed loop). Needs a trace with full records.
pub fn estimation_error_figure(trace: &Trace) -> Result<Figure, SimError> {
    if trace.observers() == 0 {
        return Err(SimError::WrongLoop {
            what: "an estimation-error figure",
            found: trace.kind,
        });
    }
    if trace.errors.iter().any(|e| e.nrows() != trace.nodes) {
        return Err(SimError::InvalidOption {
            what: "trace",
            reason: "record the full trace (Record::Full) to plot errors per state".into(),
        });
    }
    let mut fig = Figure::new(
        format!(
            "Estimation errors e(t) = x(t) - xhat(t), {} loop",
            trace.kind
        ),
        WIDTH,
        PANEL_HEIGHT,
    );
    for (i, e) in trace.errors.iter().enumerate() {
        fig.panels.push(Panel {
            title: format!(
                "Estimation error of the {} for each state",
                observer_name(trace, i)
            ),
            x_label: "time t".into(),
            y_label: "e_k(t)".into(),
            series: rows_as_lines(&trace.t, e, |k| format!("e{}", k + 1)),
            ..Panel::default()
        });
    }
    Ok(fig)
}

/// The norms `||e_i(t)||` of every observer on a log scale (works with any record).
pub fn error_norm_figure(trace: &Trace) -> Result<Figure, SimError> {
    if trace.observers() == 0 {
        return Err(SimError::WrongLoop {
            what: "an estimation-error figure",
            found: trace.kind,
        });
    }
    let mut fig = Figure::new(
        format!("Estimation error norms, {} loop", trace.kind),
        WIDTH,
        PANEL_HEIGHT,
    );
    let series = trace
        .error_norms
        .iter()
        .enumerate()
        .map(|(i, e)| {
            Series::line(
                observer_name(trace, i),
                trace.t.iter().copied().zip(e.iter().copied()).collect(),
                Color::palette(i),
            )
        })
        .collect();
    fig.panels.push(Panel {
        title: "||e(t)||_2 per observer".into(),
        x_label: "time t".into(),
        y_label: "||e(t)||".into(),
        y_scale: Scale::Log10,
        series,
        ..Panel::default()
    });
    Ok(fig)
}

/// Node states `x_k(t)` (of every node, or of the nodes the trace recorded) and inputs `u(t)`.
pub fn state_figure(trace: &Trace) -> Result<Figure, SimError> {
    if trace.state_nodes.is_empty() {
        return Err(SimError::InvalidOption {
            what: "trace",
            reason: "record states (Record::Full or Record::Nodes) to plot them".into(),
        });
    }
    let mut fig = Figure::new(
        format!("Node states and inputs, {} loop", trace.kind),
        WIDTH,
        PANEL_HEIGHT,
    );
    fig.panels.push(Panel {
        title: if trace.has_all_states() {
            "States x_k(t)".into()
        } else {
            format!(
                "States x_k(t) of {} of the {} nodes",
                trace.state_nodes.len(),
                trace.nodes
            )
        },
        x_label: "time t".into(),
        y_label: "x_k(t)".into(),
        series: rows_as_lines(&trace.t, &trace.states, |r| {
            format!("x{}", trace.state_nodes[r] + 1)
        }),
        ..Panel::default()
    });
    if trace.inputs.nrows() > 0 && trace.kind != "open" {
        let label = |r: usize| match trace.labels.inputs.get(r).copied().flatten() {
            Some(node) => format!("u{} (node {node})", r + 1),
            None => format!("u{}", r + 1),
        };
        fig.panels.push(Panel {
            title: "Inputs u_i(t)".into(),
            x_label: "time t".into(),
            y_label: "u_i(t)".into(),
            series: rows_as_lines(&trace.t, &trace.inputs, label),
            ..Panel::default()
        });
    }
    Ok(fig)
}

/// Two runs of the adversary's outputs: run 1 solid, run 2 dashed, one colour per compromised node.
fn two_runs(runs: &[Trace; 2]) -> Vec<Series> {
    let mut out = Vec::new();
    for r in 0..runs[0].adversary_outputs.nrows() {
        let node = runs[0]
            .labels
            .compromised
            .get(r)
            .copied()
            .flatten()
            .map_or(format!("yA{}", r + 1), |n| format!("node {n}"));
        for (k, run) in runs.iter().enumerate() {
            let pts = run
                .t
                .iter()
                .copied()
                .zip(run.adversary_outputs.row(r).iter().copied())
                .collect();
            let s = Series::line(format!("{node}, run {}", k + 1), pts, Color::palette(r));
            out.push(if k == 1 { s.dashed() } else { s });
        }
    }
    out
}

/// The adversary's view: closed-loop outputs of the two runs (indistinguishable), open-loop
/// outputs (distinguishable), and the gap between the runs on a log scale.
pub fn adversary_figure(check: &AdversaryCheck) -> Figure {
    let mut fig = Figure::new(
        format!(
            "The adversary's view: two initial states differing by {} vhat",
            obsblock_linalg::format::real(check.shift)
        ),
        WIDTH,
        PANEL_HEIGHT,
    );
    fig.panels.push(Panel {
        title: format!(
            "Closed loop: y_A of the two runs coincide (relative gap {:.1e})",
            check.adversary_difference
        ),
        x_label: "time t".into(),
        y_label: "y_A(t)".into(),
        series: two_runs(&check.closed),
        ..Panel::default()
    });
    fig.panels.push(Panel {
        title: format!(
            "Open loop: y_A tells the runs apart (relative gap {:.2})",
            check.open_loop_difference
        ),
        x_label: "time t".into(),
        y_label: "y_A(t)".into(),
        series: two_runs(&check.open),
        ..Panel::default()
    });
    let t = &check.closed[0].t;
    let gap = |g: &[f64]| t.iter().copied().zip(g.iter().copied()).collect::<Vec<_>>();
    fig.panels.push(Panel {
        title: "max over compromised nodes of |y_A, run 1 - y_A, run 2|".into(),
        x_label: "time t".into(),
        y_label: "gap".into(),
        y_scale: Scale::Log10,
        series: vec![
            Series::line("closed loop", gap(&check.adversary_gap), Color::palette(0)),
            Series::line("open loop", gap(&check.open_loop_gap), Color::palette(3)),
        ],
        ..Panel::default()
    });
    fig
}

/// Eigenvalues of the open loop `-L` (circles) and the closed loop (crosses) in the complex plane,
/// with the blocked mode marked.
pub fn eigenvalue_figure(open: &[C64], closed: &[C64], blocked: Option<C64>) -> Figure {
    let pts = |v: &[C64]| v.iter().map(|z| (z.re, z.im)).collect::<Vec<_>>();
    let mut series = vec![
        Series::markers(
            "open loop, eig(-L)",
            pts(open),
            Color::palette(0),
            Marker::Circle,
        ),
        Series::markers("closed loop", pts(closed), Color::palette(3), Marker::Cross),
    ];
    if let Some(z) = blocked {
        series.push(Series::markers(
            format!("blocked mode {:.4}", z.re),
            vec![(z.re, z.im)],
            Color::BLACK,
            Marker::Dot,
        ));
    }
    let mut fig = Figure::new(
        "Eigenvalues before and after closing the loop",
        WIDTH,
        PANEL_HEIGHT + 80,
    );
    fig.panels.push(Panel {
        title: "Complex plane".into(),
        x_label: "Re".into(),
        y_label: "Im".into(),
        series,
        zero_lines: true,
        ..Panel::default()
    });
    fig
}

/// Eigenvalues of `-L` and of the loop's plant block `-(L + B F)`, for [`eigenvalue_figure`].
pub fn loop_eigenvalues<B: Backend, M: LinearOperator>(
    backend: &B,
    cl: &ClosedLoop<M>,
) -> Result<(Vec<C64>, Vec<C64>), SimError> {
    let open = backend.eigen(&(-cl.network().laplacian().to_dense()), EigenVectors::None)?;
    let closed = backend.eigen(&cl.plant_matrix(), EigenVectors::None)?;
    Ok((
        open.values.iter().copied().collect(),
        closed.values.iter().copied().collect(),
    ))
}

/// One mode of the feasibility map, as [`feasibility_figure`] draws it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeFeasibilityPoint {
    /// 1-based mode index.
    pub index: usize,
    /// `||C_A v|| / ||v||` today.
    pub visibility: f64,
    /// `||F2||_F` of blocking it alone at the compromised nodes, if possible.
    pub at_compromised: Option<f64>,
    /// The same at a minimum vertex cutset, if possible.
    pub at_cutset: Option<f64>,
}

/// The feasibility map over the mode index: the gain of blocking each mode alone (log scale;
/// circles at the compromised nodes, crosses at a cutset), and how visible each mode is today,
/// blockable modes as dots and the others as crosses.
pub fn feasibility_figure(modes: &[ModeFeasibilityPoint]) -> Figure {
    let x = |m: &ModeFeasibilityPoint| m.index as f64;
    let gains = |f: fn(&ModeFeasibilityPoint) -> Option<f64>| {
        modes
            .iter()
            .filter_map(|m| f(m).map(|g| (x(m), g)))
            .collect::<Vec<_>>()
    };
    let blockable = |m: &&ModeFeasibilityPoint| m.at_compromised.or(m.at_cutset).is_some();
    let visible = |keep: bool| {
        modes
            .iter()
            .filter(|m| blockable(m) == keep)
            .map(|m| (x(m), m.visibility))
            .collect::<Vec<_>>()
    };
    let mut fig = Figure::new("Which modes can be blocked", WIDTH, PANEL_HEIGHT);
    fig.panels.push(Panel {
        title: "Gain of blocking each mode alone".into(),
        x_label: "mode index (ascending eigenvalue of L)".into(),
        y_label: "||F2||_F".into(),
        y_scale: Scale::Log10,
        series: vec![
            Series::markers(
                "at the compromised nodes",
                gains(|m| m.at_compromised),
                Color::palette(0),
                Marker::Circle,
            ),
            Series::markers(
                "at a minimum cutset",
                gains(|m| m.at_cutset),
                Color::palette(3),
                Marker::Cross,
            ),
        ],
        ..Panel::default()
    });
    fig.panels.push(Panel {
        title: "How much of each mode the adversary sees today".into(),
        x_label: "mode index (ascending eigenvalue of L)".into(),
        y_label: "||C_A v|| / ||v||".into(),
        series: vec![
            Series::markers("blockable", visible(true), Color::palette(2), Marker::Dot),
            Series::markers("not blockable", visible(false), Color::BLACK, Marker::Cross),
        ],
        ..Panel::default()
    });
    fig
}

/// The leak of a design under edge-weight error, as [`robustness_figure`] draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct LeakFigureData {
    /// Per edge (1-based position, scenario order): `max_s w_e |J[s][e]|`.
    pub edge_sensitivity: Vec<(usize, f64)>,
    /// The Monte Carlo's observed leak, one per sample.
    pub observed: Vec<f64>,
    /// `relative_error * worst_case_leak`.
    pub first_order_bound: f64,
    /// The relative weight error of the samples.
    pub relative_error: f64,
    /// The worst sample's simulated `|y_A(t)|_inf` from a unit difference along `vhat`, with
    /// the controller and without it (`(t, value)` pairs; empty: no third panel).
    pub worst_view: [Vec<(f64, f64)>; 2],
}

/// Three panels: the first-order leak each edge's weight error causes (`w_e |J|` at its worst
/// compromised node, over the edge's position in the scenario), the Monte Carlo's observed
/// leaks, sorted, under the first-order bound (dashed), and the worst sample's simulated
/// adversary view with and without the controller (log scale).
pub fn robustness_figure(data: &LeakFigureData) -> Figure {
    let mut fig = Figure::new(
        "How fast the blocking leaks under edge-weight error",
        WIDTH,
        PANEL_HEIGHT,
    );
    let per_edge = data
        .edge_sensitivity
        .iter()
        .map(|&(e, s)| (e as f64, s))
        .collect();
    fig.panels.push(Panel {
        title: "First-order leak per unit relative error of each edge's weight".into(),
        x_label: "edge (position in the scenario)".into(),
        y_label: "w_e |J[s][e]| (worst s)".into(),
        series: vec![Series::markers(
            "edge",
            per_edge,
            Color::palette(0),
            Marker::Dot,
        )],
        ..Panel::default()
    });
    let mut sorted = data.observed.clone();
    sorted.sort_by(f64::total_cmp);
    let k = sorted.len().max(1) as f64;
    let observed = sorted
        .iter()
        .enumerate()
        .map(|(i, &x)| ((i + 1) as f64 / k, x))
        .collect();
    let bound = vec![(0.0, data.first_order_bound), (1.0, data.first_order_bound)];
    fig.panels.push(Panel {
        title: format!(
            "Monte Carlo: every weight within {:.1e} relative ({} samples)",
            data.relative_error,
            data.observed.len()
        ),
        x_label: "fraction of samples (sorted by leak)".into(),
        y_label: "max_s |(C_A v)_s| / ||v||".into(),
        series: vec![
            Series::markers("observed", observed, Color::palette(2), Marker::Dot),
            Series::line("first-order bound", bound, Color::palette(3)).dashed(),
        ],
        ..Panel::default()
    });
    let [closed, open] = data.worst_view.clone();
    if closed.is_empty() {
        return fig;
    }
    fig.panels.push(Panel {
        title: "The worst sample: what the compromised nodes see of a unit difference along vhat"
            .into(),
        x_label: "time t".into(),
        y_label: "|y_A(t)|_inf".into(),
        y_scale: Scale::Log10,
        series: vec![
            Series::line("with the controller", closed, Color::palette(0)),
            Series::line("without it", open, Color::palette(3)),
        ],
        ..Panel::default()
    });
    fig
}
