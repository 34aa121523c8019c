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
//! Two methods, chosen by size ([`PbhMethod`]):
//! * **SVD** (up to [`SVD_PBH_LIMIT`] states): one eigenvalue decomposition plus one SVD of an
//!   `n x (n + m)` matrix per distinct mode, `O(n^4)` in all.
//! * **Modal** (above): one eigendecomposition, then per cluster of equal eigenvalues (within
//!   [`CLUSTER_REL`]` * max |mu|`) the smallest singular value of `C Q` (observability; `Q` an
//!   orthonormal basis of the cluster's right eigenvectors) or `B^T Q` (controllability, left
//!   eigenvectors), divided by `||C||` or `||B||`: `O(n^3)`. It is zero exactly when the SVD
//!   margin is (an eigenvector the outputs miss), so both decide the same modes at the
//!   threshold up to conditioning; a repeated eigenvalue is tested on its whole eigenspace, so
//!   `k` equal modes need at least `k` independent outputs.

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::PlaceError;
use crate::util::{check_finite, to_complex};

/// Default PBH margin threshold (see the module docs).
pub const DEFAULT_PBH_THRESHOLD: f64 = 1e-8;

/// Two eigenvalues closer than this (relative to the scale) share one SVD.
const CLUSTER_TOL: f64 = 1e-12;

/// Above this many states the margins come from the eigenvectors ([`PbhMethod::Modal`],
/// `O(n^3)`) instead of one SVD per mode ([`PbhMethod::Svd`], `O(n^4)`: minutes at 400 states).
pub const SVD_PBH_LIMIT: usize = 200;

/// The modal test treats eigenvalues within `CLUSTER_REL * max |mu|` of each other as one
/// repeated eigenvalue (the `1e-8 * scale` below which `obsblock check` counts gaps as repeated).
pub const CLUSTER_REL: f64 = 1e-8;

/// How the margins were computed (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PbhMethod {
    /// `sigma_min([A - mu I, B]) / norm([A, B])`, one SVD per distinct mode.
    Svd,
    /// `sigma_min(B^T Q) / norm(B)` over an orthonormal basis `Q` of each eigenspace.
    Modal,
}

impl PbhMethod {
    /// The method's name as reports print it: `svd` or `modal`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Svd => "svd",
            Self::Modal => "modal",
        }
    }
}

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
    /// `norm([A, B])` (spectral; `norm(B)` for the modal method), the scale of the margins.
    pub scale: f64,
    /// Every margin is at least the threshold.
    pub passed: bool,
    /// How the margins were computed.
    pub method: PbhMethod,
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
    if n > SVD_PBH_LIMIT {
        // Left eigenvectors of A are the right ones of A^T.
        let eig = backend.eigen(&a.transpose(), EigenVectors::Right)?;
        let left = eig.right.unwrap_or_else(|| DMatrix::zeros(n, 0));
        return modal_margins(
            backend,
            eig.values.as_slice(),
            &left,
            &b.transpose(),
            threshold,
        );
    }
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
        method: PbhMethod::Svd,
    })
}

/// Modal PBH margins ([`PbhMethod::Modal`]) from an eigendecomposition already at hand:
/// `modes[i]` with the unit eigenvector `vectors[:, i]` (right eigenvectors of `A` for
/// observability by `C = outputs`; left ones, `w^T A = mu w^T`, for controllability by
/// `outputs = B^T`). The margin of a cluster of equal modes is `sigma_min(outputs Q) /
/// norm(outputs)` for an orthonormal basis `Q` of its eigenvectors (zero when the cluster has
/// more independent eigenvectors than `outputs` has rows). `O(n^2 p)` after the
/// eigendecomposition.
pub fn modal_margins<B: Backend>(
    backend: &B,
    modes: &[C64],
    vectors: &DMatrix<C64>,
    outputs: &DMatrix<f64>,
    threshold: f64,
) -> Result<PbhReport, PlaceError> {
    let radius = modes.iter().map(|z| z.norm()).fold(0.0, f64::max);
    modal_margins_clustered(backend, modes, vectors, outputs, threshold, radius)
}

