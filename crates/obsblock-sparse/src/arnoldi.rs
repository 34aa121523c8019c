//! A few eigenvalues of `L` with right and left eigenvectors by thick-restart Arnoldi, on one of
//! two operators ([`Transform`]):
//! * shift-invert: the Krylov space of `(L - sigma I)^{-1}` (one sparse LU, then one solve per
//!   step) for the right vectors and of `(L - sigma I)^{-T}` (the same LU, transposed solves) for
//!   the left ones: the modes nearest a real shift `sigma`;
//! * products: the Krylov space of `L` (and `L^T`) itself, for the modes of smallest real part
//!   with nothing factored. Random directed networks fill in an LU almost densely (the LU path
//!   refuses 2 * 10^4 nodes), while their slowest modes sit at the edge of the spectrum, where a
//!   Krylov space of `L` finds them: a directed Erdős–Rényi network of 10^4 nodes took 141 s
//!   for `obsblock check` by shift-invert and 1.1 s by products (BENCHMARKS.md).
//!
//! The two runs go in parallel; a design by products runs the one on `L` alone
//! ([`SparseModes::has_left`]). Real arithmetic throughout, so conjugate pairs come out exactly
//! conjugate and real eigenvalues exactly real, as on the dense path.
//!
//! The basis grows to `m` vectors; when the wanted Ritz pairs have not converged, the run
//! restarts thickly, keeping an invariant subspace of the best Ritz vectors (see `run`). An
//! explicit restart from the sum of the unconverged Ritz vectors, the first version, threw that
//! subspace away: on a directed 2000-node network it spent 1100 solves where the thick restart
//! needs 167, and failed to converge at all when five sensors asked for six modes.
//! The LU path refines `lambda_p` further by Newton steps (`bordered`).
//!
//! A run by products judges convergence by the Arnoldi estimate `|beta y_m|` of each Ritz
//! residual, and confirms it by the true residuals (two products per mode) only when the
//! estimate is met: true residuals at every restart would cost as many products as the
//! restart's new steps.

use nalgebra::{DMatrix, DVector};
use obsblock_graph::Rng;
use obsblock_linalg::{Backend, C64, EigenVectors, Faer};

use crate::basis::Basis;
use crate::lu::{SparseLu, shifted_entries};
use crate::modes::{EigenMethod, SparseModes};
use crate::plant::norm;
use crate::{SparseError, SparsePlant};

/// Settings of shift-invert Arnoldi.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArnoldiParams {
    /// A Ritz pair is converged when `||L v - lambda v|| <= tolerance * scale`.
    pub tolerance: f64,
    /// Basis size `m` (`None`: `max(3k, k + 40)`, at most `n`).
    pub basis: Option<usize>,
    /// Restarts allowed by shift-invert.
    pub max_restarts: usize,
    /// Products with `L` allowed by the products-only run (each direction).
    pub max_products: usize,
    /// Seed of the start vector.
    pub seed: u64,
    /// The shift is `Re(target) + shift_offset * scale`.
    pub shift_offset: f64,
}

impl Default for ArnoldiParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            basis: None,
            max_restarts: 30,
            max_products: 200_000,
            seed: 0x5eed_a5d1,
            shift_offset: 1.37e-4,
        }
    }
}

struct Run {
    values: Vec<C64>,
    vectors: DMatrix<C64>,
    residuals: Vec<f64>,
    solves: usize,
}

/// The operator of one Arnoldi run.
#[derive(Clone, Copy)]
enum Transform<'a> {
    /// `(L - sigma I)^{-1}` by the LU's solves: the modes nearest `sigma` have the largest
    /// `|mu|`, and `lambda = sigma + 1 / mu`.
    ShiftInvert { lu: &'a SparseLu<f64>, sigma: f64 },
    /// `L` itself: the wanted modes have the smallest real part, and `lambda = mu`.
    Products,
}

