//! Design for robustness: the `h` in `null(N4)` whose state feedback leaks least under
//! edge-weight error ([`Leak::worst_case_leak`]), when `dim null(N4) > 1` (issue 15).
//!
//! The worst-case leak of `h` has no closed form (the gain, the closed-loop eigenvector and the
//! adjoint solutions all move with `h`), so it is searched: `h = K y` over an orthonormal basis
//! `K` of `null(N4)` (real for a real mode, so real designs stay real), `y` real (`d`
//! coordinates) or complex (`2 d`): first the two rules' directions ([`DirectionRule`]) and
//! [`SCREENED`] per coordinate of fixed pseudo-random directions (the leak has several local
//! minima on the sphere), then a pattern search from each of the [`STARTS`] best of them
//! ([`pattern_search`]), [`LEAST_LEAK_EVALUATIONS`] leaks in all. The leak does not depend on the scale (or, for a
//! pair, the phase) of `h`. Each evaluation is one [`Leak::compute`], `O(n^3)`. The result is
//! never worse than either rule's direction: a local minimum, not a certified global one.

use nalgebra::{DMatrix, DVector};
use obsblock_graph::Network;
use obsblock_linalg::{Backend, C64};

use crate::{
    DesignError, DirectionProblem, DirectionRule, Leak, Modes, NullSpaceStep, Plant, Spectrum,
    low_rank_factors,
};

/// At most this many leak evaluations in one search.
pub const LEAST_LEAK_EVALUATIONS: usize = 200;

/// Pseudo-random directions screened per search coordinate before the local searches.
pub const SCREENED: usize = 8;

/// Local searches run from this many of the best screened directions.
pub const STARTS: usize = 3;

/// The search stops when its step is below this fraction of `||y||`.
pub const STEP_FLOOR: f64 = 1e-3;

/// The direction of least worst-case leak and what the search saw.
#[derive(Debug, Clone)]
pub struct LeastLeak {
    /// The null-space step with that direction.
    pub step: NullSpaceStep,
    /// Worst-case leak of the state feedback with `vhat` closest to `v_p`.
    pub closest_to_mode: f64,
    /// The same with the least-gain `h`.
    pub least_gain: f64,
    /// The same with the chosen `h` (at most both of the above).
    pub least_leak: f64,
    /// `||F2||_F` with the chosen `h`.
    pub gain: f64,
    /// Leak evaluations spent.
    pub evaluations: usize,
}

