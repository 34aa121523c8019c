//! State feedback that blocks several modes at once (issue 14). For a set `Pi` of simple
//! eigenvalues of `L`, closed under conjugation, each with its own null-space step (`vhat_i`
//! zero on the blocking set, `(L - lambda_i I) vhat_i + B g_i = 0`):
//!
//! `F2 = G (W^T Vhat)^{-1} W^T`, `G = [g_i]`, `Vhat = [vhat_i]`, `W = [w_i]` (left eigenvectors),
//!
//! of rank `k = |Pi|`. It keeps every other eigenpair, since `W^T v_j = 0` for `lambda_j` not in
//! `Pi`; and `F2 vhat_i = g_i`, so `(L + B F2) vhat_i = lambda_i vhat_i`. It needs the coupling
//! matrix `X = W^T Vhat` nonsingular; its condition number is reported, since `||F2||` grows with
//! it. For one mode it is the rank-one (rank-two for a pair) gain of [`crate::low_rank_factors`].
//!
//! The product is real for a conjugation-closed set with conjugate steps: the pair `(c, c')` of
//! conjugate columns contributes `u w^T + conj(u w^T) = 2 Re(u w^T)` with `u = G X^{-1} e_c`, so
//! the real factors are built from the first member of each pair only and `F2` is real exactly.
//!
//! At most `n - |Z|` eigenvalues can be blocked, `Z` the nodes where every `vhat_i` vanishes (the
//! blocking sets; at a cutset also its compromised side `V_2`): the `vhat_i` must be independent.
//! The adversary's unobservable subspace is `span(vhat_i)`.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::{Backend, C64};

use crate::{DesignError, GainFormula, Modes, NullSpaceStep, StateFeedback};

/// One mode to block: its index in the spectrum and its null-space step. A complex mode stands
/// for its conjugate pair.
#[derive(Debug, Clone, Copy)]
pub struct ModeStep<'a> {
    /// Index of `lambda_i` in the spectrum.
    pub index: usize,
    /// Its null-space step.
    pub step: &'a NullSpaceStep,
}

/// A gain blocking several modes, and how well-posed it was.
#[derive(Debug, Clone)]
pub struct SeveralModesFeedback {
    /// `F2` with its real factors (rank `k`).
    pub gain: StateFeedback,
    /// The blocked eigenvalues, conjugates included (`k` of them), in the order of the factors.
    pub blocked: Vec<C64>,
    /// 2-norm condition number of the coupling matrix `W^T Vhat` (unit `w_i` and `vhat_i`).
    pub coupling_condition: f64,
}

/// One column of `W`, `Vhat` and `G`; `pair_head` marks the first of a conjugate pair, whose
/// partner follows it.
struct Column {
    w: DVector<C64>,
    vhat: DVector<C64>,
    g: DVector<C64>,
    pair_head: bool,
}

/// Coupling matrices with a condition number above this are refused: `F2` would be dominated
/// by rounding (`1 / sqrt(eps)`, the point where half the digits are gone).
pub const COUPLING_CONDITION_LIMIT: f64 = 1e8;

