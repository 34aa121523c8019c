//! Eigenvalues of `L` nearest a real shift `sigma`, with right and left eigenvectors, by
//! shift-invert Arnoldi: the Krylov space of `(L - sigma I)^{-1}` (one sparse LU, then one solve
//! per step) for the right vectors and of `(L - sigma I)^{-T}` (the same LU, transposed solves)
//! for the left ones, the two runs in parallel. Real arithmetic throughout, so conjugate pairs
//! come out exactly conjugate and real eigenvalues exactly real, as on the dense path.
//!
//! The basis grows to `m` vectors; when the wanted Ritz pairs have not converged, the run
//! restarts thickly, keeping an invariant subspace of the best Ritz vectors (see `run`). An
//! explicit restart from the sum of the unconverged Ritz vectors, the first version, threw that
//! subspace away: on a directed 2000-node network it spent 1100 solves where the thick restart
//! needs 167, and failed to converge at all when five sensors asked for six modes.
//! The LU path refines `lambda_p` further by Newton steps (`bordered`).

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
    /// Explicit restarts allowed.
    pub max_restarts: usize,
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
    let (right, left) = if plant.is_symmetric() {
        (run(plant, &lu, sigma, k, k, false, params)?, None)
    } else {
        // One more mode each: a conjugate pair ties in distance to a real shift, so the window's
        // edge may split it; the unpaired one is dropped below.
        let extra = (k + 1).min(n);
        let (r, l) = rayon::join(
            || run(plant, &lu, sigma, k, extra, false, params),
            || run(plant, &lu, sigma, k, extra, true, params),
        );
        // The two runs' own reports may come from rayon's threads, which nobody listens on.
        obsblock_graph::progress::report(|| {
            let solves = |r: &Result<Run, SparseError>| r.as_ref().map_or(0, |r| r.solves);
            format!(
                "shift-invert Arnoldi: right and left modes, {} + {} solves",
                solves(&r),
                solves(&l)
            )
        });
        (r?, Some(l?))
    };
    let Some(left) = left else {
        // Symmetric: real values and vectors, w = v.
        let values: Vec<C64> = right.values.iter().map(|z| C64::new(z.re, 0.0)).collect();
        let vectors = real_vectors(&right.vectors);
        return Ok(SparseModes {
            values,
            left: vectors.clone(),
            right: vectors.clone(),
            symmetric: true,
            left_residuals: right.residuals.clone(),
            accurate: right.values.len(),
            residuals: right.residuals,
            work: right.solves,
            method: EigenMethod::ShiftInvert,
            ordered: right.values.len(),
            real_vectors: Some(vectors.map(|z| z.re)),
        });
    };
    // Pair each right eigenvalue with the nearest unused left one; the extra (k+1-th) mode
    // only when it converged and pairs.
    let scale = plant.scale().max(1.0);
    let mut used = vec![false; left.values.len()];
    let mut chosen: Vec<(usize, usize)> = Vec::new();
    for (c, &z) in right.values.iter().enumerate() {
        let best = (0..left.values.len())
            .filter(|&j| !used[j])
            .min_by(|&a, &b| {
                (left.values[a] - z)
                    .norm()
                    .total_cmp(&(left.values[b] - z).norm())
            });
        let paired = best.filter(|&j| (left.values[j] - z).norm() <= 1e-6 * scale);
        match paired {
            Some(j)
                if c < k
                    || right.residuals[c].max(left.residuals[j]) <= 10.0 * params.tolerance =>
            {
                used[j] = true;
                chosen.push((c, j));
            }
            _ if c >= k => {}
            _ => {
                return Err(SparseError::NotConverged {
                    what: "shift-invert Arnoldi (left and right eigenvalues disagree)",
                    iterations: left.solves + right.solves,
                    residual: best.map_or(f64::INFINITY, |j| (left.values[j] - z).norm()),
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
    let chosen: Vec<(usize, usize)> = chosen
        .iter()
        .copied()
        .filter(|&(c, _)| has_partner(c))
        .collect();
    Ok(SparseModes {
        values: chosen.iter().map(|&(c, _)| right.values[c]).collect(),
        right: DMatrix::from_fn(n, chosen.len(), |r, i| right.vectors[(r, chosen[i].0)]),
        left: DMatrix::from_fn(n, chosen.len(), |r, i| left.vectors[(r, chosen[i].1)]),
        symmetric: false,
        residuals: chosen.iter().map(|&(c, _)| right.residuals[c]).collect(),
        left_residuals: chosen.iter().map(|&(_, j)| left.residuals[j]).collect(),
        accurate: chosen.len(),
        work: right.solves + left.solves,
        method: EigenMethod::ShiftInvert,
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

/// One Arnoldi run on `(L - sigma I)^{-1}` (or its transpose): the `k` nearest pairs (the
/// first `required` of them converged).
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
    lu: &SparseLu<f64>,
    sigma: f64,
    required: usize,
    k: usize,
    transpose: bool,
    params: &ArnoldiParams,
) -> Result<Run, SparseError> {
    let n = plant.node_count();
    let scale = plant.scale().max(f64::MIN_POSITIVE);
    let m = params
        .basis
        .unwrap_or((3 * k).max(k + 40))
        .clamp(k.min(n), n);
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
    let mut spare = crate::basis::reserve(n, m + 1, "the Arnoldi restart buffer")?;
    let mut worst = f64::INFINITY;
    for _restart in 0..=params.max_restarts {
        let mut size = m;
        for j in basis.len() - 1..m {
            let mut w = basis.column(j).to_vec();
            lu.solve_in_place(&mut w, 1, transpose)?;
            solves += 1;
            if w.iter().any(|x| !x.is_finite()) {
                return Err(SparseError::Factorization {
                    reason: format!(
                        "L - sigma I is singular at sigma = {sigma:.6e}; choose another target"
                    ),
                });
            }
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
        // Largest |mu| first: eigenvalues of L nearest sigma.
        let mut order: Vec<usize> = (0..size).collect();
        order.sort_by(|&a, &b| eig.values[b].norm().total_cmp(&eig.values[a].norm()));
        let want = k.min(size);
        let run = ritz_pairs(
            &basis,
            &eig.values,
            &y,
            &order[..want],
            sigma,
            &apply_l,
            scale,
        );
        worst = run.1.iter().take(required).copied().fold(0.0, f64::max);
        // A breakdown (size < m), or a basis of the whole space (size == n: the Ritz pairs are
        // all there is; a restart would need a column beyond the last), ends the run; the
        // caller judges the residuals.
        if worst <= params.tolerance || size < m || size == n {
            let (values, residuals, vectors) = run;
            return Ok(Run {
                values,
                vectors,
                residuals,
                solves,
            });
        }
        obsblock_graph::progress::report(|| {
            format!("shift-invert Arnoldi: {solves} solves, largest residual {worst:.1e}")
        });
        // Thick restart on the wanted Ritz vectors and half the rest of the basis' best.
        let mut keep = keep_target;
        if keep < size && is_split_pair(&eig.values, &order, keep) {
            keep += 1;
        }
        let q = real_invariant_basis(&y, &eig.values, &order[..keep]);
        let keep = q.ncols();
        let t = q.transpose() * &hm * &q;
        let beta = h[(m, m - 1)];
        let last = basis.column(m).to_vec();
        basis.recombine(q.as_slice(), keep, &mut spare);
        basis.push(&last);
        h.fill(0.0);
        h.view_mut((0, 0), (keep, keep)).copy_from(&t);
        for c in 0..keep {
            h[(keep, c)] = beta * q[(m - 1, c)];
        }
    }
    Err(SparseError::NotConverged {
        what: "shift-invert Arnoldi",
        iterations: solves,
        residual: worst,
    })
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

/// The Ritz pairs of `L` for the chosen eigenpairs `(mu, y)` of `H`: `lambda = sigma + 1/mu`,
/// unit vectors `V y`, and their residuals `||L v - lambda v|| / scale` from two real products.
fn ritz_pairs(
    basis: &Basis,
    mu: &DVector<C64>,
    y: &DMatrix<C64>,
    chosen: &[usize],
    sigma: f64,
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
        let lambda = C64::new(sigma, 0.0) + C64::new(1.0, 0.0) / mu[i];
        let lambda = if mu[i].im == 0.0 {
            C64::new(lambda.re, 0.0)
        } else {
            lambda
        };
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