impl Transform<'_> {
    /// The method's name in progress lines and errors, and what its steps are.
    fn name(&self) -> (&'static str, &'static str) {
        match self {
            Transform::ShiftInvert { .. } => ("shift-invert Arnoldi", "solves"),
            Transform::Products => ("Arnoldi on L", "products"),
        }
    }

    /// The eigenvalue of `L` of the operator's eigenvalue `mu` (real when `mu` is).
    fn lambda(&self, mu: C64) -> C64 {
        let lambda = match self {
            Transform::ShiftInvert { sigma, .. } => C64::new(*sigma, 0.0) + C64::new(1.0, 0.0) / mu,
            Transform::Products => mu,
        };
        if mu.im == 0.0 {
            C64::new(lambda.re, 0.0)
        } else {
            lambda
        }
    }

    /// The operator's eigenvalues, wanted first: largest `|mu|` (shift-invert), or smallest
    /// real part, a conjugate pair's positive imaginary part first (products).
    fn order(&self, mu: &DVector<C64>) -> Vec<usize> {
        let mut order: Vec<usize> = (0..mu.len()).collect();
        match self {
            Transform::ShiftInvert { .. } => {
                order.sort_by(|&a, &b| mu[b].norm().total_cmp(&mu[a].norm()));
            }
            Transform::Products => order.sort_by(|&a, &b| {
                mu[a]
                    .re
                    .total_cmp(&mu[b].re)
                    .then(mu[b].im.total_cmp(&mu[a].im))
            }),
        }
        order
    }
}

/// The `k` modes of `L` of smallest real part, right and left, by Arnoldi on `L` and `L^T`:
/// products only, nothing factored ([`crate::EigenMethod::Arnoldi`]). The first `accurate` of
/// a directed `L` to full tolerance, the others to `window_tolerance` (a design's window above
/// `lambda_p`: in the crowded low spectrum of a random directed network the last mode takes
/// most of the products, 2.3 times as many for three modes as for two at 10^5 nodes).
/// Without `left_vectors`, a directed `L` gets the run on `L` alone and no left vectors
/// ([`SparseModes::has_left`]). Unsorted, and with `ordered` still to be set by the caller.
pub(crate) fn products_modes(
    plant: &SparsePlant,
    (k, accurate): (usize, usize),
    (window_tolerance, left_vectors): (f64, bool),
    params: &ArnoldiParams,
) -> Result<SparseModes, SparseError> {
    if plant.is_symmetric() {
        let right = run(
            plant,
            Transform::Products,
            Required::all(k),
            k,
            false,
            params,
        )?;
        return Ok(symmetric_modes(right, EigenMethod::Arnoldi));
    }
    let required = Required {
        accurate: accurate.min(k),
        window: k,
        window_tolerance,
    };
    let (right, left) = if left_vectors {
        let (right, left) = right_and_left(plant, Transform::Products, required, k, params);
        (right?, Some(left?))
    } else {
        let extra = (k + 1).min(plant.node_count());
        let right = run(plant, Transform::Products, required, extra, false, params)?;
        (right, None)
    };
    paired_modes(
        plant,
        (right, left),
        required,
        params,
        EigenMethod::Arnoldi,
        "Arnoldi on L and L^T (left and right eigenvalues disagree)",
    )
}

/// The `k` eigenpairs of `L` nearest the real part of `target` (offset, see
/// [`ArnoldiParams::shift_offset`]), right and left.
pub(crate) fn shift_invert_modes(
    plant: &SparsePlant,
    target: C64,
    k: usize,
    params: &ArnoldiParams,
) -> Result<SparseModes, SparseError> {
    let n = plant.node_count();
    // Keep the shift off an eigenvalue the caller may have passed exactly: at a shift within
    // rounding of an eigenvalue the inverse swamps every other direction.
    let sigma = target.re + params.shift_offset * plant.scale();
    let lu = SparseLu::<f64>::new(n, &shifted_entries(plant, sigma))?;
    let transform = Transform::ShiftInvert { lu: &lu, sigma };
    let (right, left) = if plant.is_symmetric() {
        (
            run(plant, transform, Required::all(k), k, false, params)?,
            None,
        )
    } else {
        let (r, l) = right_and_left(plant, transform, Required::all(k), k, params);
        (r?, Some(l?))
    };
    if left.is_none() {
        return Ok(symmetric_modes(right, EigenMethod::ShiftInvert));
    }
    paired_modes(
        plant,
        (right, left),
        Required::all(k),
        params,
        EigenMethod::ShiftInvert,
        "shift-invert Arnoldi (left and right eigenvalues disagree)",
    )
}

