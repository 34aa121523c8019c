//! [`Modes`]: the eigenpairs a design works with, whether an engine computed all of them (the
//! dense [`Spectrum`](crate::Spectrum)) or the slowest few (the sparse engine's modes), and the
//! automatic choices both engines make from them with one rule each:
//!
//! * [`slowest_nontrivial`]: the default blocked mode, the slowest simple mode that is not the
//!   consensus mode 0;
//! * [`lambda_d_window`] and [`search_lambda_d`]: the automatic `Lambda_D` of Algorithm 1, the
//!   best-conditioned admissible set among the slowest modes.
//!
//! Indices are positions in the ascending order of both engines: by real part, then imaginary
//! part descending, so a conjugate pair is adjacent with its positive member first.

use nalgebra::DVector;
use obsblock_linalg::C64;

/// Eigenpairs of `L` in ascending order, each with right and left eigenvectors.
pub trait Modes {
    /// Number of modes held.
    fn len(&self) -> usize;
    /// Eigenvalue `i`.
    fn value(&self, i: usize) -> C64;
    /// Right eigenvector `v_i` (unit norm).
    fn right_vector(&self, i: usize) -> DVector<C64>;
    /// Left eigenvector `w_i` (unit norm).
    fn left_vector(&self, i: usize) -> DVector<C64>;
    /// Whether eigenvalue `i` is real (exactly, as symmetric and real-Schur solvers give).
    fn is_real(&self, i: usize) -> bool;
    /// A lower bound on the distance from eigenvalue `i` to every other eigenvalue held
    /// ([`Modes::gap`] for an exact spectrum; less the residual bounds for computed modes).
    /// `scale` is the plant's `max(||L||_1, ||L||_inf)`.
    fn separation(&self, i: usize, scale: f64) -> f64 {
        let _ = scale;
        self.gap(i)
    }

    /// Whether no mode is held (never, for a valid plant).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Distance from eigenvalue `i` to the nearest other eigenvalue held.
    fn gap(&self, i: usize) -> f64 {
        let z = self.value(i);
        (0..self.len())
            .filter(|&j| j != i)
            .map(|j| (self.value(j) - z).norm())
            .fold(f64::INFINITY, f64::min)
    }

    /// Index of the eigenvalue nearest to `target` (the first of equals).
    fn nearest(&self, target: C64) -> usize {
        let mut best = 0;
        for i in 1..self.len() {
            if (self.value(i) - target).norm() < (self.value(best) - target).norm() {
                best = i;
            }
        }
        best
    }

    /// Index of the complex conjugate of eigenvalue `i` (`None` when `i` is real).
    fn conjugate_of(&self, i: usize) -> Option<usize> {
        if self.is_real(i) {
            return None;
        }
        let target = self.value(i).conj();
        (0..self.len()).filter(|&j| j != i).min_by(|&a, &b| {
            (self.value(a) - target)
                .norm()
                .total_cmp(&(self.value(b) - target).norm())
        })
    }
}

/// The default blocked mode: the first of the leading `usable` modes that is simple (separated
/// from every other by at least `tolerance`), not the consensus mode (`|lambda| >= tolerance`),
/// and, for a conjugate pair, the member with positive imaginary part. `usable` is how many
/// leading modes have a known gap: all of an exact spectrum; all but the last of a computed
/// window, whose next neighbour is unknown. `None` when no leading mode qualifies.
pub fn slowest_nontrivial(
    modes: &dyn Modes,
    usable: usize,
    tolerance: f64,
    scale: f64,
) -> Option<usize> {
    (0..usable.min(modes.len())).find(|&i| is_simple_nontrivial(modes, i, tolerance, scale))
}

