//! The `k` smallest eigenpairs of a symmetric sparse `L` by thick-restart Lanczos (Wu and Simon,
//! SIAM J. Matrix Anal. Appl. 22, 2000) with full reorthogonalisation (CGS2) against a basis of
//! at most `m` vectors. Only products with `L` are used, so nothing is factored: this is the path
//! that scales to a million nodes, where a sparse LU of `L - sigma I` fills in (a small-world
//! network has no small separators).
//!
//! Each cycle extends the basis to `m` columns, solves the `m x m` Rayleigh–Ritz problem, and
//! keeps the `keep` wanted Ritz vectors plus the residual direction; the projected matrix is kept
//! as the exact Rayleigh quotient `V^T A V` (accumulated from the reorthogonalisation
//! coefficients), so the restart needs no special arrowhead bookkeeping.
//!
//! On large networks the reorthogonalisation, not the product with `L`, dominates (a basis of
//! 40 vectors is 8x the memory traffic of one sparse product). There the iteration runs on a
//! Chebyshev filter `A = T_d((c I - L) / e)` of `L` instead, which maps the unwanted interval
//! `[a, b]` into `[-1, 1]` and stretches the low end: the same eigenvectors, `d` products per
//! step and `d` times fewer orthogonalisations. One plain cycle (the probe) gives both ends: `a`
//! above the wanted modes (Ritz values bound eigenvalues from above, so `a` is safe) and `b` just
//! above `lambda_max` (the top Ritz value plus its residual; the degree is odd, so an eigenvalue
//! that escaped above `b` lands at the bottom of the filtered spectrum, never among the wanted:
//! a miss only slows convergence).
//! Eigenvalues are then the Rayleigh quotients `v^T L v` and convergence is judged on the true
//! residual `||L v - lambda v||`.
//!
//! Not every wanted mode needs full accuracy: a design uses `lambda_p` and the modes below it,
//! while the modes above serve only to show that `lambda_p` is simple. With
//! [`LanczosParams::accurate`] the iteration stops once the smallest `accurate` modes reach
//! `tolerance` and the rest `window_tolerance`. In a crowded low spectrum the last wanted mode is
//! the slowest to converge (a million-node Watts–Strogatz network, filter degree 8: 1256 products
//! for four modes to `1e-13`, 860 for two to `1e-13` and two more to `1e-6`).

use nalgebra::DMatrix;
use obsblock_graph::Rng;
use obsblock_linalg::{Backend, Nalgebra};

use crate::basis::Basis;
use crate::plant::norm;
use crate::{SparseError, SparsePlant};

/// Settings of the Lanczos eigensolver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LanczosParams {
    /// A Ritz pair is converged when `||L v - lambda v||` is below `tolerance * scale`.
    pub tolerance: f64,
    /// How many of the wanted modes (the smallest) must reach `tolerance` (`None`: all).
    /// Arnoldi by products ([`crate::EigenMethod::Arnoldi`]) honours it and
    /// `window_tolerance` too.
    pub accurate: Option<usize>,
    /// The tolerance of the other wanted modes (a window above the accurate ones).
    pub window_tolerance: f64,
    /// Basis size `m` (`None`: `max(4k + 16, k + 32)`, at most `n`). The `k + 32` serves a
    /// design's few modes; `4k + 16` a check's ten, whose crowded low spectrum a small basis
    /// converges slowly: at 10^5 nodes and `k = 11`, `m = 60` took 12-43% fewer products than
    /// the earlier `max(2k + 16, k + 32) = 43` on WS, grid and BA networks (BA: 36 s instead of
    /// 59 s), and `m = 80` no fewer seconds.
    pub basis: Option<usize>,
    /// Give up after this many products with `L`.
    pub max_matvecs: usize,
    /// Seed of the random start vector.
    pub seed: u64,
    /// Degree of the Chebyshev filter (1 or less: plain Lanczos); an even degree is raised by
    /// one (see the module documentation). 7 took the fewest products at 10^4-10^6 nodes.
    pub filter_degree: usize,
    /// Use the filter from this many nodes on.
    pub filter_min_nodes: usize,
}

