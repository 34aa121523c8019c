//! Partial pole placement: move the modes of a [`ModalSet`] to new poles and keep every other
//! eigenpair of `A` exactly.
//!
//! With `W` a real basis of the left invariant subspace of the moved modes (`W^T A = A_k W^T`),
//! take `K = F W^T`. Then
//! * every kept right eigenvector `v` (eigenvalue not among the moved ones) has `W^T v = 0`
//!   (left and right eigenvectors of distinct eigenvalues are orthogonal), so `K v = 0` and
//!   `(A - B K) v = A v`: the kept eigenpairs are untouched;
//! * `W^T (A - B K) = (A_k - (W^T B) F) W^T`: the moved modes become the eigenvalues of the small
//!   `k x k` problem `A_k - B_k F`, `B_k = W^T B`, which is placed with [`crate::place`].
//!
//! New poles should avoid the kept eigenvalues: a new pole equal to a kept eigenvalue generically
//! makes the closed loop defective (a Jordan block), and its computed value then scatters by
//! about `sqrt(eps)`; the dense check reports it.
//!
//! Only the `k` moved eigenpairs are needed, so they can come from a sparse eigensolver; the
//! dense helpers [`crate::slowest_modes`] and [`crate::modes_slower_than`] compute them here.

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::place::place;
use crate::poles::{error_floor, match_poles, rel_error};
use crate::util::{check_pair, norm_bound};
use crate::{ModalSet, PlaceError, PlaceParams, PlaceWarning, Placement};

/// Supplied eigenpairs must satisfy `||W^T A - A_k W^T||_F <= MODAL_RESIDUAL_TOL * norm(A) ||W||_F`.
pub const MODAL_RESIDUAL_TOL: f64 = 1e-8;

/// How the kept modes were verified.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeptCheck {
    /// A dense eigendecomposition of `A - B K` was matched against the expected spectrum
    /// (kept eigenvalues of `A` plus the new poles).
    Dense,
    /// Above `PlaceParams::full_check_limit` states: only the invariant-subspace residual and the
    /// small problem's eigenvalues were checked.
    Residual,
}

/// A partial placement and its checks.
#[derive(Debug, Clone, PartialEq)]
pub struct PartialPlacement {
    /// The full gain (`placement.gain`, m x n) with the diagnostics of the moved poles:
    /// `poles` are the new poles, `achieved_poles` their recomputed values (from the dense check
    /// when there was one), `eigenvector_condition` that of the small problem.
    pub placement: Placement,
    /// The eigenvalues of `A` that were moved.
    pub moved_modes: Vec<C64>,
    /// Largest relative change of a kept eigenvalue (dense check only).
    pub kept_max_error: Option<f64>,
    /// `||W^T (A - B K) - (A_k - B_k F) W^T||_F / (norm(A) ||W||_F)`.
    pub invariance_residual: f64,
    /// `||W^T A - A_k W^T||_F / (norm(A) ||W||_F)`, the accuracy of the modal data.
    pub modal_residual: f64,
    /// Which verification of the kept modes was done.
    pub check: KeptCheck,
}

/// Move the `poles.len()` slowest modes of `A` (largest real parts) to `poles` and keep all
/// others: [`slowest_modes`](crate::slowest_modes) then [`place_partial`]. Refused with
/// [`PlaceError::PoleCount`] when that many modes would split a complex-conjugate pair (the
/// pair moves together: give one more pole).
///
/// ```
/// use nalgebra::DMatrix;
/// use obsblock_linalg::{Nalgebra, C64};
/// use obsblock_observer::{place_slowest, PlaceParams};
///
/// let a = -DMatrix::from_row_slice(3, 3, &[1.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0]);
/// let b = DMatrix::from_row_slice(3, 1, &[1.0, 0.0, 0.0]);
/// let p = place_slowest(&Nalgebra, &a, &b, &[C64::new(-0.5, 0.0)], &PlaceParams::default()).unwrap();
/// assert!(p.placement.max_rel_error < 1e-10 && p.kept_max_error.unwrap() < 1e-10);
/// ```
pub fn place_slowest<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[C64],
    params: &PlaceParams,
) -> Result<PartialPlacement, PlaceError> {
    check_pair(a, b, "B")?;
    let modes = crate::slowest_modes(backend, a, poles.len())?;
    if modes.len() != poles.len() {
        return Err(PlaceError::PoleCount {
            expected: modes.len(),
            found: poles.len(),
        });
    }
    place_partial(backend, a, b, &modes, poles, params)
}

