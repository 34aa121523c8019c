//! How fast privacy leaks with model error: the designed controller fixed, the edge weights of
//! the true network off by a little, the closed-loop eigenvector of the blocked mode no longer
//! vanishes at the compromised nodes.
//!
//! With `A = L + B F` (state feedback `F = F2`, output feedback `F = F1 C_O`), the blocked pair
//! `A v = lambda v` (`v = vhat / ||vhat||`) and the bordered matrix
//! `M = [A - lambda I, -v; v^H, 0]` (nonsingular for a simple `lambda`), a weight change `dA`
//! moves the pair by `M [dv; d lambda] = [-dA v; 0]` (the border fixes `v^H dv = 0`; since
//! `C_A v = 0`, `C_A dv` does not depend on that choice). One adjoint solve
//! `M^T [y_s; eta_s] = [e_s; 0]` per compromised node `s` gives `(C_A dv)_s = -y_s^T dA v`, and an
//! edge touches at most two rows of `L`:
//!
//! * undirected `{i, k}`: `dL / dw = (e_i - e_k)(e_i - e_k)^T`, so `J[s][e] = -(y_i - y_k)(v_i - v_k)`;
//! * directed `i -> k`: `dL / dw = e_k (e_k - e_i)^T`, so `J[s][e] = -y_k (v_k - v_i)`.
//!
//! `m` solves and `O(edges)` after one factorization. `worst_case_leak = max_s sum_e w_e |J[s][e]|`
//! bounds the first-order leak: weights off by at most `eps w_e` move `max_s |(C_A v)_s|` by at most
//! `eps * worst_case_leak + O(eps^2)`.

use nalgebra::{DMatrix, DVector};
use obsblock_graph::Network;
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::{DesignError, Plant};

/// How many of the most sensitive edges a [`Leak`] lists by default.
pub const CRITICAL_EDGES: usize = 10;

/// An edge whose sensitivity is below this fraction of the worst-case leak is not listed as
/// critical: at the rounding level of the adjoint solves (edges among nodes where `vhat`
/// vanishes have zero sensitivity exactly).
pub const NEGLIGIBLE_SENSITIVITY: f64 = 1e-10;

/// One edge's weighted sensitivity: `w_e |J[s][e]|` at its worst compromised node.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeSensitivity {
    /// The edge (0-based, in the network's order).
    pub edge: usize,
    /// The row (position among the compromised nodes) where it is largest.
    pub row: usize,
    /// `w_e |J[row][e]|`: the leak at that node per unit relative error of this weight alone.
    pub sensitivity: f64,
}

/// The first-order leak of one blocked mode under edge-weight error.
#[derive(Debug, Clone)]
pub struct Leak {
    /// `J[s][e] = d (C_A v)_s / d w_e`: one row per compromised node (plant order), one column
    /// per edge (network order), `v` of unit norm.
    pub jacobian: DMatrix<C64>,
    /// `max_s sum_e w_e |J[s][e]|`.
    pub worst_case_leak: f64,
    /// The row attaining it.
    pub worst_row: usize,
    /// The most sensitive edges, largest first (at most [`CRITICAL_EDGES`] unless asked
    /// otherwise; none below [`NEGLIGIBLE_SENSITIVITY`] of the worst case).
    pub critical_edges: Vec<EdgeSensitivity>,
    /// Normwise backward error of the adjoint solves, `||M^T Y - R|| / (||M|| ||Y|| + ||R||)`:
    /// the solves' certificate, at most [`crate::certificate_tolerance`] or the computation
    /// fails. It certifies the solves, not the Jacobian's accuracy, which also degrades with the
    /// condition of `M` (large when `lambda_p` is nearly a multiple eigenvalue of the closed loop).
    pub solve_residual: f64,
}

