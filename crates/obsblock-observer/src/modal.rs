//! Modal data for partial placement: the modes to move as left eigenpairs `w_j^T A = mu_j w_j^T`,
//! either supplied by the caller (e.g. from a sparse eigensolver) or computed densely here.

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::PlaceError;
use crate::error::fmt_c;

/// Eigenvalues closer than this (relative) are one cluster; a selection never splits a cluster
/// of a non-symmetric matrix (its left eigenvectors need not be biorthogonal to the rest).
const CLUSTER_TOL: f64 = 1e-8;
/// Supplied conjugate eigenvalues must agree to this relative accuracy.
const PAIR_TOL: f64 = 1e-8;

/// Eigenvalues with an imaginary part below this many ulps of their modulus are real.
fn is_real(z: C64) -> bool {
    z.im.abs() <= 8.0 * f64::EPSILON * z.norm()
}

/// The modes to move: eigenvalues `mu_j` of `A` and left eigenvectors `w_j^T A = mu_j w_j^T`.
///
/// Conjugate pairs are adjacent with the positive imaginary part first, and their vectors are
/// conjugate (the constructor enforces both).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalSet {
    values: Vec<C64>,
    left: DMatrix<C64>,
}

impl ModalSet {
    /// Modes from caller-supplied left eigenpairs (columns of `left`, n x k). The values are put in
    /// pair order; a complex value's partner vector is replaced by the exact conjugate.
    pub fn new(values: Vec<C64>, left: DMatrix<C64>) -> Result<Self, PlaceError> {
        if values.len() != left.ncols() || values.is_empty() {
            return Err(PlaceError::ModalData {
                what: format!(
                    "{} eigenvalues but {} eigenvector columns (need as many, at least one)",
                    values.len(),
                    left.ncols()
                ),
            });
        }
        for (j, col) in left.column_iter().enumerate() {
            if col.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
                return Err(PlaceError::ModalData {
                    what: format!("eigenvector {} has a non-finite entry", j + 1),
                });
            }
            if col.norm() == 0.0 {
                return Err(PlaceError::ModalData {
                    what: format!("eigenvector {} is zero", j + 1),
                });
            }
        }
        let mut used = vec![false; values.len()];
        let mut ordered = Vec::with_capacity(values.len());
        let mut cols = Vec::with_capacity(values.len());
        for i in 0..values.len() {
            if used[i] {
                continue;
            }
            used[i] = true;
            let p = values[i];
            let w = left.column(i).into_owned();
            if is_real(p) {
                ordered.push(C64::new(p.re, 0.0));
                cols.push(crate::util::real_phase(w));
                continue;
            }
            let partner = (0..values.len())
                .filter(|&j| !used[j] && values[j].im * p.im < 0.0)
                .min_by(|&a, &b| {
                    (values[a] - p.conj())
                        .norm()
                        .total_cmp(&(values[b] - p.conj()).norm())
                });
            match partner {
                Some(j) if (values[j] - p.conj()).norm() <= PAIR_TOL * p.norm().max(1.0) => {
                    used[j] = true
                }
                _ => {
                    return Err(PlaceError::ModalData {
                        what: format!("mode {} has no conjugate partner in the set", fmt_c(p)),
                    });
                }
            }
            let (upper, w) = if p.im > 0.0 {
                (p, w)
            } else {
                (p.conj(), w.map(|z| z.conj()))
            };
            ordered.push(upper);
            ordered.push(upper.conj());
            cols.push(w.clone());
            cols.push(w.map(|z| z.conj()));
        }
        let left = DMatrix::from_columns(&cols);
        Ok(Self {
            values: ordered,
            left,
        })
    }

    /// The eigenvalues of `A` to move, in pair order.
    pub fn values(&self) -> &[C64] {
        &self.values
    }

    /// The left eigenvectors (n x k), one column per value.
    pub fn left(&self) -> &DMatrix<C64> {
        &self.left
    }

    /// Number of modes.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Never true (a modal set holds at least one mode); present for API symmetry.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// A real basis `W` (n x k) of the left invariant subspace and the real `A_k` (k x k) with
    /// `W^T A = A_k W^T`: a real mode contributes `w`, a pair `a +- ib` contributes `Re w, Im w` with
    /// the block `[[a, -b], [b, a]]`.
    pub(crate) fn real_form(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let k = self.len();
        let n = self.left.nrows();
        let mut w = DMatrix::<f64>::zeros(n, k);
        let mut ak = DMatrix::<f64>::zeros(k, k);
        let mut j = 0;
        while j < k {
            let mu = self.values[j];
            w.set_column(j, &self.left.column(j).map(|z| z.re));
            ak[(j, j)] = mu.re;
            if mu.im == 0.0 {
                j += 1;
            } else {
                // (wr + i wi)^T A = (a + ib)(wr + i wi)^T:
                // wr^T A = a wr^T - b wi^T,  wi^T A = b wr^T + a wi^T.
                w.set_column(j + 1, &self.left.column(j).map(|z| z.im));
                ak[(j, j + 1)] = -mu.im;
                ak[(j + 1, j)] = mu.im;
                ak[(j + 1, j + 1)] = mu.re;
                j += 2;
            }
        }
        (w, ak)
    }
}

