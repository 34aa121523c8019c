//! Distributed observers (Theorem 3 of the paper): every actuation node `i` measures its local
//! sensors `C_Oi` (by default itself and its in-neighbours), runs its own Luenberger observer
//! with gain `K_i`, and applies the local law `u_i = -f_i^T xhat_i`, `f_i^T` = row `i` of `F2`
//! (the paper's Section III-C drops the minus sign; the printed gains follow `u = -F2 xhat`).
//!
//! Each `(C_Oi, -L)` must be observable; failures name the node and the mode. When only the union
//! of the local sensors observes the network, the error says so and points to the consensus
//! variant ([`crate::distributed_consensus_observers`]).
//!
//! Gain sizes matter: the paper's case (poles `{-1, ..., -11}`, two sensors per node) needs
//! `||K_i||` around `1e6` (KNV0; SciPy's Tits–Yang returns about `7.6e7` for node 1). Every
//! local design is reported with its norm, and [`crate::PlaceWarning::LargeGain`] flags norms above
//! `PlaceParams::gain_ratio * max(norm(L), max |pole|)` (default ratio `1e3`).

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::{Backend, C64};

use crate::pbh::{PbhReport, observability_margins_with};
use crate::separation::{SeparationReport, augmented_check};
use crate::{LocalFailure, ObserverDesign, ObserverError, PlaceError, PlaceParams, observer_gain};

/// One actuation node's observer and feedback law.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalObserver {
    /// The actuation node, 0-based.
    pub node: usize,
    /// Its sensors, 0-based, ascending.
    pub sensors: Vec<usize>,
    /// `C_Oi` (one row `e_s^T` per sensor).
    pub c_o: DMatrix<f64>,
    /// PBH observability margins of `(C_Oi, -L)`.
    pub observability: PbhReport,
    /// The observer gain `K_i` and its checks.
    pub design: ObserverDesign,
    /// `f_i` (row of `F2`): the node applies `u_i = -f_i^T xhat_i`.
    pub feedback: DVector<f64>,
}

/// A distributed observer-based design.
#[derive(Debug, Clone, PartialEq)]
pub struct DistributedDesign {
    /// One observer per actuation node, in actuator order.
    pub observers: Vec<LocalObserver>,
    /// Spectrum check of the augmented `[x; e_1; ...; e_q]` dynamics; `None` when that system
    /// has more than [`SEPARATION_CHECK_LIMIT`] states (its dense eigendecomposition would cost
    /// `O((n (q + 1))^3)`: hours for 98 observers of 100 nodes).
    pub separation: Option<SeparationReport>,
    /// Largest `||K_i||`.
    pub max_gain_norm: f64,
}

/// Largest augmented system `[x; e_1; ...; e_q]` (`n (q + 1)` states) whose spectrum the
/// separation check computes; a dense general eigendecomposition of this order takes seconds.
pub const SEPARATION_CHECK_LIMIT: usize = 1500;

/// The default local sensors of node `i` (0-based): itself and its in-neighbours, the nodes `k`
/// with `L[i][k] != 0` (an edge `k -> i`), ascending.
pub fn local_sensors(l: &DMatrix<f64>, node: usize) -> Vec<usize> {
    (0..l.ncols())
        .filter(|&k| k == node || l[(node, k)] != 0.0)
        .collect()
}

/// The output matrix with one row `e_s^T` per sensor.
pub fn output_matrix(n: usize, sensors: &[usize]) -> DMatrix<f64> {
    let mut c = DMatrix::zeros(sensors.len(), n);
    for (row, &s) in sensors.iter().enumerate() {
        c[(row, s)] = 1.0;
    }
    c
}