impl Leak {
    /// The leak Jacobian of the blocked pair `(lambda, vhat)` of `A = L + B gain` (`gain` q x n,
    /// in actuator order) on `network`, the network whose Laplacian is the plant's, keeping the
    /// `critical` most sensitive edges.
    ///
    /// # Errors
    /// [`DesignError::InvalidPlant`] when the network, gain or `vhat` do not fit the plant;
    /// a linear-algebra error when `lambda` is not a simple eigenvalue of `A` (the bordered
    /// matrix is singular).
    pub fn compute<B: Backend>(
        backend: &B,
        network: &Network,
        plant: &Plant,
        gain: &DMatrix<f64>,
        (lambda, vhat): (C64, &DVector<C64>),
        critical: usize,
    ) -> Result<Self, DesignError> {
        fits(network, plant, gain, vhat)?;
        let n = plant.node_count();
        let v = vhat.unscale(vhat.norm());
        let a = plant.closed_loop(gain);
        let mut m = DMatrix::<C64>::zeros(n + 1, n + 1);
        for c in 0..n {
            for r in 0..n {
                m[(r, c)] = C64::new(a[(r, c)], 0.0);
            }
            m[(c, c)] -= lambda;
            m[(c, n)] = -v[c];
            m[(n, c)] = v[c].conj();
        }
        let rows = plant.compromised();
        let mut rhs = DMatrix::<C64>::zeros(n + 1, rows.len());
        for (j, &s) in rows.iter().enumerate() {
            rhs[(s, j)] = C64::new(1.0, 0.0);
        }
        let y = backend.lu_complex(&m)?.solve_transpose(&rhs)?;
        // The adjoint solves' normwise backward error, judged by the one certificate threshold.
        let solve_residual =
            (m.transpose() * &y - &rhs).norm() / (m.norm() * y.norm() + rhs.norm());
        let tolerance = crate::certificate_tolerance(n, plant.scale(), gain.norm());
        if solve_residual.is_nan() || solve_residual > tolerance {
            return Err(DesignError::InvalidPlant {
                reason: format!(
                    "the leak Jacobian failed its own certificate: the adjoint solves' backward error is {solve_residual:.3e}, \
                     above the tolerance {tolerance:.3e}"
                ),
            });
        }
        Ok(Self::from_adjoint(
            network,
            &v,
            &y,
            solve_residual,
            critical,
        ))
    }

    /// The leak from the adjoint solutions, whichever engine solved them: column `j` of `y`
    /// (its first `n` rows) solves `(A^T - lambda I) y + conj(v) eta = e_s`, `v^T y = 0` for the
    /// `j`-th compromised node `s`, `v` of unit norm; `O(m edges)`, with the worst case and the
    /// `critical` most sensitive edges. `solve_residual` is the solves' backward error.
    pub fn from_adjoint(
        network: &Network,
        v: &DVector<C64>,
        y: &DMatrix<C64>,
        solve_residual: f64,
        critical: usize,
    ) -> Self {
        let edges = network.edges();
        let directed = network.is_directed();
        let jacobian = DMatrix::from_fn(y.ncols(), edges.len(), |j, e| {
            let (i, k) = (edges[e].from, edges[e].to);
            let dv = v[k] - v[i];
            if directed {
                -y[(k, j)] * dv
            } else {
                -(y[(k, j)] - y[(i, j)]) * dv
            }
        });
        let weights = network.weights();
        let row_sum = |j: usize| -> f64 {
            (0..weights.len())
                .map(|e| weights[e] * jacobian[(j, e)].norm())
                .sum()
        };
        let (worst_row, worst_case_leak) = argmax((0..jacobian.nrows()).map(row_sum));
        let mut sensitivities: Vec<EdgeSensitivity> = (0..weights.len())
            .map(|e| {
                let (row, sensitivity) =
                    argmax((0..jacobian.nrows()).map(|j| weights[e] * jacobian[(j, e)].norm()));
                EdgeSensitivity {
                    edge: e,
                    row,
                    sensitivity,
                }
            })
            .collect();
        sensitivities.retain(|s| s.sensitivity > NEGLIGIBLE_SENSITIVITY * worst_case_leak);
        sensitivities.sort_by(|a, b| b.sensitivity.total_cmp(&a.sensitivity));
        sensitivities.truncate(critical);
        Self {
            jacobian,
            worst_case_leak,
            worst_row,
            critical_edges: sensitivities,
            solve_residual,
        }
    }
}

/// The position and value of the largest of `values` (the first on ties; `(0, 0)` when empty).
fn argmax(values: impl Iterator<Item = f64>) -> (usize, f64) {
    values.enumerate().fold(
        (0, 0.0),
        |best, (i, x)| if x > best.1 { (i, x) } else { best },
    )
}

