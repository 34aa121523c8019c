//! Requested pole sets: validation (finite, self-conjugate, multiplicity) and the matching of
//! computed eigenvalues to requested poles that every accuracy report is based on.
//!
//! Relative error of a pole `p` achieved as `z`: `|z - p| / max(|p|, floor)` where
//! `floor = 1e-3 * max(norm(A), max |p_j|)` (1 when both are zero). Poles much smaller than the
//! system's scale are thus measured against a thousandth of that scale, since no placement can
//! resolve them better than `eps * norm(A)`; every other pole is measured truly relatively.

use obsblock_linalg::C64;

use crate::PlaceError;

/// Poles whose imaginary part is below this many ulps of their modulus are taken as real.
const REAL_ULPS: f64 = 8.0;
/// A complex pole and its partner must be conjugate to this relative accuracy.
const CONJUGATE_TOL: f64 = 1e-10;
/// Poles equal to this relative accuracy count as one repeated pole.
const REPEAT_TOL: f64 = 1e-12;
/// Largest problem size for which the optimal (Hungarian) matching is used; greedy above.
pub(crate) const OPTIMAL_MATCHING_LIMIT: usize = 64;

/// Validate a requested pole set and put it in placement order: conjugate partners adjacent,
/// positive imaginary part first, exact conjugates, real poles with zero imaginary part.
pub(crate) fn normalize(poles: &[C64]) -> Result<Vec<C64>, PlaceError> {
    for (i, p) in poles.iter().enumerate() {
        if !(p.re.is_finite() && p.im.is_finite()) {
            return Err(PlaceError::NonFinitePole { index: i + 1 });
        }
    }
    let mut used = vec![false; poles.len()];
    let mut out = Vec::with_capacity(poles.len());
    for i in 0..poles.len() {
        if used[i] {
            continue;
        }
        let p = poles[i];
        if p.im.abs() <= REAL_ULPS * f64::EPSILON * p.norm() {
            used[i] = true;
            out.push(C64::new(p.re, 0.0));
            continue;
        }
        // Find the closest unused partner with the opposite sign of imaginary part.
        let target = p.conj();
        let partner = (0..poles.len())
            .filter(|&j| j != i && !used[j] && poles[j].im * p.im < 0.0)
            .min_by(|&a, &b| {
                (poles[a] - target)
                    .norm()
                    .total_cmp(&(poles[b] - target).norm())
            });
        match partner {
            Some(j) if (poles[j] - target).norm() <= CONJUGATE_TOL * p.norm().max(1.0) => {
                used[i] = true;
                used[j] = true;
                let upper = if p.im > 0.0 { p } else { p.conj() };
                out.push(upper);
                out.push(upper.conj());
            }
            _ => return Err(PlaceError::NotSelfConjugate { pole: p }),
        }
    }
    Ok(out)
}

/// The largest number of times one pole is repeated, with that pole.
pub(crate) fn max_multiplicity(poles: &[C64]) -> (usize, C64) {
    let mut best = (0, C64::new(0.0, 0.0));
    for (i, p) in poles.iter().enumerate() {
        let tol = REPEAT_TOL * p.norm().max(1.0);
        let count = poles[i..]
            .iter()
            .filter(|q| (**q - p).norm() <= tol)
            .count();
        if count > best.0 {
            best = (count, *p);
        }
    }
    best
}

/// The pole-size floor of relative errors for a system of scale `norm_a` (see the module docs).
pub(crate) fn error_floor(norm_a: f64, poles: &[C64]) -> f64 {
    let s = poles.iter().map(|p| p.norm()).fold(norm_a, f64::max);
    if s > 0.0 { 1e-3 * s } else { 1.0 }
}

/// Relative error of pole `p` achieved as `z`, with the floor of [`error_floor`].
pub(crate) fn rel_error(p: C64, z: C64, floor: f64) -> f64 {
    (z - p).norm() / p.norm().max(floor)
}

/// Match computed eigenvalues to requested poles: `result[j]` is the index in `computed` of the
/// eigenvalue assigned to `requested[j]`. Minimises the sum of relative errors exactly (Hungarian
/// algorithm) up to [`OPTIMAL_MATCHING_LIMIT`] poles, greedily (closest pairs first) above.
/// `computed` must be at least as long as `requested`.
pub(crate) fn match_poles(requested: &[C64], computed: &[C64], floor: f64) -> Vec<usize> {
    let cost = |i: usize, j: usize| rel_error(requested[i], computed[j], floor);
    if requested.len() <= OPTIMAL_MATCHING_LIMIT {
        hungarian(requested.len(), computed.len(), cost)
    } else {
        greedy(requested.len(), computed.len(), cost)
    }
}

