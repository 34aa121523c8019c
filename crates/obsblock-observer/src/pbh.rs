//! Popov–Belevitch–Hautus (PBH) controllability and observability tests with margins.
//!
//! For every eigenvalue `mu` of `A` the margin is
//! `sigma_min([A - mu I, B]) / norm([A, B])` (controllability) or
//! `sigma_min([A - mu I; C]) / norm([A; C])` (observability), the relative distance of the pair to
//! one that loses the mode. A mode passes when its margin is at least the threshold;
//! [`DEFAULT_PBH_THRESHOLD`] is `1e-8`: below it the mode is unreachable in double precision for
//! every practical purpose (moving it would need gains beyond about `1e8 * norm(A)`, and rounding
//! of the data alone, about `1e-16 * norm`, would blur it).
//!
//! Kalman rank tests (rank of `[B, AB, ..., A^(n-1) B]`) are deliberately not offered: the powers
//! of `A` spread over many orders of magnitude, so the numerical rank is meaningless already for
//! small networks (on the paper's 11-node example it reads 9 or 10 although the pair is observable).
//!
//! Cost: one eigenvalue decomposition plus one SVD of an `n x (n + m)` matrix per distinct mode,
//! `O(n^4)` in all; for large networks test only the modes that matter (as partial placement does).

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::PlaceError;
use crate::util::{check_finite, to_complex};

/// Default PBH margin threshold (see the module docs).
pub const DEFAULT_PBH_THRESHOLD: f64 = 1e-8;

/// Two eigenvalues closer than this (relative to the scale) share one SVD.
const CLUSTER_TOL: f64 = 1e-12;

/// The PBH margin of one mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeMargin {
    /// The eigenvalue of `A`.
    pub mode: C64,
    /// `sigma_min([A - mode I, B]) / norm([A, B])` (or the observability analogue).
    pub margin: f64,
}

/// Margins of all modes of a pair.
#[derive(Debug, Clone, PartialEq)]
pub struct PbhReport {
    /// One entry per eigenvalue of `A` (with multiplicity), in the backend's eigenvalue order.
    pub modes: Vec<ModeMargin>,
    /// The mode with the smallest margin.
    pub worst: ModeMargin,
    /// The threshold the margins were compared with.
    pub threshold: f64,
    /// `norm([A, B])` (spectral), the scale of the margins.
    pub scale: f64,
    /// Every margin is at least the threshold.
    pub passed: bool,
}

impl PbhReport {
    /// The modes below the threshold.
    pub fn failing(&self) -> impl Iterator<Item = &ModeMargin> {
        self.modes
            .iter()
            .filter(move |m| crate::util::exceeds(self.threshold, m.margin) || m.margin.is_nan())
    }
}

/// PBH controllability margins of `(A, B)` with [`DEFAULT_PBH_THRESHOLD`].
///
/// ```
/// use nalgebra::DMatrix;
/// use obsblock_linalg::Nalgebra;
/// use obsblock_observer::pbh::controllability_margins;
///
/// // A double integrator driven through its velocity is controllable...
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
/// let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
/// assert!(controllability_margins(&Nalgebra, &a, &b).unwrap().passed);
/// // ...but not through its position.
/// let b = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
/// assert!(!controllability_margins(&Nalgebra, &a, &b).unwrap().passed);
/// ```
pub fn controllability_margins<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> Result<PbhReport, PlaceError> {
    controllability_margins_with(backend, a, b, DEFAULT_PBH_THRESHOLD)
}

/// PBH observability margins of `(A, C)` (`C` has one row per measurement) with
/// [`DEFAULT_PBH_THRESHOLD`]; by duality the controllability margins of `(A^T, C^T)`.
pub fn observability_margins<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<PbhReport, PlaceError> {
    observability_margins_with(backend, a, c, DEFAULT_PBH_THRESHOLD)
}