impl Default for LanczosParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-13,
            accurate: None,
            window_tolerance: 1e-6,
            basis: None,
            max_matvecs: 200_000,
            seed: 0x0b5b_10c4,
            filter_degree: 7,
            filter_min_nodes: 5000,
        }
    }
}

/// Eigenpairs of a symmetric `L`, ascending.
#[derive(Debug, Clone)]
pub struct SymmetricModes {
    /// The `k` smallest eigenvalues.
    pub values: Vec<f64>,
    /// Unit eigenvectors as columns (n x k).
    pub vectors: DMatrix<f64>,
    /// `||L v - lambda v|| / scale` for each pair, recomputed from `L`.
    pub residuals: Vec<f64>,
    /// The first `accurate` pairs reached `tolerance` (the requested ones, and any window pair
    /// that met it anyway), the others `window_tolerance`.
    pub accurate: usize,
    /// Products with `L` spent.
    pub matvecs: usize,
}

impl LanczosParams {
    /// The residual goal (relative to `scale`) of the `c`-th smallest of `k` wanted modes.
    fn goal(&self, c: usize, k: usize) -> f64 {
        if c < self.accurate.unwrap_or(k).min(k) {
            self.tolerance
        } else {
            self.window_tolerance.max(self.tolerance)
        }
    }
}

/// The operator the iteration runs on: `L`, or the Chebyshev filter `T_d((c I - L) / e)`.
struct Operator<'a> {
    l: &'a SparsePlant,
    /// `(degree, c, e)`.
    filter: Option<(usize, f64, f64)>,
    /// The recurrence's second vector (the output is the first), reused (fresh 8 MB buffers per
    /// product at a million nodes cost more in page faults than the product itself).
    scratch: std::cell::RefCell<Vec<f64>>,
}

impl<'a> Operator<'a> {
    fn new(l: &'a SparsePlant, filter: Option<(usize, f64, f64)>) -> Self {
        let n = if filter.is_some() { l.node_count() } else { 0 };
        Self {
            l,
            filter,
            scratch: std::cell::RefCell::new(vec![0.0; n]),
        }
    }
}

impl Operator<'_> {
    /// `y = A x`; returns the number of products with `L`.
    fn apply(&self, x: &[f64], y: &mut [f64]) -> usize {
        let Some((d, c, e)) = self.filter else {
            self.l.apply(x, y);
            return 1;
        };
        // y_0 = x, y_1 = (c x - L x) / e, y_{j+1} = 2 (c y_j - L y_j) / e - y_{j-1}: each step
        // one fused pass that overwrites y_{j-1} with y_{j+1}. The two vectors alternate between
        // `y` and the scratch, starting (by the parity of `d`) so that y_d lands in `y`.
        let mut scratch = self.scratch.borrow_mut();
        let (mut prev, mut cur): (&mut [f64], &mut [f64]) = if d % 2 == 1 {
            (&mut scratch[..], y)
        } else {
            (y, &mut scratch[..])
        };
        prev.copy_from_slice(x);
        self.l.update(x, cur, |lx, xr, _| (c * xr - lx) / e);
        for _ in 1..d {
            self.l
                .update(cur, prev, |lx, xr, pr| 2.0 * (c * xr - lx) / e - pr);
            std::mem::swap(&mut prev, &mut cur);
        }
        d
    }

    /// Whether the wanted end is the top of the operator's spectrum.
    fn wants_largest(&self) -> bool {
        self.filter.is_some()
    }
}