/// The right and left runs in parallel, `k` modes wanted and one more each: a conjugate pair
/// ties in distance to a real shift (or in real part), so the window's edge may split it; the
/// unpaired one is dropped by [`paired_modes`]. The right run stays on the calling thread, so
/// its progress reaches the caller's listener.
fn right_and_left(
    plant: &SparsePlant,
    transform: Transform<'_>,
    required: Required,
    k: usize,
    params: &ArnoldiParams,
) -> (Result<Run, SparseError>, Result<Run, SparseError>) {
    let extra = (k + 1).min(plant.node_count());
    let (right, left) = crate::kernel::alongside(
        || run(plant, transform, required, extra, false, params),
        || run(plant, transform, required, extra, true, params),
    );
    obsblock_graph::progress::report(|| {
        let work = |r: &Result<Run, SparseError>| r.as_ref().map_or(0, |r| r.solves);
        let (name, unit) = transform.name();
        format!(
            "{name}: right and left modes, {} + {} {unit}",
            work(&right),
            work(&left)
        )
    });
    (right, left)
}

/// The modes of a symmetric `L` from its one run: real values and vectors, `w = v`.
fn symmetric_modes(right: Run, method: EigenMethod) -> SparseModes {
    let values: Vec<C64> = right.values.iter().map(|z| C64::new(z.re, 0.0)).collect();
    let vectors = real_vectors(&right.vectors);
    SparseModes {
        values,
        left: vectors.clone(),
        right: vectors.clone(),
        symmetric: true,
        left_residuals: right.residuals.clone(),
        accurate: right.values.len(),
        residuals: right.residuals,
        work: right.solves,
        method,
        ordered: right.values.len(),
        real_vectors: Some(vectors.map(|z| z.re)),
    }
}