/// [`observability_margins`] with a chosen threshold.
pub fn observability_margins_with<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    threshold: f64,
) -> Result<PbhReport, PlaceError> {
    if c.ncols() != a.ncols() {
        return Err(PlaceError::DimensionMismatch {
            what: format!(
                "C is {} x {} but A has {} columns",
                c.nrows(),
                c.ncols(),
                a.ncols()
            ),
        });
    }
    controllability_margins_with(backend, &a.transpose(), &c.transpose(), threshold)
}

/// [`controllability_margins`] with a chosen threshold.
pub fn controllability_margins_with<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    threshold: f64,
) -> Result<PbhReport, PlaceError> {
    crate::util::check_pair(a, b, "B")?;
    check_finite("A", a)?;
    let n = a.nrows();
    let m = b.ncols();
    let ab = to_complex(&DMatrix::from_fn(n, n + m, |i, j| {
        if j < n { a[(i, j)] } else { b[(i, j - n)] }
    }));
    let scale = backend
        .singular_values(&ab)?
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let values = backend.eigen(a, EigenVectors::None)?.values;
    let mut modes: Vec<ModeMargin> = Vec::with_capacity(n);
    for &mu in values.iter() {
        // Conjugates and repeats share the margin of an already computed mode.
        let tol = CLUSTER_TOL * scale.max(mu.norm()).max(f64::MIN_POSITIVE);
        if let Some(prev) = modes
            .iter()
            .find(|p| (p.mode - mu).norm() <= tol || (p.mode - mu.conj()).norm() <= tol)
        {
            modes.push(ModeMargin {
                mode: mu,
                margin: prev.margin,
            });
            continue;
        }
        let margin = if scale == 0.0 {
            0.0
        } else {
            let mut shifted = ab.clone();
            for i in 0..n {
                shifted[(i, i)] -= mu;
            }
            let s = backend.singular_values(&shifted)?;
            // n x (n + m) has n singular values; the smallest is the distance to losing the mode.
            s.iter().copied().fold(f64::INFINITY, f64::min) / scale
        };
        modes.push(ModeMargin { mode: mu, margin });
    }
    let worst = modes
        .iter()
        .copied()
        .min_by(|x, y| x.margin.total_cmp(&y.margin))
        .ok_or_else(|| PlaceError::DimensionMismatch {
            what: "A has no modes".into(),
        })?;
    let passed = modes.iter().all(|m| m.margin >= threshold);
    Ok(PbhReport {
        modes,
        worst,
        threshold,
        scale,
        passed,
    })
}

/// Modal PBH margins at simple eigenvalues from the eigenvectors alone: for unit eigenvectors
/// `x_i` (columns of `vectors`, right ones for observability, left ones for controllability)
/// the margin of mode `i` is `||x_i[nodes]||`, the norm of what the selected nodes see of (or
/// inject into) the mode. One eigendecomposition instead of one SVD per mode; equivalent to the
/// SVD test at simple eigenvalues. `values` are the eigenvalues of `L` (the modes are their
/// negatives, as [`ModeMargin::mode`] reports them).
pub fn modal_margins(
    values: &[C64],
    vectors: &DMatrix<C64>,
    nodes: &[usize],
    threshold: f64,
) -> PbhReport {
    let modes: Vec<ModeMargin> = values
        .iter()
        .enumerate()
        .map(|(i, &z)| ModeMargin {
            mode: -z,
            margin: nodes
                .iter()
                .map(|&k| vectors[(k, i)].norm_sqr())
                .sum::<f64>()
                .sqrt(),
        })
        .collect();
    let worst = modes
        .iter()
        .copied()
        .min_by(|a, b| a.margin.total_cmp(&b.margin))
        .unwrap_or(ModeMargin {
            mode: C64::new(0.0, 0.0),
            margin: f64::INFINITY,
        });
    PbhReport {
        passed: worst.margin >= threshold,
        modes,
        worst,
        threshold,
        scale: 1.0,
    }
}