/// [`modal_margins`] of some of the modes only (a sparse eigensolver's window), clustering
/// eigenvalues within `CLUSTER_REL * radius` of each other: pass the spectral radius of the
/// whole matrix (or a bound on it, such as `||L||`), so that a window clusters as the whole
/// spectrum does.
pub fn modal_margins_clustered<B: Backend>(
    backend: &B,
    modes: &[C64],
    vectors: &DMatrix<C64>,
    outputs: &DMatrix<f64>,
    threshold: f64,
    radius: f64,
) -> Result<PbhReport, PlaceError> {
    let n = vectors.nrows();
    if vectors.ncols() != modes.len() || outputs.ncols() != n {
        return Err(PlaceError::DimensionMismatch {
            what: format!(
                "{} modes with {} eigenvectors of length {n}, and outputs with {} columns",
                modes.len(),
                vectors.ncols(),
                outputs.ncols()
            ),
        });
    }
    let scale = crate::util::thin_norm2(backend, outputs)?;
    let outputs = to_complex(outputs);
    let tol = CLUSTER_REL * radius.max(f64::MIN_POSITIVE);
    let mut margins = vec![f64::NAN; modes.len()];
    for i in 0..modes.len() {
        if !margins[i].is_nan() {
            continue;
        }
        let cluster: Vec<usize> = (i..modes.len())
            .filter(|&j| margins[j].is_nan() && (modes[j] - modes[i]).norm() <= tol)
            .collect();
        let basis = orthonormal_basis(vectors, &cluster);
        let margin = if scale == 0.0 || basis.ncols() > outputs.nrows() {
            0.0
        } else {
            let seen = &outputs * &basis;
            backend
                .singular_values(&seen)?
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
                / scale
        };
        for &j in &cluster {
            margins[j] = margin;
        }
    }
    let modes: Vec<ModeMargin> = modes
        .iter()
        .zip(margins)
        .map(|(&mode, margin)| ModeMargin { mode, margin })
        .collect();
    let worst = modes
        .iter()
        .copied()
        .min_by(|a, b| a.margin.total_cmp(&b.margin))
        .ok_or_else(|| PlaceError::DimensionMismatch {
            what: "A has no modes".into(),
        })?;
    Ok(PbhReport {
        passed: worst.margin >= threshold,
        modes,
        worst,
        threshold,
        scale,
        method: PbhMethod::Modal,
    })
}

/// An orthonormal basis of the span of `vectors[:, columns]` (modified Gram–Schmidt, twice);
/// a column whose remainder is below `sqrt(CLUSTER_REL)` of its norm adds nothing (the computed
/// eigenvectors of a defective eigenvalue are nearly parallel).
fn orthonormal_basis(vectors: &DMatrix<C64>, columns: &[usize]) -> DMatrix<C64> {
    let mut basis: Vec<nalgebra::DVector<C64>> = Vec::with_capacity(columns.len());
    for &c in columns {
        let mut x = vectors.column(c).into_owned();
        let norm = x.norm();
        for _ in 0..2 {
            for q in &basis {
                let coefficient = q.dotc(&x);
                x -= q * coefficient;
            }
        }
        let rest = x.norm();
        if rest > CLUSTER_REL.sqrt() * norm && rest > 0.0 {
            basis.push(x / C64::new(rest, 0.0));
        }
    }
    if basis.is_empty() {
        return DMatrix::zeros(vectors.nrows(), 0);
    }
    DMatrix::from_columns(&basis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use obsblock_linalg::Faer;

    /// `-L` of the undirected ring on `n` nodes: every eigenvalue but 0 (and -4 for even `n`)
    /// is double.
    fn ring(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| match (i + n - j) % n {
            0 => -2.0,
            1 => 1.0,
            k if k == n - 1 => 1.0,
            _ => 0.0,
        })
    }

    fn nodes(n: usize, at: &[usize]) -> DMatrix<f64> {
        DMatrix::from_fn(at.len(), n, |r, c| f64::from(u8::from(at[r] == c)))
    }

    fn modal(a: &DMatrix<f64>, c: &DMatrix<f64>) -> PbhReport {
        let eig = Faer.eigen(a, EigenVectors::Right).unwrap();
        modal_margins(&Faer, eig.values.as_slice(), &eig.right.unwrap(), c, 1e-8).unwrap()
    }

    #[test]
    fn modal_and_svd_tests_decide_alike() {
        let a = ring(12);
        // One node cannot see a double eigenvalue's whole eigenspace; two neighbours can.
        for (at, observable) in [(&[0][..], false), (&[0, 1][..], true)] {
            let c = nodes(12, at);
            let svd = observability_margins(&Faer, &a, &c).unwrap();
            let modal = modal(&a, &c);
            assert_eq!(
                (svd.method, modal.method),
                (PbhMethod::Svd, PbhMethod::Modal)
            );
            assert_eq!(
                svd.passed, observable,
                "svd at {at:?}: {}",
                svd.worst.margin
            );
            assert_eq!(
                modal.passed, observable,
                "modal at {at:?}: {}",
                modal.worst.margin
            );
        }
        // A directed, non-normal chain with a feedback arc: simple modes, both pass.
        let mut b = DMatrix::<f64>::zeros(6, 6);
        for i in 0..6 {
            b[(i, i)] = -(1.0 + i as f64);
            b[(i, (i + 1) % 6)] = 0.5;
        }
        let c = nodes(6, &[3]);
        assert!(observability_margins(&Faer, &b, &c).unwrap().passed);
        assert!(modal(&b, &c).passed);
    }

    #[test]
    fn large_pairs_take_the_modal_test() {
        let n = SVD_PBH_LIMIT + 50;
        let a = ring(n);
        let one = observability_margins(&Faer, &a, &nodes(n, &[0])).unwrap();
        assert_eq!(one.method, PbhMethod::Modal);
        assert!(!one.passed && one.worst.margin == 0.0);
        let two = observability_margins(&Faer, &a, &nodes(n, &[0, 1])).unwrap();
        assert!(two.passed, "margin {}", two.worst.margin);
        // Controllability is the dual test on the left eigenvectors.
        let b = nodes(n, &[0, 1]).transpose();
        let control = controllability_margins(&Faer, &a, &b).unwrap();
        assert_eq!(control.method, PbhMethod::Modal);
        assert!((control.worst.margin - two.worst.margin).abs() < 1e-10);
    }
}