/// The outcome of one thick-restart run.
struct Run {
    vectors: Basis,
    matvecs: usize,
    /// The `k` wanted Ritz values of the operator (`A`), in wanted order.
    ritz: Vec<f64>,
    /// `max theta_i + |beta s_{m,i}|` over the Ritz pairs: the Ritz value plus its residual,
    /// an estimate of the top of the spectrum from above (Zhou and Saad's bound estimator).
    upper: f64,
}

/// The `k` smallest eigenpairs of the symmetric plant matrix `L`.
pub fn smallest_symmetric(
    plant: &SparsePlant,
    k: usize,
    params: &LanczosParams,
) -> Result<SymmetricModes, SparseError> {
    let n = plant.node_count();
    let l = plant;
    if !plant.is_symmetric() {
        return Err(SparseError::Unsupported {
            reason: "Lanczos needs a symmetric L; use the shift-invert Arnoldi path for directed networks".into(),
        });
    }
    if k == 0 || k > n {
        return Err(SparseError::NoSuchMode { index: k, modes: n });
    }
    let scale = plant.scale().max(f64::MIN_POSITIVE);
    let m = params
        .basis
        .unwrap_or((4 * k + 16).max(k + 32))
        .clamp((k + 2).min(n), n);
    let mut rng = Rng::seed_from_u64(params.seed);
    let mut start: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let plain = Operator::new(l, None);
    let filtered = params.filter_degree > 1 && n >= params.filter_min_nodes && m < n;
    let mut space = Space::new(n, m)?;
    let mut matvecs = 0;
    let run = if filtered {
        // One plain cycle bounds the wanted eigenvalues from above (Cauchy interlacing).
        let probe = thick_restart(
            &plain,
            &start,
            k,
            &mut space,
            params,
            scale,
            Some(m),
            &mut rng,
        )?;
        matvecs += probe.matvecs;
        // a just above the k-th Ritz value, which bounds the k-th eigenvalue from above: the
        // tighter a, the more the filter separates the wanted modes from the ones above them.
        // (It once sat at the (k+3)-th Ritz value: at 10^5 nodes 20-30% more products on WS,
        // ER and grid networks, as many on BA.)
        let a = probe.ritz[k - 1] + 1e-3 * scale;
        // b must cover lambda_max: the probe's top Ritz value plus its residual does in practice
        // (see the module documentation for why an odd degree makes a miss harmless) and is far
        // tighter than the Gershgorin `scale` (10^6-node WS: 13.0 vs 22.2, 15% fewer products).
        let b = probe.upper.min(scale) * 1.01;
        if a >= b {
            let run = thick_restart(&plain, &start, k, &mut space, params, scale, None, &mut rng)?;
            let total = matvecs + run.matvecs;
            return finish(plant, run, k, total, params, scale);
        }
        start = vec![0.0; n];
        for c in 0..k {
            crate::plant::axpy(1.0, probe.vectors.column(c), &mut start);
        }
        let op = Operator::new(
            l,
            // An even degree is raised by one (see the module documentation).
            Some((params.filter_degree | 1, 0.5 * (a + b), 0.5 * (b - a))),
        );
        let run = thick_restart(&op, &start, k, &mut space, params, scale, None, &mut rng)?;
        matvecs += run.matvecs;
        run
    } else {
        let run = thick_restart(&plain, &start, k, &mut space, params, scale, None, &mut rng)?;
        matvecs += run.matvecs;
        run
    };
    finish(plant, run, k, matvecs, params, scale)
}