/// The modes of a non-symmetric `L` from its right and left runs: each right eigenvalue paired
/// with the nearest unused left one (`what` names the failure when one has no partner), the
/// extra (`k+1`-th) mode only when it converged (to the last wanted mode's tolerance) and pairs,
/// and a complex mode whose conjugate fell outside the window dropped. Without a left run, the
/// right run's modes by the same rules, with no left vectors (zero columns, infinite residuals).
fn paired_modes(
    plant: &SparsePlant,
    (right, left): (Run, Option<Run>),
    required: Required,
    params: &ArnoldiParams,
    method: EigenMethod,
    what: &'static str,
) -> Result<SparseModes, SparseError> {
    let n = plant.node_count();
    let k = required.window;
    let last_tolerance = if required.window > required.accurate {
        required.window_tolerance.max(params.tolerance)
    } else {
        params.tolerance
    };
    let scale = plant.scale().max(1.0);
    let left_residual =
        |j: Option<usize>| j.map_or(0.0, |j| left.as_ref().map_or(0.0, |l| l.residuals[j]));
    // Pair each right eigenvalue with the nearest unused left one; the extra (k+1-th) mode
    // only when it converged and pairs.
    let mut used = vec![false; left.as_ref().map_or(0, |l| l.values.len())];
    let mut chosen: Vec<(usize, Option<usize>)> = Vec::new();
    for (c, &z) in right.values.iter().enumerate() {
        let paired = match &left {
            None => Ok(None),
            Some(left) => {
                let best = (0..left.values.len())
                    .filter(|&j| !used[j])
                    .min_by(|&a, &b| {
                        (left.values[a] - z)
                            .norm()
                            .total_cmp(&(left.values[b] - z).norm())
                    });
                // A window mode's values agree only to about its residuals.
                let close = |j: usize| {
                    let loose = 10.0 * (right.residuals[c] + left.residuals[j]) * plant.scale();
                    (left.values[j] - z).norm() <= 1e-6 * scale + loose
                };
                best.filter(|&j| close(j))
                    .map(Some)
                    .ok_or(best.map_or(f64::INFINITY, |j| (left.values[j] - z).norm()))
            }
        };
        match paired {
            Ok(j) if c < k || right.residuals[c].max(left_residual(j)) <= 10.0 * last_tolerance => {
                if let Some(j) = j {
                    used[j] = true;
                }
                chosen.push((c, j));
            }
            // The extra mode, not converged or not paired: left out.
            Ok(_) => {}
            Err(_) if c >= k => {}
            Err(residual) => {
                return Err(SparseError::NotConverged {
                    what,
                    iterations: right.solves + left.as_ref().map_or(0, |l| l.solves),
                    residual,
                });
            }
        }
    }
    // Drop a complex mode whose conjugate fell outside the window.
    let has_partner = |c: usize| {
        let z = right.values[c];
        z.im == 0.0
            || chosen
                .iter()
                .any(|&(d, _)| d != c && (right.values[d] - z.conj()).norm() <= 1e-6 * scale)
    };
    let chosen: Vec<(usize, Option<usize>)> = chosen
        .iter()
        .copied()
        .filter(|&(c, _)| has_partner(c))
        .collect();
    let left_column = |r: usize, j: Option<usize>| match (&left, j) {
        (Some(left), Some(j)) => left.vectors[(r, j)],
        _ => C64::new(0.0, 0.0),
    };
    Ok(SparseModes {
        values: chosen.iter().map(|&(c, _)| right.values[c]).collect(),
        right: DMatrix::from_fn(n, chosen.len(), |r, i| right.vectors[(r, chosen[i].0)]),
        left: DMatrix::from_fn(n, chosen.len(), |r, i| left_column(r, chosen[i].1)),
        symmetric: false,
        residuals: chosen.iter().map(|&(c, _)| right.residuals[c]).collect(),
        left_residuals: chosen
            .iter()
            .map(|&(_, j)| {
                if left.is_some() {
                    left_residual(j)
                } else {
                    f64::INFINITY
                }
            })
            .collect(),
        accurate: chosen
            .iter()
            .take_while(|&&(c, j)| right.residuals[c].max(left_residual(j)) <= params.tolerance)
            .count(),
        work: right.solves + left.as_ref().map_or(0, |l| l.solves),
        method,
        ordered: chosen.len(),
        real_vectors: None,
    })
}

/// Rotate each column so its largest entry is real, and drop the (rounding) imaginary part.
fn real_vectors(v: &DMatrix<C64>) -> DMatrix<C64> {
    let mut out = v.clone();
    for mut col in out.column_iter_mut() {
        let phase = real_phase(col.iter().copied());
        for z in col.iter_mut() {
            *z = C64::new((*z * phase).re, 0.0);
        }
        let nrm = col.norm();
        col.unscale_mut(nrm);
    }
    out
}

/// The unit factor that makes the largest of these entries real and positive.
fn real_phase(entries: impl Iterator<Item = C64>) -> C64 {
    let big = entries
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(C64::new(1.0, 0.0));
    big.conj() / big.norm().max(f64::MIN_POSITIVE)
}

/// Which of a run's pairs must converge, and how far: the first `accurate` (in the transform's
/// order) to [`ArnoldiParams::tolerance`], the rest of the first `window` to `window_tolerance`
/// (a window that shows `lambda_p` simple and enters no gain; [`crate::LanczosParams::accurate`]).
#[derive(Debug, Clone, Copy)]
struct Required {
    accurate: usize,
    window: usize,
    window_tolerance: f64,
}

impl Required {
    /// All of the first `k` to full tolerance.
    fn all(k: usize) -> Self {
        Self {
            accurate: k,
            window: k,
            window_tolerance: 0.0,
        }
    }