/// The least-leak direction for mode `p` of `spectrum`, starting from `step` (any rule's step
/// of that mode: only its basis is used) on `network`, the network whose Laplacian is the plant's.
///
/// # Errors
/// [`DesignError::InvalidPlant`] when `dim null(N4) = 1` (no freedom) or no candidate direction
/// gives a gain whose leak can be computed; as [`Leak::compute`] for the rules' directions.
pub fn least_leak_direction<B: Backend>(
    backend: &B,
    network: &Network,
    plant: &Plant,
    spectrum: &Spectrum,
    p: usize,
    step: &NullSpaceStep,
) -> Result<LeastLeak, DesignError> {
    if step.freedom() < 2 {
        return Err(DesignError::InvalidPlant {
            reason: format!(
                "the least-leak direction needs a choice of h: dim null(N4) is {} for this mode",
                step.freedom()
            ),
        });
    }
    let real = spectrum.is_real(p);
    let (v, w) = (spectrum.right_vector(p), spectrum.left_vector(p));
    let problem = DirectionProblem {
        n1: &step.n1,
        n2: &step.n2,
        blocking_basis: &step.blocking_basis,
        lambda: step.lambda,
        v_p: &v,
        w_p: &w,
        real,
    };
    let basis = search_basis(&step.blocking_basis, real);
    let evaluations = std::cell::Cell::new(0);
    // The worst-case leak and gain norm of h.
    let leak_of = |h: &DVector<C64>| -> Result<(f64, f64), DesignError> {
        evaluations.set(evaluations.get() + 1);
        let candidate = step.with_direction(plant, h);
        let (left, right) = low_rank_factors(&w, &candidate.vhat, &candidate.g, step.lambda, real)?;
        let f2 = &left * &right;
        let leak = Leak::compute(
            backend,
            network,
            plant,
            &f2,
            (step.lambda, &candidate.vhat),
            0,
        )?;
        Ok((leak.worst_case_leak, f2.norm()))
    };
    let closest = problem.choose(DirectionRule::ClosestToMode)?.h;
    let least = problem.choose(DirectionRule::LeastGain)?.h;
    let (closest_leak, closest_gain) = leak_of(&closest)?;
    let (least_gain_leak, least_gain_gain) = leak_of(&least)?;
    let (start, mut best) = if least_gain_leak < closest_leak {
        (&least, (least_gain_leak, least_gain_gain))
    } else {
        (&closest, (closest_leak, closest_gain))
    };
    let first = coordinates(&basis, start, real);
    let scale = norm(&first);
    // Screen: the rules' best and pseudo-random directions, ranked by leak.
    let mut rng = obsblock_graph::Rng::seed_from_u64(0x1EA4);
    let mut starts = vec![(best, first.clone())];
    // At most half the budget screens (a wide null space would otherwise overrun it).
    for _ in 0..(SCREENED * first.len()).min(LEAST_LEAK_EVALUATIONS / 2) {
        let trial: Vec<f64> = (0..first.len())
            .map(|_| scale * rng.uniform(-1.0, 1.0))
            .collect();
        if let Ok(found) = leak_of(&direction(&basis, &trial, real))
            && found.0.is_finite()
        {
            starts.push((found, trial));
        }
    }
    starts.sort_by(|a, b| a.0.0.total_cmp(&b.0.0));
    let starts = apart(starts);
    // A pattern search from each of the best few, sharing what is left of the budget.
    let mut y = first;
    let count = starts.len();
    for (k, (from, at)) in starts.into_iter().enumerate() {
        let budget = (LEAST_LEAK_EVALUATIONS.saturating_sub(evaluations.get())) / (count - k);
        let evaluate = |y: &[f64]| {
            leak_of(&direction(&basis, y, real))
                .ok()
                .filter(|found| found.0.is_finite())
        };
        let (local, value) = pattern_search(at, from, budget, &evaluate);
        if value.0 < best.0 || k == 0 {
            (y, best) = (local, value);
        }
    }
    let h = direction(&basis, &y, real);
    Ok(LeastLeak {
        step: step.with_direction(plant, &h),
        closest_to_mode: closest_leak,
        least_gain: least_gain_leak,
        least_leak: best.0,
        gain: best.1,
        evaluations: evaluations.get(),
    })
}

/// An orthonormal basis of `null(N4)` to search in: `K` itself for a pair; for a real mode a
/// real one (Gram–Schmidt on the real and imaginary parts of `K`'s columns), since a complex
/// `svd` may mix the real null vectors with complex phases.
fn search_basis(k: &DMatrix<C64>, real: bool) -> DMatrix<C64> {
    if !real {
        return k.clone();
    }
    let d = k.ncols();
    let mut columns: Vec<DVector<f64>> = Vec::with_capacity(d);
    let candidates = (0..d).flat_map(|j| {
        [
            k.column(j).map(|z| z.re).into_owned(),
            k.column(j).map(|z| z.im).into_owned(),
        ]
    });
    for mut c in candidates {
        for _pass in 0..2 {
            for q in &columns {
                c -= q * q.dot(&c);
            }
        }
        if c.norm() > 1e-8 && columns.len() < d {
            columns.push(c.unscale(c.norm()));
        }
    }
    DMatrix::from_fn(k.nrows(), columns.len(), |r, c| {
        C64::new(columns[c][r], 0.0)
    })
}