/// Theorem 3: local observers for the actuation nodes `actuators` (0-based, the columns of `B`
/// in order), with the state-feedback gain `f2` (q x n) and optional local sensor sets
/// (`None`: [`local_sensors`]) and poles (`None`: the default rule of [`crate::observer_gain`]).
pub fn distributed_observers<B: Backend>(
    backend: &B,
    l: &DMatrix<f64>,
    actuators: &[usize],
    f2: &DMatrix<f64>,
    sensors: Option<&[Vec<usize>]>,
    poles: Option<&[C64]>,
    params: &PlaceParams,
) -> Result<DistributedDesign, ObserverError> {
    let n = l.nrows();
    let sets = local_sets(l, actuators, f2, sensors)?;
    let a = -l;
    let mut reports = Vec::with_capacity(sets.len());
    let mut failures = Vec::new();
    for (&node, set) in actuators.iter().zip(&sets) {
        let c = output_matrix(n, set);
        let report = observability_margins_with(backend, &a, &c, params.pbh_threshold)?;
        if !report.passed {
            failures.push(LocalFailure {
                node,
                sensors: set.clone(),
                mode: report.worst.mode,
                margin: report.worst.margin,
            });
        }
        reports.push((c, report));
    }
    if !failures.is_empty() {
        let mut all: Vec<usize> = sets.iter().flatten().copied().collect();
        all.sort_unstable();
        all.dedup();
        let union =
            observability_margins_with(backend, &a, &output_matrix(n, &all), params.pbh_threshold)?;
        return Err(ObserverError::LocalUnobservable {
            failures,
            union_observable: union.passed,
        });
    }
    let mut observers = Vec::with_capacity(sets.len());
    for (r, ((&node, set), (c, report))) in actuators.iter().zip(&sets).zip(reports).enumerate() {
        let design = observer_gain(backend, l, &c, poles, params)?;
        observers.push(LocalObserver {
            node,
            sensors: set.clone(),
            c_o: c,
            observability: report,
            design,
            feedback: f2.row(r).transpose(),
        });
    }
    let b = output_matrix(n, actuators).transpose();
    let pairs: Vec<(&DMatrix<f64>, &DMatrix<f64>)> =
        observers.iter().map(|o| (&o.design.k, &o.c_o)).collect();
    let uses: Vec<usize> = (0..actuators.len()).collect();
    let separation = if n * (actuators.len() + 1) <= SEPARATION_CHECK_LIMIT {
        Some(augmented_check(backend, l, &b, f2, &pairs, &uses)?)
    } else {
        None
    };
    let max_gain_norm = observers
        .iter()
        .map(|o| o.design.gain_norm)
        .fold(0.0, f64::max);
    Ok(DistributedDesign {
        observers,
        separation,
        max_gain_norm,
    })
}

/// Validate the actuators, `F2` and the sensor sets; fill in default sets.
pub(crate) fn local_sets(
    l: &DMatrix<f64>,
    actuators: &[usize],
    f2: &DMatrix<f64>,
    sensors: Option<&[Vec<usize>]>,
) -> Result<Vec<Vec<usize>>, ObserverError> {
    let n = l.nrows();
    let bad = |what: String| ObserverError::Place(PlaceError::DimensionMismatch { what });
    if l.ncols() != n || n == 0 {
        return Err(bad(format!(
            "L is {} x {}; it must be square and non-empty",
            l.nrows(),
            l.ncols()
        )));
    }
    crate::util::check_finite("L", l)?;
    crate::util::check_finite("F2", f2)?;
    if actuators.is_empty() {
        return Err(bad("no actuation nodes given".into()));
    }
    if let Some(&r) = actuators.iter().find(|&&r| r >= n) {
        return Err(bad(format!(
            "actuation node {} does not exist (the network has {n} nodes)",
            r + 1
        )));
    }
    if f2.nrows() != actuators.len() || f2.ncols() != n {
        return Err(bad(format!(
            "F2 is {} x {}; it needs one row per actuation node ({}) and {n} columns",
            f2.nrows(),
            f2.ncols(),
            actuators.len()
        )));
    }
    let sets: Vec<Vec<usize>> = match sensors {
        None => actuators.iter().map(|&r| local_sensors(l, r)).collect(),
        Some(s) => {
            if s.len() != actuators.len() {
                return Err(bad(format!(
                    "{} local sensor sets for {} actuation nodes",
                    s.len(),
                    actuators.len()
                )));
            }
            let mut out = Vec::with_capacity(s.len());
            for (set, &r) in s.iter().zip(actuators) {
                if set.is_empty() {
                    return Err(bad(format!(
                        "actuation node {} has no local sensors",
                        r + 1
                    )));
                }
                if let Some(&z) = set.iter().find(|&&z| z >= n) {
                    return Err(bad(format!(
                        "sensor node {} of actuation node {} does not exist",
                        z + 1,
                        r + 1
                    )));
                }
                let mut v = set.clone();
                v.sort_unstable();
                v.dedup();
                out.push(v);
            }
            out
        }
    };
    Ok(sets)
}