/// Match computed eigenvalues to `requested` and measure: the matched values (in the order of
/// `requested`) and the largest relative error.
pub(crate) fn matched(requested: &[C64], computed: &[C64], floor: f64) -> (Vec<C64>, f64) {
    let perm = match_poles(requested, computed, floor);
    let achieved: Vec<C64> = perm.iter().map(|&i| computed[i]).collect();
    let max = requested
        .iter()
        .zip(&achieved)
        .map(|(&p, &z)| rel_error(p, z, floor))
        .fold(0.0, f64::max);
    (achieved, max)
}

/// The eigenvalues of `m` (no vectors).
pub(crate) fn spectrum<B: obsblock_linalg::Backend>(
    backend: &B,
    m: &nalgebra::DMatrix<f64>,
) -> Result<Vec<C64>, obsblock_linalg::LinalgError> {
    Ok(backend
        .eigen(m, obsblock_linalg::EigenVectors::None)?
        .values
        .iter()
        .copied()
        .collect())
}

/// Minimum-cost assignment of `rows` rows to distinct columns out of `cols >= rows`
/// (shortest augmenting paths with potentials, O(rows^2 cols)).
fn hungarian(rows: usize, cols: usize, cost: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    // 1-based arrays with a virtual column 0, the classic formulation.
    let mut u = vec![0.0; rows + 1];
    let mut v = vec![0.0; cols + 1];
    let mut owner = vec![0usize; cols + 1]; // owner[col] = row (1-based), 0 = free
    let mut way = vec![0usize; cols + 1];
    for i in 1..=rows {
        owner[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; cols + 1];
        let mut used = vec![false; cols + 1];
        loop {
            used[j0] = true;
            let i0 = owner[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=cols {
                if !used[j] {
                    let cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=cols {
                if used[j] {
                    u[owner[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if owner[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            owner[j0] = owner[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut result = vec![0; rows];
    for j in 1..=cols {
        if owner[j] != 0 {
            result[owner[j] - 1] = j - 1;
        }
    }
    result
}

/// Closest pairs first.
fn greedy(rows: usize, cols: usize, cost: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    let mut pairs: Vec<(f64, usize, usize)> = (0..rows)
        .flat_map(|i| (0..cols).map(move |j| (i, j)))
        .map(|(i, j)| (cost(i, j), i, j))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut result = vec![usize::MAX; rows];
    let mut taken = vec![false; cols];
    let mut left = rows;
    for (_, i, j) in pairs {
        if left == 0 {
            break;
        }
        if result[i] == usize::MAX && !taken[j] {
            result[i] = j;
            taken[j] = true;
            left -= 1;
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> C64 {
        C64::new(re, im)
    }

    #[test]
    fn conjugate_pairs_are_ordered_and_exact() {
        let p = normalize(&[c(-1.0, -2.0), c(-3.0, 0.0), c(-1.0, 2.0 + 1e-13)]).unwrap();
        assert_eq!(p, vec![c(-1.0, 2.0), c(-1.0, -2.0), c(-3.0, 0.0)]);
    }

    #[test]
    fn lonely_complex_pole_is_rejected() {
        let e = normalize(&[c(-1.0, 2.0), c(-1.0, 0.0)]).unwrap_err();
        assert!(matches!(e, PlaceError::NotSelfConjugate { .. }), "{e}");
    }

    #[test]
    fn multiplicity_counts_repeats() {
        let (m, p) = max_multiplicity(&[c(-1.0, 0.0), c(-2.0, 0.0), c(-1.0, 0.0), c(-1.0, 0.0)]);
        assert_eq!((m, p), (3, c(-1.0, 0.0)));
    }

    #[test]
    fn hungarian_beats_greedy_on_a_crossing() {
        // Greedy takes the 0.0 pair first and is forced into a cost-10 pair; optimal pays 1 + 1.
        let cost = [[0.0, 1.0], [1.0, 10.0]];
        let h = hungarian(2, 2, |i, j| cost[i][j]);
        let g = greedy(2, 2, |i, j| cost[i][j]);
        let total = |m: &[usize]| m.iter().enumerate().map(|(i, &j)| cost[i][j]).sum::<f64>();
        assert_eq!(total(&h), 2.0);
        assert_eq!(total(&g), 10.0);
    }

    #[test]
    fn matching_pairs_each_pole_with_its_eigenvalue() {
        let req = [c(-1.0, 0.0), c(-2.0, 1.0), c(-2.0, -1.0)];
        let comp = [c(-2.0, -1.0 + 1e-9), c(-1.0 + 1e-9, 0.0), c(-2.0, 1.0)];
        assert_eq!(match_poles(&req, &comp, 1.0), vec![1, 2, 0]);
    }
}