    /// Whether these residuals (in order) meet their tolerances, and the largest of the
    /// accurate ones (the window's, when there are none).
    fn met(&self, residuals: &[f64], tolerance: f64) -> (bool, f64) {
        let mut met = true;
        let (mut accurate, mut window) = (0.0_f64, 0.0_f64);
        for (i, &r) in residuals.iter().take(self.window).enumerate() {
            if i < self.accurate {
                met &= r <= tolerance;
                accurate = accurate.max(r);
            } else {
                met &= r <= self.window_tolerance.max(tolerance);
                window = window.max(r);
            }
        }
        (met, if self.accurate > 0 { accurate } else { window })
    }
}

/// One Arnoldi run on the operator of `transform` (or its transpose): the `k` wanted pairs
/// (the `required` of them converged).
///
/// Thick restart (Stewart's Krylov–Schur idea without the reordered Schur form): after `m`
/// steps, `Op V_m = V_m H_m + beta v_{m+1} e_m^T`. The wanted Ritz vectors of `H_m` (real and
/// imaginary parts of a conjugate pair, never split) span an `H_m`-invariant subspace with an
/// orthonormal real basis `Q`, so `Op (V_m Q) = (V_m Q) (Q^T H_m Q) + v_{m+1} (beta e_m^T Q)`:
/// a Krylov decomposition of the kept vectors, which the next steps extend from `v_{m+1}`.
/// The kept block of `H` is full rather than triangular, which the dense eigensolver of `H`
/// does not mind.
fn run(
    plant: &SparsePlant,
    transform: Transform<'_>,
    required: Required,
    k: usize,
    transpose: bool,
    params: &ArnoldiParams,
) -> Result<Run, SparseError> {
    let n = plant.node_count();
    let scale = plant.scale().max(f64::MIN_POSITIVE);
    let m = basis_size(k, n, params);
    let keep_target = (k + (m - k) / 2).min(m.saturating_sub(2)).max(k.min(m));
    let mut rng = Rng::seed_from_u64(params.seed ^ u64::from(transpose));
    let mut start: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let s = norm(&start);
    start.iter_mut().for_each(|x| *x /= s);
    let lt = if transpose {
        Some(crate::kernel::Kernel::new(&plant.laplacian().transpose())?)
    } else {
        None
    };
    let apply_l = |x: &[f64], y: &mut [f64]| match &lt {
        Some(t) => t.apply(x, y),
        None => plant.apply(x, y),
    };
    let mut solves = 0;
    let mut basis = Basis::with_capacity(n, m + 1, "the Arnoldi basis")?;
    basis.push(&start);
    let mut h = DMatrix::<f64>::zeros(m + 1, m);
    let mut worst = f64::INFINITY;
    let mut w = vec![0.0; n];
    for restart in 0.. {
        let exhausted = match transform {
            Transform::ShiftInvert { .. } => restart > params.max_restarts,
            Transform::Products => solves >= params.max_products,
        };
        if exhausted {
            break;
        }
        let mut size = m;
        for j in basis.len() - 1..m {
            match transform {
                Transform::ShiftInvert { lu, sigma } => {
                    w.copy_from_slice(basis.column(j));
                    lu.solve_in_place(&mut w, 1, transpose)?;
                    if w.iter().any(|x| !x.is_finite()) {
                        return Err(SparseError::Factorization {
                            reason: format!(
                                "L - sigma I is singular at sigma = {sigma:.6e}; choose another target"
                            ),
                        });
                    }
                }
                Transform::Products => apply_l(basis.column(j), &mut w),
            }
            solves += 1;
            let (coeffs, beta) = basis.orthogonalize(&mut w);
            for (i, c) in coeffs.iter().enumerate() {
                h[(i, j)] = *c;
            }
            h[(j + 1, j)] = beta;
            if beta <= 1e-14 * coeffs.iter().map(|c| c.abs()).fold(0.0, f64::max) || j + 1 == n {
                size = j + 1;
                break;
            }
            w.iter_mut().for_each(|x| *x /= beta);
            basis.push(&w);
        }
        let hm = h.view((0, 0), (size, size)).into_owned();
        let eig = Faer.eigen(&hm, EigenVectors::Right)?;
        let y = eig.right.unwrap_or_else(|| DMatrix::zeros(size, size));
        let order = transform.order(&eig.values);
        let want = k.min(size);
        // A breakdown (size < m), or a basis of the whole space (size == n: the Ritz pairs are
        // all there is; a restart would need a column beyond the last), ends the run; the
        // caller judges the residuals.
        let last = size < m || size == n;
        // By products, the true residuals (two products per mode) only once the estimate
        // ||L V y - mu V y|| = |beta y_m| (y unit) is met.
        let estimate_fails = match transform {
            Transform::Products => {
                let beta = h[(size, size - 1)];
                let estimates: Vec<f64> = order[..required.window.min(size)]
                    .iter()
                    .map(|&c| (beta * y[(size - 1, c)]).norm() / y.column(c).norm() / scale)
                    .collect();
                let (met, largest) = required.met(&estimates, params.tolerance);
                worst = largest;
                !met && !last
            }
            Transform::ShiftInvert { .. } => false,
        };
        if !estimate_fails {
            let run = ritz_pairs(
                &basis,
                &eig.values,
                &y,
                &order[..want],
                transform,
                &apply_l,
                scale,
            );
            let (met, largest) = required.met(&run.1, params.tolerance);
            worst = largest;
            if met || last {
                let (values, residuals, vectors) = run;
                return Ok(Run {
                    values,
                    vectors,
                    residuals,
                    solves,
                });
            }
        }
        obsblock_graph::progress::report(|| {
            let (name, unit) = transform.name();
            format!("{name}: {solves} {unit}, largest residual {worst:.1e}")
        });
        restart_thickly(
            &mut basis,
            &mut h,
            &hm,
            &eig.values,
            &y,
            &order,
            keep_target,
            m,
        );
    }
    Err(SparseError::NotConverged {
        what: transform.name().0,
        iterations: solves,
        residual: worst,
    })
}