/// Whether mode `i` may be blocked by a default rule (the default mode, the candidates of the
/// least-gain set): simple (separated from every other by at least `tolerance`), not the
/// consensus mode (`|lambda| >= tolerance`), and, for a conjugate pair, the member with
/// positive imaginary part.
pub fn is_simple_nontrivial(modes: &dyn Modes, i: usize, tolerance: f64, scale: f64) -> bool {
    let z = modes.value(i);
    z.norm() >= tolerance && z.im >= 0.0 && modes.separation(i, scale) >= tolerance
}

/// Modes beyond those `Lambda_D` must hold that the automatic choice may use.
pub const LAMBDA_D_EXTRA: usize = 3;

/// How many of the slowest modes the automatic `Lambda_D` chooses from, for blocked mode `p`
/// (0-based; with several blocked modes the largest of their indices) and `h` sensors:
/// `max(p + 2, h) + LAMBDA_D_EXTRA` (`p + 2` leaves room for the conjugate of a complex
/// `lambda_p`). Both engines choose from exactly these modes.
pub fn lambda_d_window(p: usize, h: usize) -> usize {
    (p + 2).max(h) + LAMBDA_D_EXTRA
}

/// A candidate member of `Lambda_D`: a real eigenvalue or a conjugate pair (indices).
pub type Unit = Vec<usize>;

/// The outcome of [`search_lambda_d`]: admissible sets with their reciprocal condition numbers,
/// best first; whether every admissible set was tried; how many were evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct LambdaDSearch {
    /// Admissible sets (sorted indices) with `1 / cond(C_O V_h)`, best conditioned first. Only
    /// the final pick when the search was greedy.
    pub ranked: Vec<(Vec<usize>, f64)>,
    /// Whether every admissible set was evaluated.
    pub exhaustive: bool,
    /// How many sets were evaluated.
    pub evaluated: usize,
}

/// Simple modes among the first `window` (other than `core`), as real singletons and
/// conjugate pairs, a pair only when both members lie in the window.
pub fn candidate_units(
    modes: &dyn Modes,
    core: &[usize],
    window: usize,
    tolerance: f64,
    scale: f64,
) -> Vec<Unit> {
    let window = window.min(modes.len());
    let mut units = Vec::new();
    for i in 0..window {
        if core.contains(&i) || modes.separation(i, scale) < tolerance {
            continue;
        }
        match modes.conjugate_of(i) {
            None => units.push(vec![i]),
            Some(j) if j > i && j < window && !core.contains(&j) => units.push(vec![i, j]),
            Some(_) => {}
        }
    }
    units
}

/// The best-conditioned admissible `Lambda_D` of `h` members containing `core`, from `units`:
/// every combination when there are at most `limit`, otherwise greedily one unit at a time
/// (never taking a unit that leaves the rest unfillable). `rcond` gives `1 / cond(C_O V_h)` of a
/// candidate set (sorted indices).
pub fn search_lambda_d<E>(
    core: &[usize],
    units: &[Unit],
    h: usize,
    limit: usize,
    rcond: &mut dyn FnMut(&[usize]) -> Result<f64, E>,
) -> Result<LambdaDSearch, E> {
    let need = h.saturating_sub(core.len());
    let mut combos = Vec::new();
    if enumerate_fills(units, need, limit, &mut combos) {
        let mut ranked = Vec::with_capacity(combos.len());
        for combo in &combos {
            let mut set = core.to_vec();
            set.extend(combo.iter().flat_map(|&u| units[u].iter().copied()));
            set.sort_unstable();
            let r = rcond(&set)?;
            ranked.push((set, r));
        }
        // Stable: among equals the first enumerated (slowest modes) wins.
        ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
        let evaluated = ranked.len();
        return Ok(LambdaDSearch {
            ranked,
            exhaustive: true,
            evaluated,
        });
    }
    let mut set = core.to_vec();
    let mut used = vec![false; units.len()];
    let mut evaluated = 0;
    while set.len() < h {
        let mut best: Option<(usize, f64)> = None;
        for u in 0..units.len() {
            if used[u] || !can_complete(units, &used, u, h - set.len()) {
                continue;
            }
            let mut trial = set.clone();
            trial.extend(units[u].iter().copied());
            trial.sort_unstable();
            let r = rcond(&trial)?;
            evaluated += 1;
            if best.is_none_or(|(_, b)| r > b) {
                best = Some((u, r));
            }
        }
        let Some((u, _)) = best else {
            return Ok(LambdaDSearch {
                ranked: Vec::new(),
                exhaustive: false,
                evaluated,
            });
        };
        used[u] = true;
        set.extend(units[u].iter().copied());
    }
    set.sort_unstable();
    let r = rcond(&set)?;
    Ok(LambdaDSearch {
        ranked: vec![(set, r)],
        exhaustive: false,
        evaluated,
    })
}