/// The real coordinates of `h` in `basis`: `Re(K^H h)` for a real mode (`h` real), real and
/// imaginary parts of `K^H h` for a pair.
fn coordinates(basis: &DMatrix<C64>, h: &DVector<C64>, real: bool) -> Vec<f64> {
    let y = basis.adjoint() * h;
    if real {
        y.iter().map(|z| z.re).collect()
    } else {
        y.iter()
            .map(|z| z.re)
            .chain(y.iter().map(|z| z.im))
            .collect()
    }
}

/// `h = K y` from real coordinates (see [`coordinates`]).
fn direction(basis: &DMatrix<C64>, y: &[f64], real: bool) -> DVector<C64> {
    let d = basis.ncols();
    let coefficient = |j: usize| {
        if real {
            C64::new(y[j], 0.0)
        } else {
            C64::new(y[j], y[d + j])
        }
    };
    basis * DVector::from_fn(d, |j, _| coefficient(j))
}

/// The best [`STARTS`] of the ranked `starts`, each at least [`APART`] from the ones before it
/// (`1 - |cos|` of their angle: `y` and `-y` are the same direction), so the local searches
/// explore different basins.
fn apart(starts: Vec<((f64, f64), Vec<f64>)>) -> Vec<((f64, f64), Vec<f64>)> {
    let cos = |a: &[f64], b: &[f64]| {
        a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>()
            / (norm(a) * norm(b)).max(f64::MIN_POSITIVE)
    };
    let mut chosen: Vec<((f64, f64), Vec<f64>)> = Vec::new();
    for start in starts {
        if chosen.len() < STARTS
            && chosen
                .iter()
                .all(|c| 1.0 - cos(&c.1, &start.1).abs() > APART)
        {
            chosen.push(start);
        }
    }
    chosen
}

/// How far apart (`1 - |cos|`) the starts of the local searches are at least.
const APART: f64 = 0.1;

/// A direction's worst-case leak and `||F2||_F`.
type LeakAndGain = (f64, f64);

/// A pattern search from `y` (leak and gain `value`) with at most `budget` evaluations: try
/// `y + s u` for every move `u` of [`pattern`], keep any decrease, halve `s` after a sweep
/// without one, until `s` is below [`STEP_FLOOR`] of where it started.
fn pattern_search(
    mut y: Vec<f64>,
    mut value: (f64, f64),
    budget: usize,
    evaluate: &dyn Fn(&[f64]) -> Option<LeakAndGain>,
) -> (Vec<f64>, (f64, f64)) {
    let mut size = 0.25 * norm(&y);
    let floor = STEP_FLOOR * size;
    let mut spent = 0;
    while size > floor && spent < budget {
        let mut moved = false;
        for step in pattern(y.len()) {
            if spent >= budget {
                break;
            }
            spent += 1;
            let trial: Vec<f64> = y.iter().zip(&step).map(|(a, b)| a + size * b).collect();
            if let Some(found) = evaluate(&trial)
                && found.0 < value.0 * (1.0 - 1e-9)
            {
                (y, value, moved) = (trial, found, true);
            }
        }
        if !moved {
            size *= 0.5;
        }
    }
    (y, value)
}

/// The pattern search's moves: `+- e_i` and `+- e_i +- e_j` (`i < j`, scaled to unit length):
/// the diagonals let it leave the kinks of a worst case that is a maximum over rows.
fn pattern(dims: usize) -> Vec<Vec<f64>> {
    let unit = |pairs: &[(usize, f64)]| -> Vec<f64> {
        let mut v = vec![0.0; dims];
        let s = (pairs.len() as f64).sqrt();
        for &(i, x) in pairs {
            v[i] = x / s;
        }
        v
    };
    let mut moves = Vec::new();
    for i in 0..dims {
        for a in [1.0, -1.0] {
            moves.push(unit(&[(i, a)]));
        }
        for j in i + 1..dims {
            for (a, b) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                moves.push(unit(&[(i, a), (j, b)]));
            }
        }
    }
    moves
}

fn norm(y: &[f64]) -> f64 {
    y.iter().map(|x| x * x).sum::<f64>().sqrt()
}