/// The eigenvector `v'` of the closed loop `L' + B gain` of the network with `weights` in place
/// of its own, for the eigenvalue nearest `lambda`, scaled so that `v^H v' = 1` (`v = vhat /
/// ||vhat||`, the border of [`Leak`]): to first order `C_A v' = J dw`. From a full
/// eigendecomposition (`O(n^3)`), the independent check of the Jacobian and the Monte Carlo leak.
///
/// # Errors
/// [`DesignError::InvalidPlant`] for weights that do not fit the network or are not finite and
/// positive; a linear-algebra error from the eigendecomposition.
pub fn perturbed_eigenvector<B: Backend>(
    backend: &B,
    network: &Network,
    plant: &Plant,
    gain: &DMatrix<f64>,
    (lambda, vhat): (C64, &DVector<C64>),
    weights: &[f64],
) -> Result<DVector<C64>, DesignError> {
    fits(network, plant, gain, vhat)?;
    let invalid = |reason: String| DesignError::InvalidPlant { reason };
    if weights.len() != network.edge_count() {
        return Err(invalid(format!(
            "{} perturbed weights for {} edges",
            weights.len(),
            network.edge_count()
        )));
    }
    let perturbed = network
        .with_weights(weights)
        .map_err(|e| invalid(e.to_string()))?;
    let plant = Plant::new(
        perturbed.laplacian(),
        plant.actuators().to_vec(),
        plant.sensors().to_vec(),
        plant.compromised().to_vec(),
    )?;
    let eigen = backend.eigen(&plant.closed_loop(gain), EigenVectors::Right)?;
    let nearest = (0..eigen.values.len())
        .min_by(|&a, &b| {
            let d = |i: usize| (eigen.values[i] - lambda).norm();
            d(a).total_cmp(&d(b))
        })
        .unwrap_or(0);
    let right = eigen
        .right
        .ok_or_else(|| invalid("no eigenvectors".into()))?;
    let v = vhat.unscale(vhat.norm());
    let moved = right.column(nearest).into_owned();
    let scale = v.dotc(&moved);
    if scale.norm() <= f64::EPSILON {
        return Err(invalid(
            "the perturbed eigenvector is orthogonal to the designed one: the error is too large for a first-order view"
                .into(),
        ));
    }
    Ok(moved.map(|z| z / scale))
}

/// Settings of [`monte_carlo_leak`].
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloParams {
    /// Each weight is `w_e (1 + eps u_e)`, `u_e` uniform in `[-1, 1]`; must lie in `(0, 1)`.
    pub relative_error: f64,
    /// How many perturbed networks.
    pub samples: usize,
    /// Seed of the draws (sample `i` draws from its own stream, so the result does not depend
    /// on the number of threads).
    pub seed: u64,
}

impl MonteCarloParams {
    /// A relative error in `(0, 1)` and at least one sample.
    ///
    /// # Errors
    /// [`DesignError::InvalidPlant`] saying which.
    pub fn validate(&self) -> Result<(), DesignError> {
        let eps = self.relative_error;
        if eps > 0.0 && eps < 1.0 && self.samples > 0 {
            return Ok(());
        }
        Err(DesignError::InvalidPlant {
            reason: format!(
                "the Monte Carlo needs a relative weight error in (0, 1) and at least one sample, not {} and {}",
                obsblock_linalg::format::real(eps),
                self.samples
            ),
        })
    }
}

impl Default for MonteCarloParams {
    fn default() -> Self {
        Self {
            relative_error: 0.01,
            samples: 200,
            seed: 1,
        }
    }
}

/// The leak observed on perturbed networks against the first-order bound.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloLeak {
    /// `max_s |(C_A v')_s| / ||v'||` of each sample, in sample order.
    pub observed: Vec<f64>,
    /// `relative_error * worst_case_leak`.
    pub first_order_bound: f64,
    /// The sample of the largest observed leak.
    pub worst_sample: usize,
    /// Its weights (the scenario's edge order).
    pub worst_weights: Vec<f64>,
}

impl MonteCarloLeak {
    /// The largest observed leak.
    pub fn max(&self) -> f64 {
        self.observed.iter().copied().fold(0.0, f64::max)
    }

    /// The median observed leak.
    pub fn median(&self) -> f64 {
        let mut sorted = self.observed.clone();
        sorted.sort_by(f64::total_cmp);
        match sorted.len() {
            0 => 0.0,
            k if k % 2 == 1 => sorted[k / 2],
            k => 0.5 * (sorted[k / 2 - 1] + sorted[k / 2]),
        }
    }
}

