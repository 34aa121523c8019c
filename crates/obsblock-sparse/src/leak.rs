//! The leak Jacobian on the sparse engine ([`obsblock_assign::Leak`] has the mathematics): the
//! adjoint solves `(A^T - lambda I) y + conj(v) eta = e_s`, `v^T y = 0` of the closed loop
//! `A = L + B F`, `F = left * right` of rank `r`, with no dense `n x n` matrix.
//!
//! `eta = 0` exactly: `v^T (A^T - lambda I) = 0` and `v^T e_s = v_s = 0` (the mode is blocked).
//! `lambda` is kept from the open loop, so `L - lambda I` is singular and Woodbury on the
//! low-rank `B F` does not apply directly. Each solve is split instead: with `z = left^T B^T y`,
//! `(L^T - lambda I) y = e_s - right^T z`, whose solutions are `y = x(b) + alpha nu` (`nu` spans
//! the null space of `L^T - lambda I`) when `mu(b) = 0`, where the engine's own bordered solve
//! `(L^T - lambda I) x + c mu = b` gives `x(b)` and `mu(b)` (deflated conjugate gradients,
//! `c = nu = v_p`, for a symmetric `L` by products; the bordered solver, LU or GMRES,
//! `c = conj(v_p)`, `nu = w_p`, otherwise). By linearity `m + r` solves (the `e_s` and the rows of `right`) and one consistent
//! `(r + 2) x (r + 1)` system in `(z, alpha)` (rows: `z = left^T B^T y`, `mu = 0`, `v^T y = 0`;
//! solved by QR) give every `y`. On the Krylov path the rows of a state-feedback `right` are
//! combinations of the blocked modes' eigenvectors, which the deflation holds: their solves take
//! no conjugate-gradient steps and run apart from the `m` that do.
//!
//! Cost: `m + r` bordered solves (`m` of them iterative on the Krylov path with state feedback),
//! `O((m + r) n)` to combine them, `O(m edges)` for the Jacobian. The whole system's residual,
//! by products with `L^T`, is the certificate.

use nalgebra::{DMatrix, DVector};
use obsblock_assign::{Leak, Modes};
use obsblock_graph::Network;
use obsblock_linalg::{Backend, C64, Faer};

use crate::bordered::BorderedSolver;
use crate::deflated::{CgParams, Deflation};
use crate::kernel::Kernel;
use crate::{LowRankGain, SolverPath, SparseDesign, SparseError, SparseParams, SparsePlant};

/// A right side whose part outside the deflated eigenvectors is below this fraction of its norm
/// is solved apart (it needs no conjugate-gradient steps).
const IN_SPAN: f64 = 1e-12;

/// The bordered solves of `L^T - lambda I` at one blocked mode.
enum Adjoint<'a> {
    /// Symmetric `L` by products: `c = nu = v_p`.
    Deflated(Deflation<'a>),
    /// The bordered solver (LU or GMRES): `c = conj(v_p)`, `nu = w_p`.
    Bordered(Box<BorderedSolver<'a>>, DVector<C64>),
}

impl Adjoint<'_> {
    /// `x(b)` (n x c) and `mu(b)` for every column of `rhs`.
    fn solve(
        &self,
        plant: &SparsePlant,
        rhs: &DMatrix<C64>,
        cg: &CgParams,
    ) -> Result<(DMatrix<C64>, Vec<C64>), SparseError> {
        match self {
            Adjoint::Bordered(solver, _) => solver.transpose_solves(rhs),
            Adjoint::Deflated(deflation) => deflated(plant, deflation, rhs, cg),
        }
    }

    /// `nu`.
    fn null_vector(&self) -> DVector<C64> {
        match self {
            Adjoint::Bordered(_, w) => w.clone(),
            Adjoint::Deflated(d) => DVector::from_iterator(
                d.blocked_vector().len(),
                d.blocked_vector().iter().map(|&x| C64::new(x, 0.0)),
            ),
        }
    }
}

