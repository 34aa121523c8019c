//! Deterministic families: ring, path and the 2-D grid (no randomness; unit weights).

use super::{GenerateError, from_pairs, require_nodes};
use crate::network::Network;

/// The cycle `1 - 2 - ... - n - 1` (arcs `i -> i + 1` and `n -> 1` when directed).
///
/// # Errors
/// Fewer than 3 nodes undirected (the edges would repeat) or 2 directed.
pub fn ring(n: usize, directed: bool) -> Result<Network, GenerateError> {
    require_nodes(n, if directed { 2 } else { 3 }, "a ring")?;
    from_pairs(n, directed, (0..n).map(|i| (i, (i + 1) % n)).collect())
}

/// The path `1 - 2 - ... - n` (arcs `i -> i + 1` when directed).
///
/// # Errors
/// No nodes.
pub fn path(n: usize, directed: bool) -> Result<Network, GenerateError> {
    require_nodes(n, 1, "a path")?;
    from_pairs(n, directed, (1..n).map(|i| (i - 1, i)).collect())
}

/// The `rows x cols` 4-neighbour lattice, undirected; node `r * cols + c` (0-based) sits in row `r`,
/// column `c`. Horizontal edges come first, row by row, then vertical ones.
///
/// # Errors
/// A zero dimension or more than 2^32 - 1 nodes.
pub fn grid(rows: usize, cols: usize) -> Result<Network, GenerateError> {
    if rows == 0 || cols == 0 {
        return Err(GenerateError::invalid(
            "nodes",
            format!("{rows}x{cols}"),
            "a grid needs at least one row and one column",
        ));
    }
    let n = rows.saturating_mul(cols);
    require_nodes(n, 1, "a grid")?;
    let mut pairs = Vec::with_capacity(2 * n);
    for r in 0..rows {
        for c in 1..cols {
            pairs.push((r * cols + c - 1, r * cols + c));
        }
    }
    for r in 1..rows {
        for c in 0..cols {
            pairs.push(((r - 1) * cols + c, r * cols + c));
        }
    }
    from_pairs(n, false, pairs)
}
