//! What a dense computation will cost, estimated from sizes before anything is computed, and
//! the budget above which the pipeline refuses it ([`DENSE_FLOP_LIMIT`], raised by
//! `--dense-flop-limit`, `dense_flop_limit=` in Python).
//!
//! Every dense step is `O(n^3)`; the estimate is `c n^3` operations per step with `c` the
//! textbook count of the decomposition it runs (Golub and Van Loan), and for the observer-based
//! parts the count measured on this project's machine (their placement and separation checks
//! run several general eigendecompositions, one of `2n` states). Measured with faer on the 2-core
//! machine, whole runs do about `3.5e10` operations per second from `n = 1000`
//! ([`OPERATIONS_PER_SECOND`]); the estimate is meant to within a factor of two, enough to refuse
//! a run of many minutes before it starts.

use obsblock_observer::SEPARATION_CHECK_LIMIT;
use obsblock_observer::pbh::SVD_PBH_LIMIT;

use super::PipelineError;
use super::options::Approach;

/// Default budget of one dense computation, in estimated operations: about a minute on the
/// 2-core machine this project is measured on. `check` of a 6000-node undirected or a
/// 4000-node directed network, and every approach of a 2000-node one, fit.
pub const DENSE_FLOP_LIMIT: f64 = 2e12;

/// Operations per second of whole dense runs on the project's 2-core machine (faer, two
/// threads, `n >= 1000`): ws 2000 `check` 7.2e10 estimated in 1.96 s, directed er 2000 `check`
/// 2.4e11 in 6.9 s. Used only to say how long a refused run would take.
pub const OPERATIONS_PER_SECOND: f64 = 3.5e10;

/// Symmetric eigendecomposition with vectors (tridiagonal QR): `9 n^3`.
const SYMMETRIC_EIGEN: f64 = 9.0;
/// General eigendecomposition with left and right vectors (Hessenberg QR and back-substitution).
const GENERAL_EIGEN: f64 = 30.0;
/// General eigenvalues only (the closed-loop spectra of the verifications).
const EIGENVALUES: f64 = 10.0;
/// One observer (partial placement with its checks, and the `2n`-state separation spectrum):
/// 133 n^3 measured at n = 2000.
const OBSERVER: f64 = 140.0;
/// One local observer (its modal PBH test and partial placement, no separation check).
const LOCAL_OBSERVER: f64 = GENERAL_EIGEN + 60.0;
/// Exact propagation: one matrix exponential (Padé of degree 13 with scaling) and the
/// eigenvalues of the loop, per state cubed.
const PROPAGATION: f64 = 30.0 + EIGENVALUES;

/// An estimate, with the part that dominates it.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseCost {
    /// Estimated operations.
    pub flops: f64,
    /// What is estimated (for messages): "the dense design of 8000 nodes", ...
    pub what: String,
}

impl DenseCost {
    /// Refuse above `limit` operations, saying what would run and for about how long.
    pub(crate) fn within(self, limit: f64) -> Result<(), PipelineError> {
        if self.flops <= limit {
            return Ok(());
        }
        Err(PipelineError::TooCostly {
            what: self.what,
            flops: self.flops,
            limit,
        })
    }
}

fn cube(n: usize) -> f64 {
    (n as f64).powi(3)
}

/// The spectrum of `L`, which every dense step starts from.
fn spectrum(symmetric: bool) -> f64 {
    if symmetric {
        SYMMETRIC_EIGEN
    } else {
        GENERAL_EIGEN
    }
}

/// `obsblock check` of `n` nodes: the spectrum, and below the SVD limit its three PBH tests of
/// one `n x (n + m)` SVD per mode (`4 n^3` each).
pub(crate) fn check_cost(n: usize, symmetric: bool, feasibility_modes: usize) -> DenseCost {
    let svd_tests = if n <= SVD_PBH_LIMIT {
        3.0 * 4.0 * n as f64
    } else {
        0.0
    };
    // The feasibility map: two bordered LUs (2/3 n^3 each, complex ones cost 4x) per mode.
    let feasibility =
        feasibility_modes as f64 * 2.0 * (2.0 / 3.0) * if symmetric { 1.0 } else { 4.0 };
    DenseCost {
        flops: (spectrum(symmetric) + svd_tests + feasibility) * cube(n),
        what: format!("the check of {n} nodes (a dense eigendecomposition)"),
    }
}