/// The deflated solves of the real and imaginary parts of `rhs` (`L` is real), each right side
/// whole (the small bordered system takes its `v_p` part); `mu = (v_p^T b - r_p^T x) / ||v_p||^2`
/// with `r_p = (L - lambda I) v_p`, from `v_p^T (L - lambda I) x + mu ||v_p||^2 = v_p^T b`.
/// Right sides within the deflated span ([`IN_SPAN`]) are solved apart, so that they do not
/// widen the lockstep of those that need conjugate-gradient steps.
fn deflated(
    plant: &SparsePlant,
    deflation: &Deflation<'_>,
    rhs: &DMatrix<C64>,
    cg: &CgParams,
) -> Result<(DMatrix<C64>, Vec<C64>), SparseError> {
    let vp = deflation.blocked_vector();
    let (n, cols) = rhs.shape();
    let dot = |a: &[f64], b: &[f64]| crate::plant::dot(a, b);
    let vv = dot(vp, vp);
    let mut parts: Vec<(usize, bool, Vec<f64>)> = Vec::new();
    for (j, column) in rhs.column_iter().enumerate() {
        for imaginary in [false, true] {
            let b: Vec<f64> = column
                .iter()
                .map(|z| if imaginary { z.im } else { z.re })
                .collect();
            if !imaginary || b.iter().any(|&x| x != 0.0) {
                parts.push((j, imaginary, b));
            }
        }
    }
    let in_span: Vec<bool> = parts
        .iter()
        .map(|(_, _, b)| deflation.outside_share(b) <= IN_SPAN)
        .collect();
    let group = |inside: bool| -> Vec<Vec<f64>> {
        parts
            .iter()
            .zip(&in_span)
            .filter(|(_, i)| **i == inside)
            .map(|(p, _)| p.2.clone())
            .collect()
    };
    let (mut outside, mut inside) = (
        deflation.solve_all(&group(false), cg)?.into_iter(),
        deflation.solve_all(&group(true), cg)?.into_iter(),
    );
    let solved: Vec<crate::deflated::BorderedSolution> = in_span
        .iter()
        .map(|&i| if i { inside.next() } else { outside.next() })
        .collect::<Option<_>>()
        .ok_or_else(|| SparseError::Unsupported {
            reason: "a bordered solve of the leak Jacobian went missing".into(),
        })?;
    let mut rp = vec![0.0; n];
    plant.apply(vp, &mut rp);
    let lambda = deflation.lambda();
    rp.iter_mut().zip(vp).for_each(|(r, v)| *r -= lambda * v);
    let mut x = DMatrix::<C64>::zeros(n, cols);
    let mut mu = vec![C64::new(0.0, 0.0); cols];
    for ((j, imaginary, b), s) in parts.iter().zip(&solved) {
        let part = (dot(vp, b) - dot(&rp, &s.x)) / vv;
        let unit = if *imaginary {
            C64::new(0.0, 1.0)
        } else {
            C64::new(1.0, 0.0)
        };
        mu[*j] += unit * part;
        for (i, &xi) in s.x.iter().enumerate() {
            x[(i, *j)] += unit * xi;
        }
    }
    Ok((x, mu))
}

impl SparseDesign {
    /// The leak Jacobian of blocked mode `mode` (0 for the first, then [`SparseDesign::also`] in
    /// order) under the gain `gain` (q x n, actuator order: `F2`, or `F1 C_O` from
    /// [`LowRankGain::output_feedback`]) on `network`, the network whose Laplacian is the
    /// plant's, keeping the `critical` most sensitive edges, the adjoint solves by `params`'s
    /// solver settings (`cg`, `gmres`) on the design's path. The same [`Leak`] as the dense
    /// engine's `Leak::compute`, to rounding.
    ///
    /// # Errors
    /// [`SparseError::InvalidPlant`] when the network or gain do not fit the plant, or the
    /// solves fail their certificate; a solver error when the bordered solves fail.
    pub fn leak(
        &self,
        network: &Network,
        gain: &LowRankGain,
        mode: usize,
        critical: usize,
        params: &SparseParams,
    ) -> Result<Leak, SparseError> {
        let plant = &self.plant;
        let (index, lambda, step) =
            self.blocked()
                .nth(mode)
                .ok_or_else(|| SparseError::InvalidPlant {
                    reason: format!(
                        "blocked mode {} asked for, the design blocks {}",
                        mode + 1,
                        1 + self.also.len()
                    ),
                })?;
        fits(network, plant, gain)?;
        let norm = step.vhat.norm();
        if !norm.is_finite() || norm == 0.0 {
            return Err(SparseError::InvalidPlant {
                reason: "the blocked eigenvector is not a finite nonzero vector".into(),
            });
        }
        let v = step.vhat.unscale(norm);
        let krylov = self.path == SolverPath::Krylov;
        let adjoint = if krylov && plant.is_symmetric() {
            Adjoint::Deflated(Deflation::for_mode(plant, &self.modes, index)?)
        } else {
            let (right, w) = (
                self.modes.right_vector(index),
                self.modes.left_vector(index),
            );
            let gmres = krylov.then_some(params.gmres);
            let solver = BorderedSolver::new(plant, lambda, (&right, &w), gmres)?;
            Adjoint::Bordered(Box::new(solver), w)
        };
        let y = adjoint_solutions(plant, gain, &adjoint, &v, &params.cg)?;
        let residual = backward_error(plant, gain, lambda, &v, &y)?;
        let tolerance = obsblock_assign::certificate_tolerance(
            plant.node_count(),
            plant.scale(),
            gain.frobenius_norm(),
        );
        if residual.is_nan() || residual > tolerance {
            return Err(SparseError::InvalidPlant {
                reason: format!(
                    "the leak Jacobian failed its own certificate: the adjoint solves' backward error is {residual:.3e}, \
                     above the tolerance {tolerance:.3e}"
                ),
            });
        }
        Ok(Leak::from_adjoint(network, &v, &y, residual, critical))
    }
}

