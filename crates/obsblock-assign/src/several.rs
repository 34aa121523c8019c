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

use crate::{BlockingKind, BlockingSet, DesignError, GainFormula, Modes, StateFeedback};

/// One mode to block: its index in the spectrum and its null-space step's `vhat_i` and `g_i`
/// (either engine's step). A complex mode stands for its conjugate pair.
#[derive(Debug, Clone, Copy)]
pub struct ModeStep<'a> {
    /// Index of `lambda_i` in the spectrum.
    pub index: usize,
    /// `vhat_i`: zero on the blocking set, `(L - lambda_i I) vhat_i + B g_i = 0`.
    pub vhat: &'a DVector<C64>,
    /// `g_i`.
    pub g: &'a DVector<C64>,
}

/// The real factors of a several-mode gain, `F2 = left * right` (q x k times k x n), never
/// formed as a dense `q x n` matrix (the sparse engine keeps them as they are).
#[derive(Debug, Clone)]
pub struct SeveralModesFactors {
    /// q x k.
    pub left: DMatrix<f64>,
    /// k x n: the real and imaginary parts of the unit left eigenvectors.
    pub right: DMatrix<f64>,
    /// Imaginary parts dropped forming real factors (relative), see [`StateFeedback`].
    pub imaginary_residual: f64,
    /// The blocked eigenvalues, conjugates included (`k` of them), in the order of the factors.
    pub blocked: Vec<C64>,
    /// 2-norm condition number of the coupling matrix `W^T Vhat` (unit `w_i` and `vhat_i`).
    pub coupling_condition: f64,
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

/// Checks that `indices` (0-based, into `modes`) name each eigenvalue at most once, a complex
/// one standing for its conjugate pair, and that the list is not empty.
///
/// # Errors
/// [`DesignError::InvalidModes`] naming the first repeated mode (1-based).
pub fn distinct_modes(modes: &dyn Modes, indices: &[usize]) -> Result<(), DesignError> {
    if indices.is_empty() {
        return Err(DesignError::InvalidModes {
            reason: "no mode to block was given".into(),
        });
    }
    for (a, &p) in indices.iter().enumerate() {
        if let Some(&q) = indices[..a]
            .iter()
            .find(|&&q| q == p || modes.conjugate_of(q) == Some(p))
        {
            return Err(DesignError::InvalidModes {
                reason: format!(
                    "mode {} (lambda = {}) is listed twice{}",
                    p + 1,
                    obsblock_linalg::format::complex(modes.value(p)),
                    if q == p {
                        ""
                    } else {
                        " (a complex mode stands for its conjugate pair)"
                    }
                ),
            });
        }
    }
    Ok(())
}

/// Checks the count bound of blocking the modes `blocked` (index into `modes`, blocking set) of
/// a network of `n` nodes: their eigenvalues (conjugates counted) can be blocked only if there
/// are at most `n - |Z|` of them, `Z` the nodes where every `vhat_i` vanishes. Each `vhat_i` vanishes on
/// its blocking set, and at a cutset on the compromised side `V_2` too (`L[V_2, V_2] - lambda I`
/// is nonsingular there and `V_2` holds no actuator); `Z` is the intersection of those sets.
/// Both engines call it before forming the gain.
///
/// # Errors
/// [`DesignError::InvalidModes`] with the bound.
pub fn blockable_count(
    n: usize,
    modes: &dyn Modes,
    blocked: &[(usize, &BlockingSet)],
) -> Result<(), DesignError> {
    if blocked.len() < 2 {
        return Ok(());
    }
    let hidden: usize = blocked
        .iter()
        .map(|&(i, _)| if modes.is_real(i) { 1 } else { 2 })
        .sum();
    let zero_set = |b: &BlockingSet| -> std::collections::BTreeSet<usize> {
        let mut z: std::collections::BTreeSet<usize> = b.nodes.iter().copied().collect();
        if let BlockingKind::Cutset {
            compromised_side, ..
        } = &b.kind
        {
            z.extend(compromised_side.iter().copied());
        }
        z
    };
    let common = blocked[1..]
        .iter()
        .fold(zero_set(blocked[0].1), |z, &(_, b)| {
            z.intersection(&zero_set(b)).copied().collect()
        });
    let z = common.len();
    if hidden > n.saturating_sub(z) {
        return Err(DesignError::InvalidModes {
            reason: format!(
                "{hidden} eigenvalues (conjugates counted) cannot all be blocked: every blocked \
                 eigenvector vanishes on the same {z} node(s) (the blocking sets, and a cutset's \
                 compromised side), so at most n - {z} = {} of them are independent; block fewer modes",
                n.saturating_sub(z)
            ),
        });
    }
    Ok(())
}

/// The gain that blocks every mode of `modes` (each complex one with its conjugate) and keeps
/// every other eigenpair of `spectrum`, with `F2` formed (q x n).
///
/// # Errors
/// As [`several_modes_factors`].
pub fn several_modes_feedback<B: Backend>(
    backend: &B,
    spectrum: &dyn Modes,
    modes: &[ModeStep<'_>],
) -> Result<SeveralModesFeedback, DesignError> {
    let factors = several_modes_factors(backend, spectrum, modes)?;
    Ok(SeveralModesFeedback {
        gain: StateFeedback {
            f2: &factors.left * &factors.right,
            left: factors.left,
            right: factors.right,
            formula: GainFormula::LowRank,
            imaginary_residual: factors.imaginary_residual,
            off_actuator_residual: 0.0,
        },
        blocked: factors.blocked,
        coupling_condition: factors.coupling_condition,
    })
}

/// The real factors of the gain that blocks every mode of `modes` and keeps every other
/// eigenpair of `spectrum`, in `O(k^2 n)`.
///
/// # Errors
/// [`DesignError::InvalidModes`] for an empty list or a mode listed twice (or with its
/// conjugate), [`DesignError::InvalidPlant`] for steps of different sizes;
/// [`DesignError::CouplingSingular`] when the coupling matrix' condition number exceeds
/// [`COUPLING_CONDITION_LIMIT`].
pub fn several_modes_factors<B: Backend>(
    backend: &B,
    spectrum: &dyn Modes,
    modes: &[ModeStep<'_>],
) -> Result<SeveralModesFactors, DesignError> {
    let invalid = |reason: String| DesignError::InvalidPlant { reason };
    let indices: Vec<usize> = modes.iter().map(|m| m.index).collect();
    distinct_modes(spectrum, &indices)?;
    let q = modes[0].g.len();
    let mut columns: Vec<Column> = Vec::new();
    for m in modes {
        let pair = spectrum.conjugate_of(m.index);
        if m.g.len() != q {
            return Err(invalid(
                "the null-space steps are for different numbers of actuators".into(),
            ));
        }
        let w = spectrum.left_vector(m.index);
        let w = &w / C64::new(w.norm(), 0.0);
        if m.vhat.len() != w.len() {
            return Err(invalid(format!(
                "the null-space step of mode {} is for {} nodes, the spectrum for {}",
                m.index + 1,
                m.vhat.len(),
                w.len()
            )));
        }
        let (vhat, g) = (m.vhat.clone(), m.g.clone());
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
    Ok(SeveralModesFactors {
        left,
        right,
        imaginary_residual: (dropped / scale).max(w_imaginary),
        blocked,
        coupling_condition,
    })
}
