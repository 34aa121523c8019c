//! The least-gain choice of which modes to block (issue 14): among candidate modes, each with
//! its null-space step, the set of `k` whose joint gain `F2 = G (W^T Vhat)^{-1} W^T` has the
//! least `||F2||_F`. Single-mode gains do not add (the coupling of the `vhat_i` can make a pair
//! cost more than twice the sum of its members), so sets are ranked by their joint gain:
//! every `k`-subset when there are at most [`EXACT_SEARCH_LIMIT`] of them, else greedily (grow
//! the set one mode at a time, each time adding the mode whose joint gain is least). Each set
//! costs `O(k^2 n)`.

use obsblock_linalg::Backend;

use crate::{DesignError, ModeStep, Modes, factors_norm, several_modes_factors};

/// Up to this many `k`-subsets the search is exhaustive.
pub const EXACT_SEARCH_LIMIT: usize = 20_000;

/// How many sets a search reports: the chosen one and its runners-up.
pub const RANKED_SETS: usize = 5;

/// How the sets were searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchMethod {
    /// Every `k`-subset.
    Exact,
    /// One mode at a time (the runners-up are the other sets of the last step).
    Greedy,
}

impl SearchMethod {
    /// The name reports print (`exact`, `greedy`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Greedy => "greedy",
        }
    }
}

/// One set of modes and its joint gain.
#[derive(Debug, Clone, PartialEq)]
pub struct SetGain {
    /// Positions in the candidate list, ascending.
    pub members: Vec<usize>,
    /// `||F2||_F` of the gain blocking them all.
    pub gain: f64,
    /// Condition number of the coupling matrix `W^T Vhat`.
    pub coupling_condition: f64,
}

/// The outcome of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct LeastGainSets {
    /// Exhaustive or greedy.
    pub method: SearchMethod,
    /// How many sets were evaluated.
    pub evaluated: usize,
    /// The best sets, least gain first (at most [`RANKED_SETS`]).
    pub ranked: Vec<SetGain>,
}

/// Number of `k`-subsets of `m` (saturating).
pub fn subsets(m: usize, k: usize) -> usize {
    if k > m {
        return 0;
    }
    let k = k.min(m - k);
    (0..k).fold(1usize, |c, i| c.saturating_mul(m - i) / (i + 1))
}

/// The `k`-sets of `candidates` (each a mode of `modes` with its step) of least joint gain.
/// Sets whose gain cannot be formed (coupling singular) are skipped.
///
/// # Errors
/// [`DesignError::InvalidModes`] when `k` is zero or above the number of candidates, or when
/// no `k`-set can be blocked at once.
pub fn least_gain_sets<B: Backend>(
    backend: &B,
    modes: &dyn Modes,
    candidates: &[ModeStep<'_>],
    k: usize,
) -> Result<LeastGainSets, DesignError> {
    if k == 0 || k > candidates.len() {
        return Err(DesignError::InvalidModes {
            reason: format!(
                "cannot choose {k} modes among {} that can be blocked; ask for between 1 and {}",
                candidates.len(),
                candidates.len()
            ),
        });
    }
    let gain = |members: &[usize]| -> Option<SetGain> {
        let steps: Vec<ModeStep<'_>> = members.iter().map(|&c| candidates[c]).collect();
        let f = several_modes_factors(backend, modes, &steps).ok()?;
        Some(SetGain {
            members: members.to_vec(),
            gain: factors_norm(&f.left, &f.right),
            coupling_condition: f.coupling_condition,
        })
    };
    let m = candidates.len();
    let (method, evaluated, mut sets) = if subsets(m, k) <= EXACT_SEARCH_LIMIT {
        let mut sets = Vec::new();
        let mut members: Vec<usize> = (0..k).collect();
        let mut evaluated = 0;
        loop {
            evaluated += 1;
            sets.extend(gain(&members));
            // The next k-subset in lexicographic order.
            let Some(i) = (0..k).rev().find(|&i| members[i] < m - k + i) else {
                break;
            };
            members[i] += 1;
            for j in i + 1..k {
                members[j] = members[j - 1] + 1;
            }
        }
        (SearchMethod::Exact, evaluated, sets)
    } else {
        let mut chosen: Vec<usize> = Vec::new();
        let mut evaluated = 0;
        let mut last = Vec::new();
        for _step in 0..k {
            last = (0..m)
                .filter(|c| !chosen.contains(c))
                .filter_map(|c| {
                    evaluated += 1;
                    let mut members = chosen.clone();
                    members.push(c);
                    members.sort_unstable();
                    gain(&members)
                })
                .collect();
            let Some(best) = last.iter().min_by(|a, b| a.gain.total_cmp(&b.gain)) else {
                break;
            };
            chosen = best.members.clone();
        }
        (SearchMethod::Greedy, evaluated, last)
    };
    sets.sort_by(|a, b| a.gain.total_cmp(&b.gain));
    sets.truncate(RANKED_SETS);
    if sets.is_empty() || sets[0].members.len() != k {
        return Err(DesignError::InvalidModes {
            reason: format!(
                "no {k} of the {m} candidate modes can be blocked at once (every coupling matrix \
                 W^T Vhat is singular to working precision); ask for fewer modes"
            ),
        });
    }
    Ok(LeastGainSets {
        method,
        evaluated,
        ranked: sets,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subsets_count_and_saturate() {
        assert_eq!(subsets(5, 2), 10);
        assert_eq!(subsets(40, 4), 91_390);
        assert_eq!(subsets(3, 4), 0);
        assert_eq!(subsets(7, 0), 1);
        assert!(subsets(10_000, 5000) > EXACT_SEARCH_LIMIT);
    }
}
