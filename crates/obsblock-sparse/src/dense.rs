//! What stays dense, behind a size limit: building `L` as a dense matrix (for the dense
//! `obsblock-assign` / `obsblock-observer` layers: full pole placement, the full-formula `F2`)
//! and the full closed-loop spectrum. Each refuses above [`DENSE_LIMIT`] nodes (or the limit
//! given) with [`SparseError::DenseTooLarge`] instead of allocating `8 n^2` bytes.

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors, Faer};

use crate::{LowRankGain, SparseError, SparsePlant};

/// Default limit for dense `n x n` work: 8000 nodes (a 0.5 GiB matrix, minutes of `O(n^3)`).
pub const DENSE_LIMIT: usize = 8000;

fn check(what: &'static str, n: usize, limit: usize) -> Result<(), SparseError> {
    if n > limit {
        return Err(SparseError::DenseTooLarge { what, n, limit });
    }
    Ok(())
}

/// The dense `L` (for the dense layers), refused above `limit` nodes.
pub fn dense_laplacian(plant: &SparsePlant, limit: usize) -> Result<DMatrix<f64>, SparseError> {
    check("the dense Laplacian", plant.node_count(), limit)?;
    Ok(plant.laplacian().to_dense())
}

/// Eigenvalues of `L + B F2` (ascending real part), refused above `limit` nodes.
pub fn closed_loop_spectrum(
    plant: &SparsePlant,
    gain: &LowRankGain,
    limit: usize,
) -> Result<Vec<C64>, SparseError> {
    let mut l = dense_laplacian(plant, limit)?;
    let f2 = gain.to_dense();
    for (j, &r) in plant.actuators().iter().enumerate() {
        let mut row = l.row_mut(r);
        row += f2.row(j);
    }
    let mut values: Vec<C64> = Faer
        .eigen(&l, EigenVectors::None)?
        .values
        .iter()
        .copied()
        .collect();
    values.sort_by(|a, b| a.re.total_cmp(&b.re).then(b.im.total_cmp(&a.im)));
    Ok(values)
}
