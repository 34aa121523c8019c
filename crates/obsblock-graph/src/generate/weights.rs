//! Random positive edge weights.

use super::GenerateError;
use crate::network::Network;
use crate::rng::Rng;

/// The same network with each edge's weight drawn uniformly from `[lo, hi)` (`lo` when equal), in
/// edge order; an undirected edge gets one weight for both directions.
///
/// # Errors
/// `lo` not finite and `> 0`, or `hi` not finite and `>= lo`.
pub fn random_weights(
    rng: &mut Rng,
    network: &Network,
    lo: f64,
    hi: f64,
) -> Result<Network, GenerateError> {
    if !(lo.is_finite() && lo > 0.0) {
        return Err(GenerateError::invalid(
            "weights",
            lo,
            "the lower bound must be a finite number > 0",
        ));
    }
    if !(hi.is_finite() && hi >= lo) {
        return Err(GenerateError::invalid(
            "weights",
            hi,
            format!("the upper bound must be finite and >= {lo}"),
        ));
    }
    let weights: Vec<f64> = (0..network.edge_count())
        .map(|_| rng.uniform(lo, hi).max(lo))
        .collect();
    network.with_weights(&weights).map_err(|e| {
        GenerateError::invalid(
            "weights",
            format!("{lo},{hi}"),
            format!("internal generator error: {e}"),
        )
    })
}