/// Thick restart on the wanted Ritz vectors and half the rest of the basis' best (`keep` of
/// them, one more when that would split a conjugate pair): the Krylov decomposition of the kept
/// vectors (see [`run`]), ready to be extended from the last basis vector.
#[allow(clippy::too_many_arguments)]
fn restart_thickly(
    basis: &mut Basis,
    h: &mut DMatrix<f64>,
    hm: &DMatrix<f64>,
    values: &DVector<C64>,
    y: &DMatrix<C64>,
    order: &[usize],
    keep: usize,
    m: usize,
) {
    let size = hm.nrows();
    let mut keep = keep;
    if keep < size && is_split_pair(values, order, keep) {
        keep += 1;
    }
    let q = real_invariant_basis(y, values, &order[..keep]);
    let keep = q.ncols();
    let t = q.transpose() * hm * &q;
    let beta = h[(m, m - 1)];
    let last = basis.column(m).to_vec();
    basis.recombine(q.as_slice(), keep);
    basis.push(&last);
    h.fill(0.0);
    h.view_mut((0, 0), (keep, keep)).copy_from(&t);
    for c in 0..keep {
        h[(keep, c)] = beta * q[(m - 1, c)];
    }
}

/// The basis size `m` of a run for `k` wanted modes of `n` ([`ArnoldiParams::basis`]).
pub(crate) fn basis_size(k: usize, n: usize, params: &ArnoldiParams) -> usize {
    params
        .basis
        .unwrap_or((3 * k).max(k + 40))
        .clamp(k.min(n), n)
}

/// Whether positions `keep - 1` and `keep` of `order` hold the two halves of a conjugate pair.
fn is_split_pair(values: &DVector<C64>, order: &[usize], keep: usize) -> bool {
    keep >= 1 && keep < order.len() && {
        let (a, b) = (values[order[keep - 1]], values[order[keep]]);
        a.im != 0.0 && (a - b.conj()).norm() <= 1e-12 * a.norm()
    }
}