/// The gain that blocks every mode of `modes` (each complex one with its conjugate) and keeps
/// every other eigenpair of `spectrum`.
///
/// # Errors
/// [`DesignError::InvalidPlant`] for an empty list, a mode listed twice (or with its conjugate),
/// or steps for different numbers of actuators; [`DesignError::CouplingSingular`] when the
/// coupling matrix' condition number exceeds [`COUPLING_CONDITION_LIMIT`].
pub fn several_modes_feedback<B: Backend>(
    backend: &B,
    spectrum: &dyn Modes,
    modes: &[ModeStep<'_>],
) -> Result<SeveralModesFeedback, DesignError> {
    let invalid = |reason: String| DesignError::InvalidPlant { reason };
    let first = modes
        .first()
        .ok_or_else(|| invalid("no mode to block was given".into()))?;
    let q = first.step.g.len();
    let mut seen: Vec<usize> = Vec::new();
    let mut columns: Vec<Column> = Vec::new();
    for m in modes {
        let pair = spectrum.conjugate_of(m.index);
        if seen.contains(&m.index) || pair.is_some_and(|c| seen.contains(&c)) {
            return Err(invalid(format!(
                "mode {} (lambda = {}) is listed twice (a complex mode stands for its conjugate pair)",
                m.index + 1,
                obsblock_linalg::format::complex(spectrum.value(m.index))
            )));
        }
        if m.step.g.len() != q {
            return Err(invalid(
                "the null-space steps are for different numbers of actuators".into(),
            ));
        }
        seen.push(m.index);
        seen.extend(pair);
        let w = spectrum.left_vector(m.index);
        let w = &w / C64::new(w.norm(), 0.0);
        if m.step.vhat.len() != w.len() {
            return Err(invalid(format!(
                "the null-space step of mode {} is for {} nodes, the spectrum for {}",
                m.index + 1,
                m.step.vhat.len(),
                w.len()
            )));
        }
        let (vhat, g) = (m.step.vhat.clone(), m.step.g.clone());
        let column = |w: DVector<C64>, vhat, g, pair_head| Column {
            w,
            vhat,
            g,
            pair_head,
        };
        if pair.is_some() {
            let conjugate = column(w.conjugate(), vhat.conjugate(), g.conjugate(), false);
            columns.push(column(w, vhat, g, true));
            columns.push(conjugate);
        } else {
            columns.push(column(w, vhat, g, false));
        }
    }
    let k = columns.len();
    let n = columns[0].w.len();
    let x = DMatrix::from_fn(k, k, |a, b| columns[a].w.dot(&columns[b].vhat));
    let singular = backend.singular_values(&x)?;
    let (largest, smallest) = (singular[0], singular[k - 1]);
    let coupling_condition = if smallest > 0.0 {
        largest / smallest
    } else {
        f64::INFINITY
    };
    let blocked: Vec<C64> = modes
        .iter()
        .flat_map(|m| {
            let z = spectrum.value(m.index);
            let conjugate = spectrum.conjugate_of(m.index).map(|_| z.conj());
            std::iter::once(z).chain(conjugate)
        })
        .collect();
    if coupling_condition > COUPLING_CONDITION_LIMIT {
        return Err(DesignError::CouplingSingular {
            modes: blocked,
            condition: coupling_condition,
        });
    }
    // U = G X^{-1}: solve X^T U^T = G^T.
    let g = DMatrix::from_fn(q, k, |j, c| columns[c].g[j]);
    let ut = backend.lu_complex(&x.transpose())?.solve(&g.transpose())?;
    // A real mode's column of U is real in exact arithmetic; what is dropped is measured.
    // (So is a real mode's unit left eigenvector, which the factors take the real part of.)
    let real: Vec<usize> = (0..k)
        .filter(|&c| !columns[c].pair_head && (c == 0 || !columns[c - 1].pair_head))
        .collect();
    let dropped = real
        .iter()
        .flat_map(|&c| (0..q).map(move |j| (c, j)))
        .map(|(c, j)| ut[(c, j)].im.abs())
        .fold(0.0, f64::max);
    let w_imaginary = real
        .iter()
        .flat_map(|&c| columns[c].w.iter().map(|z| z.im.abs()))
        .fold(0.0, f64::max);
    let scale = ut
        .iter()
        .map(|z| z.norm())
        .fold(f64::MIN_POSITIVE, f64::max);
    let mut left = DMatrix::<f64>::zeros(q, k);
    let mut right = DMatrix::<f64>::zeros(k, n);
    let mut c = 0;
    while c < k {
        let w = &columns[c].w;
        if columns[c].pair_head {
            // 2 Re(u w^T) = [2 Re u, -2 Im u] [Re w^T; Im w^T].
            for j in 0..q {
                left[(j, c)] = 2.0 * ut[(c, j)].re;
                left[(j, c + 1)] = -2.0 * ut[(c, j)].im;
            }
            for i in 0..n {
                right[(c, i)] = w[i].re;
                right[(c + 1, i)] = w[i].im;
            }
            c += 2;
        } else {
            for j in 0..q {
                left[(j, c)] = ut[(c, j)].re;
            }
            for i in 0..n {
                right[(c, i)] = w[i].re;
            }
            c += 1;
        }
    }
    Ok(SeveralModesFeedback {
        gain: StateFeedback {
            f2: &left * &right,
            left,
            right,
            formula: GainFormula::LowRank,
            imaginary_residual: (dropped / scale).max(w_imaginary),
            off_actuator_residual: 0.0,
        },
        blocked,
        coupling_condition,
    })
}