/// Rayleigh quotients, true residuals and the convergence verdict for the wanted Ritz vectors.
fn finish(
    plant: &SparsePlant,
    run: Run,
    k: usize,
    matvecs: usize,
    params: &LanczosParams,
    scale: f64,
) -> Result<SymmetricModes, SparseError> {
    let n = plant.node_count();
    let (mut values, vectors, residuals) = rayleigh(plant, &run.vectors, k, scale);
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    for (rank, &i) in order.iter().enumerate() {
        if residuals[i] > params.goal(rank, k) * 10.0 {
            return Err(SparseError::NotConverged {
                what: "thick-restart Lanczos",
                iterations: matvecs,
                residual: residuals[i],
            });
        }
    }
    let sorted = DMatrix::from_fn(n, k, |r, c| vectors[(r, order[c])]);
    let res: Vec<f64> = order.iter().map(|&i| residuals[i]).collect();
    values = order.iter().map(|&i| values[i]).collect();
    Ok(SymmetricModes {
        values,
        vectors: sorted,
        // Window modes that met the full tolerance anyway count as accurate.
        accurate: res
            .iter()
            .take_while(|&&r| r <= params.tolerance * 10.0)
            .count()
            .max(params.accurate.unwrap_or(k).min(k)),
        residuals: res,
        matvecs: matvecs + k,
    })
}

/// `(v^T L v, v, ||L v - theta v|| / scale)` for the first `k` columns.
fn rayleigh(
    plant: &SparsePlant,
    vectors: &Basis,
    k: usize,
    scale: f64,
) -> (Vec<f64>, DMatrix<f64>, Vec<f64>) {
    let n = plant.node_count();
    let mut out = DMatrix::<f64>::zeros(n, k);
    let mut values = Vec::with_capacity(k);
    let mut residuals = Vec::with_capacity(k);
    let mut lv = vec![0.0; n];
    for c in 0..k {
        let mut v = vectors.column(c).to_vec();
        let s = norm(&v);
        v.iter_mut().for_each(|x| *x /= s);
        plant.apply(&v, &mut lv);
        let theta = crate::plant::dot(&v, &lv);
        let r = lv
            .iter()
            .zip(&v)
            .map(|(a, b)| (a - theta * b).powi(2))
            .sum::<f64>()
            .sqrt();
        values.push(theta);
        residuals.push(r / scale);
        out.column_mut(c).copy_from_slice(&v);
    }
    (values, out, residuals)
}

/// The basis of at most `m` vectors (restarts recombine it in place), allocated once for an
/// eigenproblem and reused by each of its runs (the probe, then the filtered run): at 10^7
/// nodes it is 3 GB, and the first touch of a fresh one is 730 000 page faults.
struct Space {
    basis: Basis,
    m: usize,
}

impl Space {
    fn new(n: usize, m: usize) -> Result<Self, SparseError> {
        Ok(Self {
            basis: Basis::with_capacity(n, m + 1, "the Lanczos basis")?,
            m,
        })
    }
}

