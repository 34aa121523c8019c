//! The separation principle, checked numerically: the observer-based closed loop in the
//! coordinates `[x; e_1; ...; e_s]` (`e_i = x - xhat_i`) is block upper triangular,
//!
//! ```text
//! [ -(L + B F)   b_r f_r^T (for each actuator r using observer i) ]
//! [     0        blockdiag( -(L + K_i C_i) )                      ]
//! ```
//!
//! so its spectrum must be the union of `eig(-(L + B F))` and every `eig(-(L + K_i C_i))`.
//! The centralized design of Theorem 2 is the case of one observer used by every actuator; the
//! distributed design of Theorem 3 has one observer per actuator.

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::poles::{error_floor, matched};
use crate::util::norm_bound;
use crate::{ObserverError, PlaceError};

/// The spectra of the separation check.
#[derive(Debug, Clone, PartialEq)]
pub struct SeparationReport {
    /// `eig(-(L + B F))`, the controller's poles.
    pub controller_poles: Vec<C64>,
    /// `eig(-(L + K_i C_i))` for every observer, concatenated in observer order.
    pub observer_poles: Vec<C64>,
    /// The eigenvalues of the augmented matrix, matched to `controller_poles` then `observer_poles`.
    pub augmented_poles: Vec<C64>,
    /// Largest relative mismatch between the augmented spectrum and the union.
    pub max_rel_error: f64,
}

/// Separation check of a centralized observer-based design: gain `f2` (q x n, `u = -F2 xhat`),
/// observer gain `k` (n x h) with sensors `c_o` (h x n).
pub fn separation_check<B: Backend>(
    backend: &B,
    l: &DMatrix<f64>,
    b: &DMatrix<f64>,
    f2: &DMatrix<f64>,
    k: &DMatrix<f64>,
    c_o: &DMatrix<f64>,
) -> Result<SeparationReport, ObserverError> {
    let uses = vec![0; b.ncols()];
    augmented_check(backend, l, b, f2, &[(k, c_o)], &uses)
}

/// Separation check with several observers: actuator `r` applies `u_r = -f_r^T xhat_{uses[r]}`.
pub fn augmented_check<B: Backend>(
    backend: &B,
    l: &DMatrix<f64>,
    b: &DMatrix<f64>,
    f: &DMatrix<f64>,
    observers: &[(&DMatrix<f64>, &DMatrix<f64>)],
    uses: &[usize],
) -> Result<SeparationReport, ObserverError> {
    let n = l.nrows();
    let q = b.ncols();
    let bad = |what: String| ObserverError::Place(PlaceError::DimensionMismatch { what });
    if l.ncols() != n || b.nrows() != n || f.nrows() != q || f.ncols() != n || uses.len() != q {
        return Err(bad(format!(
            "L {}x{}, B {}x{}, F {}x{}, {} observer assignments: need L n x n, B n x q, F q x n, q assignments",
            l.nrows(),
            l.ncols(),
            b.nrows(),
            b.ncols(),
            f.nrows(),
            f.ncols(),
            uses.len()
        )));
    }
    for (i, (k, c)) in observers.iter().enumerate() {
        if k.nrows() != n || c.ncols() != n || k.ncols() != c.nrows() {
            return Err(bad(format!(
                "observer {}: K is {}x{} and C is {}x{}; need K n x h and C h x n",
                i + 1,
                k.nrows(),
                k.ncols(),
                c.nrows(),
                c.ncols()
            )));
        }
    }
    if let Some(&u) = uses.iter().find(|&&u| u >= observers.len()) {
        return Err(bad(format!(
            "an actuator uses observer {} but only {} exist",
            u + 1,
            observers.len()
        )));
    }
    let s = observers.len();
    let size = n * (1 + s);
    let mut big = DMatrix::<f64>::zeros(size, size);
    let controller = -(l + b * f);
    big.view_mut((0, 0), (n, n)).copy_from(&controller);
    for (r, &i) in uses.iter().enumerate() {
        // x' gets + b_r f_r^T e_i.
        let coupling = b.column(r) * f.row(r);
        let mut blk = big.view_mut((0, n * (1 + i)), (n, n));
        blk += coupling;
    }
    let mut observer_matrices = Vec::with_capacity(s);
    for (i, (k, c)) in observers.iter().enumerate() {
        let m = -(l + *k * *c);
        big.view_mut((n * (1 + i), n * (1 + i)), (n, n))
            .copy_from(&m);
        observer_matrices.push(m);
    }
    let eig = |m: &DMatrix<f64>| -> Result<Vec<C64>, ObserverError> {
        Ok(backend
            .eigen(m, EigenVectors::None)?
            .values
            .iter()
            .copied()
            .collect())
    };
    let controller_poles = eig(&controller)?;
    let mut observer_poles = Vec::with_capacity(n * s);
    for m in &observer_matrices {
        observer_poles.extend(eig(m)?);
    }
    let augmented = eig(&big)?;
    let mut union = controller_poles.clone();
    union.extend_from_slice(&observer_poles);
    let floor = error_floor(norm_bound(&big), &union);
    let (augmented_poles, max_rel_error) = matched(&union, &augmented, floor);
    Ok(SeparationReport {
        controller_poles,
        observer_poles,
        augmented_poles,
        max_rel_error,
    })
}