/// All combinations of units (by index) whose sizes add up to `need`; false when more than `limit`.
fn enumerate_fills(units: &[Unit], need: usize, limit: usize, out: &mut Vec<Vec<usize>>) -> bool {
    fn go(
        units: &[Unit],
        start: usize,
        need: usize,
        cur: &mut Vec<usize>,
        out: &mut Vec<Vec<usize>>,
        limit: usize,
    ) -> bool {
        if need == 0 {
            out.push(cur.clone());
            return out.len() <= limit;
        }
        for u in start..units.len() {
            if units[u].len() <= need {
                cur.push(u);
                let ok = go(units, u + 1, need - units[u].len(), cur, out, limit);
                cur.pop();
                if !ok {
                    return false;
                }
            }
        }
        true
    }
    go(units, 0, need, &mut Vec::new(), out, limit)
}

/// Whether taking `units[u]` still leaves a way to fill the remaining `need` slots from the
/// unused units (real modes count one, conjugate pairs two, never split): a greedy choice must
/// not take a real mode when only pairs are left for an odd remainder.
fn can_complete(units: &[Unit], used: &[bool], u: usize, need: usize) -> bool {
    let Some(rest) = need.checked_sub(units[u].len()) else {
        return false;
    };
    let free = |size: usize| {
        units
            .iter()
            .zip(used)
            .enumerate()
            .filter(|&(i, (unit, &taken))| i != u && !taken && unit.len() == size)
            .count()
    };
    let (reals, pairs) = (free(1), free(2));
    (0..=reals.min(rest)).any(|a| (rest - a) % 2 == 0 && (rest - a) / 2 <= pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_greedy_pick_keeps_lambda_d_fillable() {
        // A real mode and one pair; two slots left: only the pair completes them.
        let units = vec![vec![0], vec![1, 2]];
        assert!(!can_complete(&units, &[false, false], 0, 2));
        assert!(can_complete(&units, &[false, false], 1, 2));
        // Three slots, a real mode and two pairs: either first pick leaves a way.
        let units = vec![vec![0], vec![1, 2], vec![3, 4]];
        assert!(can_complete(&units, &[false; 3], 0, 3));
        assert!(can_complete(&units, &[false; 3], 1, 3));
        // A pair cannot fill one slot, and a used unit does not count.
        assert!(!can_complete(&units, &[false; 3], 1, 1));
        assert!(!can_complete(&units, &[true, false, false], 1, 3));
    }

    #[test]
    fn exhaustive_search_ranks_best_first_and_greedy_agrees_on_a_clear_winner() {
        let units = vec![vec![1], vec![2], vec![3]];
        let score = |set: &[usize]| -> Result<f64, ()> { Ok(set.iter().sum::<usize>() as f64) };
        let all = search_lambda_d(&[0], &units, 3, 100, &mut { score }).unwrap();
        assert!(all.exhaustive);
        assert_eq!(all.evaluated, 3);
        assert_eq!(all.ranked[0].0, vec![0, 2, 3]);
        let greedy = search_lambda_d(&[0], &units, 3, 1, &mut { score }).unwrap();
        assert!(!greedy.exhaustive);
        assert_eq!(greedy.ranked, vec![(vec![0, 2, 3], 5.0)]);
    }
}