/// The weights of one sample: `w_e (1 + eps u_e)`, `u_e` uniform in `[-1, 1]`, from the
/// sample's own stream (seeded by a draw of the run's seed, so the result does not depend on
/// which thread runs which sample).
fn sample_weights(network: &Network, relative_error: f64, stream: u64) -> Vec<f64> {
    let mut rng = obsblock_graph::Rng::seed_from_u64(stream);
    network
        .edges()
        .iter()
        .map(|e| e.weight * (1.0 + relative_error * rng.uniform(-1.0, 1.0)))
        .collect()
}

/// The blocked mode's visibility `max_s |(C_A v')_s| / ||v'||` on `params.samples` perturbed
/// networks (one eigendecomposition each, in parallel), against the first-order bound
/// `relative_error * worst_case_leak` ([`Leak::worst_case_leak`]). `progress` is called with the
/// number of samples done.
///
/// # Errors
/// [`DesignError::InvalidPlant`] for a relative error outside `(0, 1)` or no samples; as
/// [`perturbed_eigenvector`].
#[allow(clippy::too_many_arguments)]
pub fn monte_carlo_leak<B: Backend>(
    backend: &B,
    network: &Network,
    plant: &Plant,
    gain: &DMatrix<f64>,
    blocked: (C64, &DVector<C64>),
    worst_case_leak: f64,
    params: &MonteCarloParams,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<MonteCarloLeak, DesignError> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    params.validate()?;
    let eps = params.relative_error;
    fits(network, plant, gain, blocked.1)?;
    let mut master = obsblock_graph::Rng::seed_from_u64(params.seed);
    let streams: Vec<u64> = (0..params.samples)
        .map(|_| master.below(u64::MAX))
        .collect();
    let done = AtomicUsize::new(0);
    let observed = streams
        .par_iter()
        .map(|&stream| {
            let weights = sample_weights(network, eps, stream);
            let v = perturbed_eigenvector(backend, network, plant, gain, blocked, &weights)?;
            let seen = plant
                .compromised()
                .iter()
                .map(|&s| v[s].norm())
                .fold(0.0, f64::max);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            Ok(seen / v.norm())
        })
        .collect::<Result<Vec<f64>, DesignError>>()?;
    let worst_sample = (0..observed.len())
        .max_by(|&a, &b| observed[a].total_cmp(&observed[b]))
        .unwrap_or(0);
    Ok(MonteCarloLeak {
        first_order_bound: eps * worst_case_leak,
        worst_weights: sample_weights(network, eps, streams[worst_sample]),
        worst_sample,
        observed,
    })
}

/// The network, gain and `vhat` fit the plant.
fn fits(
    network: &Network,
    plant: &Plant,
    gain: &DMatrix<f64>,
    vhat: &DVector<C64>,
) -> Result<(), DesignError> {
    let n = plant.node_count();
    let shape = (plant.actuators().len(), n, plant.scale());
    leak_inputs_fit(network, shape, gain.shape())
        .map_err(|reason| DesignError::InvalidPlant { reason })?;
    let norm = vhat.norm();
    if vhat.len() != n || !norm.is_finite() || norm == 0.0 {
        return Err(DesignError::InvalidPlant {
            reason: format!(
                "the blocked eigenvector must be a finite nonzero vector of {n} entries"
            ),
        });
    }
    Ok(())
}

/// Whether `network` and a gain of shape `gain` (rows, columns) fit a plant of `q` actuators,
/// `n` nodes and Laplacian norm `scale` (the network's own norm must be the plant's: a cheap
/// guard against passing another network of the same size), shared by both engines' leak
/// Jacobians; else what does not fit.
pub fn leak_inputs_fit(
    network: &Network,
    (q, n, scale): (usize, usize, f64),
    gain: (usize, usize),
) -> Result<(), String> {
    if network.node_count() != n {
        return Err(format!(
            "the network has {} nodes, the plant {n}",
            network.node_count()
        ));
    }
    let given = network.laplacian_scale();
    if (given - scale).abs() > 1e-12 * scale {
        return Err(format!(
            "the network is not the plant's: its Laplacian has norm {}, the plant's {}",
            obsblock_linalg::format::real(given),
            obsblock_linalg::format::real(scale)
        ));
    }
    if gain != (q, n) {
        return Err(format!(
            "the gain is {} x {}, the plant needs {q} x {n} (actuators x nodes)",
            gain.0, gain.1
        ));
    }
    Ok(())
}