/// An orthonormal real basis (m x count) of the span of the chosen eigenvectors of a real
/// matrix: a real eigenvector as it is (rotated real), a conjugate pair by its real and
/// imaginary parts (once, at its member with positive imaginary part); Gram–Schmidt twice.
fn real_invariant_basis(y: &DMatrix<C64>, values: &DVector<C64>, chosen: &[usize]) -> DMatrix<f64> {
    let size = y.nrows();
    let mut columns: Vec<DVector<f64>> = Vec::new();
    for &c in chosen {
        let col = y.column(c);
        let z = values[c];
        if z.im == 0.0 {
            let phase = real_phase(col.iter().copied());
            columns.push(col.map(|x| (x * phase).re));
        } else {
            let has_partner = chosen
                .iter()
                .any(|&d| d != c && (values[d] - z.conj()).norm() <= 1e-12 * z.norm());
            if z.im > 0.0 || !has_partner {
                columns.push(col.map(|x| x.re));
                columns.push(col.map(|x| x.im));
            }
        }
    }
    let mut basis: Vec<DVector<f64>> = Vec::with_capacity(columns.len());
    for mut v in columns {
        for _pass in 0..2 {
            for b in &basis {
                let d = b.dot(&v);
                v.axpy(-d, b, 1.0);
            }
        }
        let nrm = v.norm();
        if nrm > 1e-10 {
            basis.push(v / nrm);
        }
    }
    DMatrix::from_fn(size, basis.len(), |i, j| basis[j][i])
}

/// The Ritz pairs of `L` for the chosen eigenpairs `(mu, y)` of `H`: `lambda` of `mu` by the
/// transform, unit vectors `V y`, and their residuals `||L v - lambda v|| / scale` from two real
/// products.
fn ritz_pairs(
    basis: &Basis,
    mu: &DVector<C64>,
    y: &DMatrix<C64>,
    chosen: &[usize],
    transform: Transform<'_>,
    apply_l: &impl Fn(&[f64], &mut [f64]),
    scale: f64,
) -> (Vec<C64>, Vec<f64>, DMatrix<C64>) {
    let n = basis.column(0).len();
    let size = y.nrows();
    // Real and imaginary parts of every chosen y in one combination.
    let mut parts = Vec::with_capacity(2 * size * chosen.len());
    for &i in chosen {
        parts.extend(y.column(i).iter().map(|z| z.re));
        parts.extend(y.column(i).iter().map(|z| z.im));
    }
    let combined = basis.combine(&parts, 2 * chosen.len(), 2 * chosen.len());
    let mut values = Vec::with_capacity(chosen.len());
    let mut residuals = Vec::with_capacity(chosen.len());
    let mut vectors = DMatrix::<C64>::zeros(n, chosen.len());
    let mut lr = vec![0.0; n];
    let mut li = vec![0.0; n];
    for (c, &i) in chosen.iter().enumerate() {
        let re = combined.column(2 * c);
        let im = combined.column(2 * c + 1);
        let nrm = re
            .iter()
            .chain(im)
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt()
            .max(f64::MIN_POSITIVE);
        let lambda = transform.lambda(mu[i]);
        let v = DVector::from_iterator(
            n,
            re.iter().zip(im).map(|(a, b)| C64::new(a / nrm, b / nrm)),
        );
        let vre: Vec<f64> = v.iter().map(|z| z.re).collect();
        let vim: Vec<f64> = v.iter().map(|z| z.im).collect();
        apply_l(&vre, &mut lr);
        apply_l(&vim, &mut li);
        let r2: f64 = (0..n)
            .map(|t| (C64::new(lr[t], li[t]) - lambda * v[t]).norm_sqr())
            .sum();
        values.push(lambda);
        residuals.push(r2.sqrt() / scale);
        vectors.set_column(c, &v);
    }
    (values, residuals, vectors)
}