/// `[y; eta]` ((n + 1) x m, `eta = 0`), one column per compromised node, by the split of the
/// module doc.
fn adjoint_solutions(
    plant: &SparsePlant,
    gain: &LowRankGain,
    adjoint: &Adjoint<'_>,
    v: &DVector<C64>,
    cg: &CgParams,
) -> Result<DMatrix<C64>, SparseError> {
    let n = plant.node_count();
    let (m, r) = (plant.compromised().len(), gain.rank());
    let mut rhs = DMatrix::<C64>::zeros(n, m + r);
    for (j, &s) in plant.compromised().iter().enumerate() {
        rhs[(s, j)] = C64::new(1.0, 0.0);
    }
    for k in 0..r {
        for i in 0..n {
            rhs[(i, m + k)] = C64::new(gain.right[(k, i)], 0.0);
        }
    }
    let (x, mu) = adjoint.solve(plant, &rhs, cg)?;
    let nu = adjoint.null_vector();
    // left^T (column at the actuators), r entries.
    let at_actuators = |col: &dyn Fn(usize) -> C64| left_transpose(plant, gain, col);
    let along_v = |col: &dyn Fn(usize) -> C64| -> C64 { (0..n).map(|i| v[i] * col(i)).sum() };
    // The coupling system in (z, alpha): rows z = left^T B^T y, mu = 0, v^T y = 0.
    let mut g = DMatrix::<C64>::zeros(r + 2, r + 1);
    for j in 0..r {
        let col = |i: usize| x[(i, m + j)];
        for (k, t) in at_actuators(&col).into_iter().enumerate() {
            g[(k, j)] = t;
        }
        g[(j, j)] += C64::new(1.0, 0.0);
        g[(r, j)] = mu[m + j];
        g[(r + 1, j)] = along_v(&col);
    }
    let null = |i: usize| nu[i];
    for (k, t) in at_actuators(&null).into_iter().enumerate() {
        g[(k, r)] = -t;
    }
    g[(r + 1, r)] = -along_v(&null);
    let mut sides = DMatrix::<C64>::zeros(r + 2, m);
    for s in 0..m {
        let col = |i: usize| x[(i, s)];
        for (k, t) in at_actuators(&col).into_iter().enumerate() {
            sides[(k, s)] = t;
        }
        sides[(r, s)] = mu[s];
        sides[(r + 1, s)] = along_v(&col);
    }
    // Least squares by QR: R1 c = (Q^H sides) on the first r + 1 rows.
    let qr = Faer.qr_complex(&g)?;
    let projected = qr.q.adjoint() * &sides;
    let r1 = qr.r.rows(0, r + 1).into_owned();
    let coupling = Faer
        .lu_complex(&r1)?
        .solve(&projected.rows(0, r + 1).into_owned())?;
    // y = x_s - X_q z + alpha nu.
    let mut y = DMatrix::<C64>::zeros(n + 1, m);
    for s in 0..m {
        for i in 0..n {
            let mut t = x[(i, s)] + coupling[(r, s)] * nu[i];
            for j in 0..r {
                t -= coupling[(j, s)] * x[(i, m + j)];
            }
            y[(i, s)] = t;
        }
    }
    Ok(y)
}