/// A dense design of `n` nodes as `approach` asks, with the full observer or not and
/// `observers` local observers (distributed: one per actuator; 0 without).
pub(crate) fn design_cost(
    n: usize,
    symmetric: bool,
    approach: Approach,
    with_observer: bool,
    observers: usize,
    further_modes: usize,
    leak_jacobians: usize,
) -> DenseCost {
    let mut c = spectrum(symmetric);
    // Each leak Jacobian: a complex LU of the bordered closed loop (4 x 2/3 (n + 1)^3).
    c += leak_jacobians as f64 * 8.0 / 3.0;
    // Each further blocked mode: a bordered LU (2/3 n^3); its verification shares the
    // closed-loop spectrum of the one gain (`Verification::compute_each`).
    c += further_modes as f64 * 2.0 / 3.0;
    if approach.state() {
        c += EIGENVALUES;
    }
    if approach.output() {
        c += EIGENVALUES;
    }
    if with_observer {
        c += OBSERVER;
    }
    if observers > 0 {
        c += LOCAL_OBSERVER * observers as f64;
        let states = n * (observers + 1);
        if states <= SEPARATION_CHECK_LIMIT {
            c += EIGENVALUES * ((observers + 1) as f64).powi(3);
        }
    }
    DenseCost {
        flops: c * cube(n),
        what: format!("the dense design of {n} nodes"),
    }
}

/// Samples of the worst sample's simulated adversary view ([`super::robustness`]).
pub(crate) const VIEW_SAMPLES: usize = 200;

/// The Monte Carlo of `samples` perturbed closed loops of `n` nodes, each a general
/// eigendecomposition with right vectors, after the design (and the worst sample's two exact
/// runs, [`VIEW_SAMPLES`] samples each).
pub(crate) fn monte_carlo_cost(n: usize, samples: usize) -> DenseCost {
    let view = 2.0 * (PROPAGATION * cube(n) + 2.0 * (n * n) as f64 * VIEW_SAMPLES as f64);
    DenseCost {
        flops: GENERAL_EIGEN * samples as f64 * cube(n) + view,
        what: format!("the Monte Carlo of {samples} perturbed closed loops of {n} nodes"),
    }
}

/// Exact propagation of a closed loop of `states` states over `samples` samples (and its
/// adversary check, two more runs).
pub(crate) fn propagation_cost(states: usize, samples: usize) -> DenseCost {
    let s = states as f64;
    DenseCost {
        flops: PROPAGATION * s.powi(3) + 3.0 * 2.0 * s * s * samples as f64,
        what: format!("exact propagation of {states} states over {samples} samples"),
    }
}

/// A budget must be a positive number.
pub(crate) fn validate_limit(limit: f64) -> Result<(), PipelineError> {
    if limit.is_finite() && limit > 0.0 {
        return Ok(());
    }
    Err(PipelineError::bad_input(format!(
        "the dense operation limit must be a positive number, not {}",
        obsblock_linalg::format::real(limit)
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_budget_admits_what_it_documents() {
        // Above 200 nodes the feasibility map is empty unless asked for.
        assert!(check_cost(6000, true, 0).flops <= DENSE_FLOP_LIMIT);
        assert!(check_cost(4000, false, 0).flops <= DENSE_FLOP_LIMIT);
        assert!(check_cost(7999, true, 0).flops > DENSE_FLOP_LIMIT);
        assert!(check_cost(7999, false, 0).within(DENSE_FLOP_LIMIT).is_err());
    }

    #[test]
    fn small_checks_count_their_svd_tests_and_feasibility_map() {
        assert!(check_cost(200, false, 0).flops > 100.0 * cube(200));
        assert!(check_cost(201, false, 0).flops < 100.0 * cube(201));
        // Two bordered LUs per mode of the map.
        let base = check_cost(1000, true, 0).flops;
        let mapped = check_cost(1000, true, 30).flops;
        assert!((mapped - base - 30.0 * 4.0 / 3.0 * cube(1000)).abs() < 1.0);
    }
}