/// The `k` slowest modes of `A` (largest real parts), computed densely: symmetric eigen when `A`
/// is exactly symmetric (left = right eigenvectors), the general eigendecomposition otherwise.
/// The selection grows past `k` rather than split a conjugate pair or (for a non-symmetric `A`)
/// a cluster of equal eigenvalues.
pub fn slowest_modes<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    k: usize,
) -> Result<ModalSet, PlaceError> {
    select_modes(backend, a, |sorted| k.min(sorted.len()))
}

/// The modes of `A` with real part above `-rate` (decaying slower than `rate`), computed densely.
/// Errors with [`PlaceError::ModalData`] when there is none.
pub fn modes_slower_than<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    rate: f64,
) -> Result<ModalSet, PlaceError> {
    select_modes(backend, a, |sorted| {
        sorted.iter().take_while(|z| z.re > -rate).count()
    })
}

fn select_modes<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    count: impl Fn(&[C64]) -> usize,
) -> Result<ModalSet, PlaceError> {
    crate::util::check_pair(a, &DMatrix::zeros(a.nrows(), 1), "B")?;
    let symmetric = a == &a.transpose();
    let (values, vectors): (Vec<C64>, DMatrix<C64>) = if symmetric {
        let e = backend.symmetric_eigen(a, true)?;
        let v = e.vectors.ok_or_else(|| PlaceError::ModalData {
            what: "backend returned no eigenvectors".into(),
        })?;
        (
            e.values.iter().map(|&x| C64::new(x, 0.0)).collect(),
            crate::util::to_complex(&v),
        )
    } else {
        let e = backend.eigen(a, EigenVectors::Both)?;
        let w = e.left.ok_or_else(|| PlaceError::ModalData {
            what: "backend returned no left eigenvectors".into(),
        })?;
        (e.values.iter().copied().collect(), w)
    };
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&i, &j| {
        values[j]
            .re
            .total_cmp(&values[i].re)
            .then(values[j].im.total_cmp(&values[i].im))
    });
    let sorted: Vec<C64> = order.iter().map(|&i| values[i]).collect();
    let mut k = count(&sorted);
    if k == 0 {
        return Err(PlaceError::ModalData {
            what: "no mode matches the selection".into(),
        });
    }
    let scale = sorted.iter().map(|z| z.norm()).fold(1.0, f64::max);
    // Do not split pairs (always) or clusters (non-symmetric only).
    while k < sorted.len() {
        let last = sorted[k - 1];
        let next = sorted[k];
        let pair = !is_real(last) && (next - last.conj()).norm() <= CLUSTER_TOL * scale;
        let cluster = !symmetric && (next - last).norm() <= CLUSTER_TOL * scale;
        if pair || cluster {
            k += 1;
        } else {
            break;
        }
    }
    let chosen: Vec<usize> = order[..k].to_vec();
    let vals: Vec<C64> = chosen.iter().map(|&i| values[i]).collect();
    let cols: Vec<_> = chosen
        .iter()
        .map(|&i| vectors.column(i).into_owned())
        .collect();
    ModalSet::new(vals, DMatrix::from_columns(&cols))
}