/// `z = left^T B^T y` (r entries) for the vector with entries `col(i)`.
fn left_transpose(plant: &SparsePlant, gain: &LowRankGain, col: &dyn Fn(usize) -> C64) -> Vec<C64> {
    (0..gain.rank())
        .map(|k| {
            plant
                .actuators()
                .iter()
                .enumerate()
                .map(|(a, &node)| col(node) * gain.left[(a, k)])
                .sum()
        })
        .collect()
}

/// `||M^T [Y; eta] - R||_F / (||M||_F ||[Y; eta]||_F + ||R||_F)` with
/// `M = [A - lambda I, -v; v^H, 0]`, `R = [E_S; 0]`: the dense engine's backward error, by
/// products.
fn backward_error(
    plant: &SparsePlant,
    gain: &LowRankGain,
    lambda: C64,
    v: &DVector<C64>,
    y: &DMatrix<C64>,
) -> Result<f64, SparseError> {
    let n = plant.node_count();
    let transpose = (!plant.is_symmetric())
        .then(|| Kernel::new(&plant.laplacian().transpose()))
        .transpose()?;
    let mut squared = 0.0;
    let mut lty = vec![C64::new(0.0, 0.0); n];
    for (s, column) in y.column_iter().enumerate() {
        let ys: Vec<C64> = column.iter().take(n).copied().collect();
        let eta = column[n];
        match &transpose {
            Some(kernel) => kernel.apply(&ys, &mut lty),
            None => plant.apply_complex(&ys, &mut lty),
        }
        // right^T left^T B^T y.
        let z = left_transpose(plant, gain, &|i| ys[i]);
        let target = plant.compromised()[s];
        for i in 0..n {
            let feedback: C64 = (0..z.len()).map(|k| z[k] * gain.right[(k, i)]).sum();
            let mut res = lty[i] - lambda * ys[i] + feedback + v[i].conj() * eta;
            if i == target {
                res -= 1.0;
            }
            squared += res.norm_sqr();
        }
        squared += (0..n).map(|i| v[i] * ys[i]).sum::<C64>().norm_sqr();
    }
    let m = y.ncols() as f64;
    let bordered = (shifted_closed_loop_frobenius(plant, gain, lambda).powi(2) + 2.0).sqrt();
    Ok(squared.sqrt() / (bordered * y.norm() + m.sqrt()))
}

/// `||L + B F - lambda I||_F` exactly, in `O(nnz + r^2 n)`: rows without an actuator are
/// `L`'s shifted rows; an actuator's row adds `F`'s row, `||a + f||^2 = ||a||^2 + 2 Re(a^H f) + ||f||^2`.
fn shifted_closed_loop_frobenius(plant: &SparsePlant, gain: &LowRankGain, lambda: C64) -> f64 {
    let l = plant.laplacian();
    let gram = &gain.right * gain.right.transpose();
    let shifted_row = |r: usize| -> Vec<(usize, C64)> {
        let (cols, vals) = l.row(r);
        let mut row: Vec<(usize, C64)> = cols
            .iter()
            .zip(vals)
            .map(|(&c, &x)| {
                (
                    c,
                    C64::new(x, 0.0) - if c == r { lambda } else { C64::new(0.0, 0.0) },
                )
            })
            .collect();
        if !cols.contains(&r) {
            row.push((r, -lambda));
        }
        row
    };
    let mut total: f64 = (0..plant.node_count())
        .map(|r| {
            shifted_row(r)
                .iter()
                .map(|(_, z)| z.norm_sqr())
                .sum::<f64>()
        })
        .sum();
    for (a, &node) in plant.actuators().iter().enumerate() {
        let f = |c: usize| gain.entry(a, c);
        let cross: f64 = shifted_row(node).iter().map(|&(c, z)| z.re * f(c)).sum();
        let left = gain.left.row(a);
        let own = (left * &gram * left.transpose())[(0, 0)];
        total += 2.0 * cross + own;
    }
    total.max(0.0).sqrt()
}

/// The network and gain fit the plant ([`obsblock_assign::leak_inputs_fit`]).
fn fits(network: &Network, plant: &SparsePlant, gain: &LowRankGain) -> Result<(), SparseError> {
    let shape = (plant.actuators().len(), plant.node_count(), plant.scale());
    obsblock_assign::leak_inputs_fit(network, shape, (gain.rows(), gain.cols()))
        .map_err(|reason| SparseError::InvalidPlant { reason })
}