/// Thick-restart Lanczos on `op` from `start` in `space`: the `k` wanted Ritz vectors. With
/// `cycle_limit`, stop after that many steps (one cycle) whatever the convergence.
#[allow(clippy::too_many_arguments)]
fn thick_restart(
    op: &Operator<'_>,
    start: &[f64],
    k: usize,
    space: &mut Space,
    params: &LanczosParams,
    scale: f64,
    cycle_limit: Option<usize>,
    rng: &mut Rng,
) -> Result<Run, SparseError> {
    let n = start.len();
    let m = space.m;
    let keep = (k + (m - k) / 2).min(m - 1);
    let Space { basis, .. } = space;
    basis.clear();
    let mut v = start.to_vec();
    let s = norm(&v);
    v.iter_mut().for_each(|x| *x /= s);
    basis.push(&v);
    let mut t = DMatrix::<f64>::zeros(m, m);
    let mut matvecs = 0;
    let mut w = vec![0.0; n];
    let mut candidate: Vec<f64> = Vec::new();
    let mut lv = vec![0.0; n];
    let l = op.l;
    loop {
        let mut j = basis.len() - 1;
        let beta = loop {
            matvecs += op.apply(basis.column(j), &mut w);
            let (h, mut beta) = basis.orthogonalize(&mut w);
            for (i, &x) in h.iter().enumerate() {
                t[(i, j)] = x;
                t[(j, i)] = x;
            }
            if beta <= 1e-14 * h.iter().map(|x| x.abs()).fold(scale, f64::max) {
                // Invariant subspace: continue with a fresh random direction.
                for x in w.iter_mut() {
                    *x = rng.uniform(-1.0, 1.0);
                }
                let (_, s) = basis.orthogonalize(&mut w);
                w.iter_mut().for_each(|x| *x /= s);
                beta = 0.0;
            } else {
                w.iter_mut().for_each(|x| *x /= beta);
            }
            if j + 1 == m || j + 1 == n {
                break beta;
            }
            basis.push(&w);
            j += 1;
        };
        let size = basis.len();
        // The small tridiagonal's eigenpairs (nalgebra's implicit QL, as before the Backend).
        let eig = Nalgebra.symmetric_eigen(&t.view((0, 0), (size, size)).into_owned(), true)?;
        let vectors = eig
            .vectors
            .as_ref()
            .ok_or_else(|| SparseError::Unsupported {
                reason: "the Lanczos tridiagonal's eigenvectors were not returned".into(),
            })?;
        let mut order: Vec<usize> = (0..size).collect();
        if op.wants_largest() {
            order.sort_by(|&a, &b| eig.values[b].total_cmp(&eig.values[a]));
        } else {
            order.sort_by(|&a, &b| eig.values[a].total_cmp(&eig.values[b]));
        }
        let coefficients = |count: usize| -> Vec<f64> {
            order[..count]
                .iter()
                .flat_map(|&c| vectors.column(c).iter().copied().collect::<Vec<_>>())
                .collect()
        };
        let ritz: Vec<f64> = order.iter().map(|&c| eig.values[c]).collect();
        let done = if cycle_limit.is_some() || size == n {
            true
        } else if op.wants_largest() {
            // Judge on the true residual with respect to L.
            basis.combine_into(&coefficients(k), k, &mut candidate);
            let plant_scale = scale;
            let mut ok = true;
            for c in 0..k {
                let v = &candidate[c * n..(c + 1) * n];
                l.apply(v, &mut lv);
                let theta = crate::plant::dot(v, &lv);
                let r: f64 = lv
                    .iter()
                    .zip(v)
                    .map(|(a, b)| (a - theta * b).powi(2))
                    .sum::<f64>()
                    .sqrt();
                if r > params.goal(c, k) * plant_scale {
                    ok = false;
                    break;
                }
            }
            matvecs += k;
            ok
        } else {
            order[..k].iter().enumerate().all(|(rank, &c)| {
                (beta * vectors[(size - 1, c)]).abs() <= params.goal(rank, k) * scale
            })
        };
        if done {
            let count = k.min(size);
            let upper = (0..size)
                .map(|c| eig.values[c] + (beta * vectors[(size - 1, c)]).abs())
                .fold(f64::NEG_INFINITY, f64::max);
            return Ok(Run {
                vectors: basis.combine(&coefficients(count), count, k),
                matvecs,
                ritz,
                upper,
            });
        }
        obsblock_graph::progress::report(|| {
            let converged = order[..k]
                .iter()
                .enumerate()
                .filter(|&(rank, &c)| {
                    (beta * vectors[(size - 1, c)]).abs() <= params.goal(rank, k) * scale
                })
                .count();
            format!("Lanczos: {matvecs} products, {converged} of {k} modes converged")
        });
        if matvecs >= params.max_matvecs {
            return Err(SparseError::NotConverged {
                what: "thick-restart Lanczos",
                iterations: matvecs,
                residual: order[..k]
                    .iter()
                    .map(|&c| (beta * vectors[(size - 1, c)]).abs() / scale)
                    .fold(0.0, f64::max),
            });
        }
        // Thick restart: keep the wanted `keep` Ritz vectors and the residual direction.
        basis.recombine(&coefficients(keep), keep);
        basis.push(&w);
        t.fill(0.0);
        for (i, &c) in order[..keep].iter().enumerate() {
            t[(i, i)] = eig.values[c];
        }
    }
}