/// Move the modes in `modes` (left eigenpairs of `A`) to `poles` and keep all others.
///
/// ```
/// use nalgebra::DMatrix;
/// use obsblock_linalg::{Nalgebra, C64};
/// use obsblock_observer::{place_partial, slowest_modes, PlaceParams};
///
/// // -L of a path on four nodes (modes 0, -0.59, -2, -3.41); move the two slowest to -1 and -1.5.
/// let a = -DMatrix::from_row_slice(4, 4, &[1.0, -1.0, 0.0, 0.0, -1.0, 2.0, -1.0, 0.0,
///                                          0.0, -1.0, 2.0, -1.0, 0.0, 0.0, -1.0, 1.0]);
/// let b = DMatrix::from_row_slice(4, 1, &[1.0, 0.0, 0.0, 0.0]);
/// let modes = slowest_modes(&Nalgebra, &a, 2).unwrap();
/// let poles = [C64::new(-1.0, 0.0), C64::new(-1.5, 0.0)];
/// let p = place_partial(&Nalgebra, &a, &b, &modes, &poles, &PlaceParams::default()).unwrap();
/// assert!(p.placement.max_rel_error < 1e-10);
/// assert!(p.kept_max_error.unwrap() < 1e-10);
/// ```
pub fn place_partial<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    modes: &ModalSet,
    poles: &[C64],
    params: &PlaceParams,
) -> Result<PartialPlacement, PlaceError> {
    check_pair(a, b, "B")?;
    let n = a.nrows();
    if modes.left().nrows() != n {
        return Err(PlaceError::DimensionMismatch {
            what: format!(
                "the modal vectors have {} entries but A has {n} states",
                modes.left().nrows()
            ),
        });
    }
    if poles.len() != modes.len() {
        return Err(PlaceError::PoleCount {
            expected: modes.len(),
            found: poles.len(),
        });
    }
    let (w, ak) = modes.real_form();
    let wt = w.transpose();
    let norm_a = norm_bound(a).max(f64::MIN_POSITIVE);
    let scale = norm_a * w.norm();
    let modal_residual = (&wt * a - &ak * &wt).norm() / scale;
    if crate::util::exceeds(modal_residual, MODAL_RESIDUAL_TOL) {
        return Err(PlaceError::ModalData {
            what: format!(
                "the eigenpairs are not accurate: relative residual {modal_residual:.2e} above {MODAL_RESIDUAL_TOL:.0e}; \
                 compute them to higher accuracy"
            ),
        });
    }
    let bk = &wt * b;
    // The small problem's modes are the moved modes of A, so its errors name the right modes.
    let small = place(
        backend,
        &ak,
        &bk,
        poles,
        &PlaceParams {
            strict: false,
            ..*params
        },
    )?;
    let f = small.gain.clone();
    let gain = &f * &wt;
    let invariance_residual = (&wt * (a - b * &gain) - (&ak - &bk * &f) * &wt).norm() / scale;

    let mut placement = Placement { gain, ..small };
    let mut kept_max_error = None;
    let check = if n <= params.full_check_limit {
        let open: Vec<C64> = backend
            .eigen(a, EigenVectors::None)?
            .values
            .iter()
            .copied()
            .collect();
        let closed: Vec<C64> = backend
            .eigen(&(a - b * &placement.gain), EigenVectors::None)?
            .values
            .iter()
            .copied()
            .collect();
        let floor = error_floor(norm_a, &open);
        // The kept spectrum: the open-loop eigenvalues minus the moved ones.
        let moved_idx = match_poles(modes.values(), &open, floor);
        let kept: Vec<C64> = (0..n)
            .filter(|i| !moved_idx.contains(i))
            .map(|i| open[i])
            .collect();
        let mut expected = placement.poles.clone();
        expected.extend_from_slice(&kept);
        let perm = match_poles(&expected, &closed, floor);
        let err = |j: usize| rel_error(expected[j], closed[perm[j]], floor);
        let k = placement.poles.len();
        placement.achieved_poles = (0..k).map(|j| closed[perm[j]]).collect();
        placement.max_rel_error = (0..k).map(err).fold(0.0, f64::max);
        let kept_err = (k..n).map(err).fold(0.0, f64::max);
        kept_max_error = Some(kept_err);
        placement
            .warnings
            .retain(|w| matches!(w, PlaceWarning::LargeGain { .. }));
        if crate::util::exceeds(placement.max_rel_error, params.accuracy) {
            placement.warnings.push(PlaceWarning::PolesMissed {
                max_rel_error: placement.max_rel_error,
                accuracy: params.accuracy,
                eigenvector_condition: placement.eigenvector_condition,
            });
        }
        if crate::util::exceeds(kept_err, params.accuracy) {
            placement.warnings.push(PlaceWarning::KeptModesMoved {
                max_rel_error: kept_err,
                accuracy: params.accuracy,
            });
        }
        KeptCheck::Dense
    } else {
        if crate::util::exceeds(invariance_residual, params.accuracy) {
            placement.warnings.push(PlaceWarning::KeptModesMoved {
                max_rel_error: invariance_residual,
                accuracy: params.accuracy,
            });
        }
        KeptCheck::Residual
    };
    if let (true, Some(w)) = (params.strict, placement.warnings.first()) {
        return Err(PlaceError::Inaccurate { warning: w.clone() });
    }
    Ok(PartialPlacement {
        placement,
        moved_modes: modes.values().to_vec(),
        kept_max_error,
        invariance_residual,
        modal_residual,
        check,
    })
}
