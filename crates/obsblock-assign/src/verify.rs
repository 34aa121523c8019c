//! Independent checks of a design, returned with it. Nothing here trusts the formulas that built
//! the gain: every number is recomputed from the closed-loop matrix `L_cl = L + B F` (state-space
//! gain `F` = `F2`, or `F1 C_O`).
//!
//! Costs: the certificates (eigen-residuals of the kept pairs, `C_A vhat`, the PBH residual at the
//! blocked mode) are `O(nnz(L) k + q n k)` for `k` kept pairs; the closed-loop spectrum and the PBH
//! singular values are `O(n^3)` each and run by default only up to [`VerifyParams::dense_limit`];
//! the PBH test at every other mode is `O(n^4)` and runs by default only up to
//! [`VerifyParams::all_modes_limit`].

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::Plant;

/// Whether to compute an optional (expensive) part of the verification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Extra {
    /// Up to the size limit in [`VerifyParams`].
    #[default]
    Auto,
    /// Always.
    Always,
    /// Never.
    Never,
}

impl Extra {
    fn wanted(self, n: usize, limit: usize) -> bool {
        match self {
            Self::Auto => n <= limit,
            Self::Always => true,
            Self::Never => false,
        }
    }
}

/// What to verify and how strictly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerifyParams {
    /// Compute the closed-loop spectrum (and the stability flag).
    pub closed_loop_spectrum: Extra,
    /// Compute the smallest singular value of the PBH matrix at the blocked mode.
    pub pbh_blocked: Extra,
    /// Compute the PBH singular values at every other closed-loop mode.
    pub pbh_all_modes: Extra,
    /// Size limit for the `O(n^3)` extras under [`Extra::Auto`].
    pub dense_limit: usize,
    /// Size limit for the `O(n^4)` all-modes PBH test under [`Extra::Auto`].
    pub all_modes_limit: usize,
    /// A mode counts as unstable when its real part exceeds `unstable_tolerance * scale`.
    pub unstable_tolerance: f64,
}

impl Default for VerifyParams {
    fn default() -> Self {
        Self {
            closed_loop_spectrum: Extra::Auto,
            pbh_blocked: Extra::Auto,
            pbh_all_modes: Extra::Auto,
            dense_limit: 500,
            all_modes_limit: 60,
            unstable_tolerance: 1e-9,
        }
    }
}

/// One eigenvalue the design promised to keep, and how well it was kept.
#[derive(Debug, Clone, PartialEq)]
pub struct KeptEigenvalue {
    /// The open-loop eigenvalue of `L`.
    pub lambda: C64,
    /// `||L_cl v - lambda v|| / (scale ||v||)` for its promised eigenvector.
    pub residual: f64,
    /// Distance to the nearest closed-loop eigenvalue, relative to `scale` (with the spectrum).
    pub eigenvalue_error: Option<f64>,
}

/// Closed-loop stability (modes are the negatives of the eigenvalues of `L_cl`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// Largest real part of the closed-loop modes `-eig(L_cl)`.
    pub max_mode_real_part: f64,
    /// No mode has a positive real part beyond the tolerance (the consensus mode at 0 is allowed).
    pub stable: bool,
    /// Stable, but a mode sits on the imaginary axis within the tolerance (the consensus mode
    /// at 0 of a Laplacian): bounded, not decaying.
    pub marginal: bool,
}

impl Stability {
    /// `stable`, `marginal` or `unstable`.
    pub fn verdict(&self) -> &'static str {
        match (self.stable, self.marginal) {
            (false, _) => "unstable",
            (true, true) => "marginal",
            (true, false) => "stable",
        }
    }
}

/// The one threshold a design's certificates are judged by: relative residuals and PBH
/// margins at most `1e3 * eps * max(n, 10) * (1 + gain_norm / scale)` count as zero. Rounding
/// in an `n`-term product of the closed loop `L + B F` is about `eps * n * (||L|| + ||F||)`;
/// the factor `1e3` leaves room for the conditioning of the eigenvectors.
pub fn certificate_tolerance(n: usize, scale: f64, gain_norm: f64) -> f64 {
    let scale = scale.max(f64::MIN_POSITIVE);
    1e3 * f64::EPSILON * n.max(10) as f64 * (1.0 + gain_norm / scale)
}

/// Closed-loop eigenvalues within this relative distance (times `scale`) of `lambda_p` count
/// as copies of it ([`Verification::blocked_multiplicity`]): a defective double eigenvalue
/// splits by about `sqrt(eps)` under rounding.
pub const MULTIPLICITY_TOLERANCE: f64 = 1e-6;

/// Everything checked about one design.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// The kept eigenvalues, with residuals.
    pub kept: Vec<KeptEigenvalue>,
    /// Largest kept residual.
    pub max_kept_residual: f64,
    /// Largest kept eigenvalue error (with the spectrum).
    pub max_eigenvalue_error: Option<f64>,
    /// `||L_cl vhat - lambda_p vhat|| / (scale ||vhat||)`.
    pub blocked_residual: f64,
    /// `||C_A vhat|| / ||vhat||`: zero means the adversary cannot see the mode.
    pub adversary_residual: f64,
    /// `||C_A v_p|| / ||v_p||` in the open loop: how visible the mode was before.
    pub open_loop_adversary_margin: f64,
    /// `||[L_cl - lambda_p I; C_A] vhat|| / (scale ||vhat||)`: an upper bound on the relative PBH margin.
    pub pbh_certificate: f64,
    /// Smallest singular value of `[L_cl - lambda_p I; C_A]` relative to its largest.
    pub pbh_blocked: Option<f64>,
    /// The smallest relative PBH margin over the other closed-loop modes, and where.
    pub pbh_other_modes: Option<(f64, C64)>,
    /// Eigenvalues of `L_cl`, ascending by real part.
    pub closed_loop_eigenvalues: Option<Vec<C64>>,
    /// Stability of the closed loop (with the spectrum).
    pub stability: Option<Stability>,
    /// Frobenius norm of the gain.
    pub gain_norm: f64,
    /// How many closed-loop eigenvalues lie within [`MULTIPLICITY_TOLERANCE`] of `lambda_p`
    /// (with the closed-loop spectrum). A proper design has one; more means another
    /// eigenvector of `lambda_p` may still be seen by the adversary.
    pub blocked_multiplicity: Option<usize>,
    /// [`certificate_tolerance`] of this design.
    pub tolerance: f64,
}

/// The closed-loop facts a verification needs.
#[derive(Debug)]
pub struct ClosedLoop<'a> {
    /// State-space gain `F` (q x n) with `L_cl = L + B F`.
    pub gain: &'a DMatrix<f64>,
    /// Norm reported for the designed gain (F1 or F2, not F1 C_O).
    pub gain_norm: f64,
    /// The blocked eigenvalue.
    pub lambda_p: C64,
    /// Its closed-loop eigenvector `vhat`.
    pub vhat: &'a DVector<C64>,
    /// Open-loop eigenvector of the blocked mode.
    pub v_p: &'a DVector<C64>,
    /// Promised eigenvalues other than the blocked one(s).
    pub kept_values: Vec<C64>,
    /// Their eigenvectors, as columns (borrowed: several blocked modes of one gain share them).
    pub kept_vectors: &'a DMatrix<C64>,
    /// The other eigenvalues the same gain blocks (several modes at once; empty for one): the
    /// PBH test of the other closed-loop modes skips them, as it skips `lambda_p`.
    pub also_blocked: Vec<C64>,
}

impl Verification {
    /// Check the closed loop `L + B F` of `cl` on `plant`: both engines verify small designs
    /// with this one routine (the sparse engine below [`VerifyParams::dense_limit`] nodes).
    pub fn compute<B: Backend>(
        backend: &B,
        plant: &Plant,
        cl: &ClosedLoop<'_>,
        params: &VerifyParams,
    ) -> Result<Self, crate::DesignError> {
        let mut one = Self::compute_each(backend, plant, std::slice::from_ref(cl), params)?;
        Ok(one.remove(0))
    }

    /// [`Verification::compute`] for several blocked modes of one gain (every `loops[i].gain`
    /// the same matrix): the closed-loop spectrum, the costly part, is computed once for all.
    ///
    /// # Errors
    /// [`crate::DesignError::InvalidModes`] when the loops do not share one gain; as
    /// [`Verification::compute`] otherwise.
    pub fn compute_each<B: Backend>(
        backend: &B,
        plant: &Plant,
        loops: &[ClosedLoop<'_>],
        params: &VerifyParams,
    ) -> Result<Vec<Self>, crate::DesignError> {
        let Some(first) = loops.first() else {
            return Ok(Vec::new());
        };
        if loops
            .iter()
            .any(|cl| !std::ptr::eq(cl.gain, first.gain) && cl.gain != first.gain)
        {
            return Err(crate::DesignError::InvalidModes {
                reason: "the verifications of several blocked modes must share one gain".into(),
            });
        }
        let n = plant.node_count();
        let scale = plant.scale().max(f64::MIN_POSITIVE);
        let l_cl = plant.closed_loop(first.gain);
        let (closed, stability) = if params.closed_loop_spectrum.wanted(n, params.dense_limit) {
            let mut values: Vec<C64> = backend
                .eigen(&l_cl, EigenVectors::None)?
                .values
                .iter()
                .copied()
                .collect();
            values.sort_by(|a, b| a.re.total_cmp(&b.re).then(b.im.total_cmp(&a.im)));
            let max_mode_real_part = values
                .iter()
                .map(|z| -z.re)
                .fold(f64::NEG_INFINITY, f64::max);
            let stable = max_mode_real_part <= params.unstable_tolerance * scale;
            let marginal = stable && max_mode_real_part >= -params.unstable_tolerance * scale;
            (
                Some(values),
                Some(Stability {
                    max_mode_real_part,
                    stable,
                    marginal,
                }),
            )
        } else {
            (None, None)
        };
        // The complex copy of L_cl only when a PBH matrix is formed (n^2 complex entries).
        let needs_pbh = params.pbh_blocked.wanted(n, params.dense_limit)
            || (closed.is_some() && params.pbh_all_modes.wanted(n, params.all_modes_limit));
        let l_cl_c = if needs_pbh {
            l_cl.map(|x| C64::new(x, 0.0))
        } else {
            DMatrix::zeros(0, 0)
        };
        let shared = Shared {
            closed,
            stability,
            l_cl_c,
            product: ClosedLoopProduct::new(plant, first.gain),
        };
        loops
            .iter()
            .map(|cl| Self::of_mode(backend, plant, cl, params, &shared))
            .collect()
    }

    /// The checks of one blocked mode, given what its loop shares with the others.
    fn of_mode<B: Backend>(
        backend: &B,
        plant: &Plant,
        cl: &ClosedLoop<'_>,
        params: &VerifyParams,
        shared: &Shared<'_>,
    ) -> Result<Self, crate::DesignError> {
        let n = plant.node_count();
        let scale = plant.scale().max(f64::MIN_POSITIVE);
        let Shared {
            closed,
            stability,
            l_cl_c,
            product,
        } = shared;
        // Kept pairs: ||L_cl v - lambda v|| column by column.
        let applied = product.apply(cl.kept_vectors);
        let kept_res: Vec<f64> = (0..cl.kept_values.len())
            .map(|c| {
                let v = cl.kept_vectors.column(c);
                (applied.column(c) - v * cl.kept_values[c]).norm() / (scale * v.norm())
            })
            .collect();
        let vhat_m = DMatrix::from_column_slice(n, 1, cl.vhat.as_slice());
        let av = product.apply(&vhat_m);
        let blocked_vec = av.column(0) - cl.vhat * cl.lambda_p;
        let vnorm = cl.vhat.norm();
        let blocked_residual = blocked_vec.norm() / (scale * vnorm);
        let ca_vhat = cl.vhat.select_rows(plant.compromised().iter()).norm();
        let adversary_residual = ca_vhat / vnorm;
        let pbh_certificate =
            (blocked_vec.norm_squared() + ca_vhat * ca_vhat).sqrt() / (scale * vnorm);
        let open_loop_adversary_margin = plant.visibility(cl.v_p);
        let errors = closed
            .as_ref()
            .map(|values| match_errors(&cl.kept_values, values, scale));
        let kept: Vec<KeptEigenvalue> = cl
            .kept_values
            .iter()
            .enumerate()
            .map(|(c, &lambda)| KeptEigenvalue {
                lambda,
                residual: kept_res[c],
                eigenvalue_error: errors.as_ref().map(|e| e[c]),
            })
            .collect();
        let max_kept_residual = kept_res.iter().copied().fold(0.0, f64::max);
        let max_eigenvalue_error = errors.map(|e| e.iter().copied().fold(0.0, f64::max));

        let pbh_blocked = if params.pbh_blocked.wanted(n, params.dense_limit) {
            Some(pbh_margin(backend, plant, l_cl_c, cl.lambda_p)?)
        } else {
            None
        };
        let pbh_other_modes = match closed {
            Some(values) if params.pbh_all_modes.wanted(n, params.all_modes_limit) => {
                let mut worst: Option<(f64, C64)> = None;
                let blocked = |mu: C64| {
                    std::iter::once(cl.lambda_p)
                        .chain(cl.also_blocked.iter().copied())
                        .any(|z| {
                            (mu - z).norm() <= 1e-8 * scale
                                || (mu - z.conj()).norm() <= 1e-8 * scale
                        })
                };
                for &mu in values {
                    if blocked(mu) {
                        continue;
                    }
                    let m = pbh_margin(backend, plant, l_cl_c, mu)?;
                    if worst.is_none_or(|(w, _)| m < w) {
                        worst = Some((m, mu));
                    }
                }
                worst
            }
            _ => None,
        };
        let blocked_multiplicity = closed.as_ref().map(|values| {
            values
                .iter()
                .filter(|&&mu| (mu - cl.lambda_p).norm() <= MULTIPLICITY_TOLERANCE * scale)
                .count()
        });
        Ok(Self {
            blocked_multiplicity,
            tolerance: certificate_tolerance(n, scale, cl.gain_norm),
            kept,
            max_kept_residual,
            max_eigenvalue_error,
            blocked_residual,
            adversary_residual,
            open_loop_adversary_margin,
            pbh_certificate,
            pbh_blocked,
            pbh_other_modes,
            closed_loop_eigenvalues: closed.clone(),
            stability: *stability,
            gain_norm: cl.gain_norm,
        })
    }
}

/// What the verifications of one gain's blocked modes share: the closed-loop spectrum and
/// stability (where computed), the complex closed loop for the PBH tests (empty when none is
/// formed), and the product with the closed loop.
struct Shared<'a> {
    closed: Option<Vec<C64>>,
    stability: Option<Stability>,
    l_cl_c: DMatrix<C64>,
    product: ClosedLoopProduct<'a>,
}

/// `(L + B F) V` for the verification's blocks of vectors. When `L` has at most `n^2 / 8`
/// nonzeros they are gathered by row once, and each column of `V` is multiplied with contiguous
/// access (`O(nnz)` per column instead of a dense `O(n^2)` product).
/// Row offsets into the entries, and the `(column, value)` nonzeros of `L` row by row.
type RowForm = (Vec<usize>, Vec<(usize, f64)>);

struct ClosedLoopProduct<'a> {
    plant: &'a Plant,
    gain: &'a DMatrix<f64>,
    /// `L` by rows; `None`: dense `L`.
    rows: Option<RowForm>,
}

impl<'a> ClosedLoopProduct<'a> {
    fn new(plant: &'a Plant, gain: &'a DMatrix<f64>) -> Self {
        let l = plant.laplacian();
        let n = l.nrows();
        let nnz = l.iter().filter(|x| **x != 0.0).count();
        let rows = (nnz <= n * n / 8).then(|| {
            let mut offsets = Vec::with_capacity(n + 1);
            let mut entries = Vec::with_capacity(nnz);
            offsets.push(0);
            for i in 0..n {
                entries.extend((0..n).filter_map(|j| {
                    let a = l[(i, j)];
                    (a != 0.0).then_some((j, a))
                }));
                offsets.push(entries.len());
            }
            (offsets, entries)
        });
        Self { plant, gain, rows }
    }

    fn apply(&self, v: &DMatrix<C64>) -> DMatrix<C64> {
        let l = self.plant.laplacian();
        let n = l.nrows();
        let mut out = match &self.rows {
            Some((offsets, entries)) => {
                let mut out = DMatrix::<C64>::zeros(n, v.ncols());
                for (vc, mut oc) in v.column_iter().zip(out.column_iter_mut()) {
                    for i in 0..n {
                        oc[i] = entries[offsets[i]..offsets[i + 1]]
                            .iter()
                            .map(|&(j, a)| vc[j] * a)
                            .sum();
                    }
                }
                out
            }
            None => l.map(|x| C64::new(x, 0.0)) * v,
        };
        let fv = self.gain.map(|x| C64::new(x, 0.0)) * v;
        for (j, &r) in self.plant.actuators().iter().enumerate() {
            for c in 0..v.ncols() {
                out[(r, c)] += fv[(j, c)];
            }
        }
        out
    }
}

/// For each promised eigenvalue, the distance to its closed-loop partner (greedy nearest without reuse).
fn match_errors(promised: &[C64], computed: &[C64], scale: f64) -> Vec<f64> {
    let mut used = vec![false; computed.len()];
    promised
        .iter()
        .map(|&z| {
            let best = (0..computed.len()).filter(|&i| !used[i]).min_by(|&a, &b| {
                (computed[a] - z)
                    .norm()
                    .total_cmp(&(computed[b] - z).norm())
            });
            match best {
                Some(i) => {
                    used[i] = true;
                    (computed[i] - z).norm() / scale
                }
                None => f64::INFINITY,
            }
        })
        .collect()
}

/// `sigma_min / sigma_max` of `[L_cl - mu I; C_A]`.
fn pbh_margin<B: Backend>(
    backend: &B,
    plant: &Plant,
    l_cl: &DMatrix<C64>,
    mu: C64,
) -> Result<f64, crate::DesignError> {
    let n = plant.node_count();
    let m = plant.compromised().len();
    let mut p = DMatrix::<C64>::zeros(n + m, n);
    p.view_mut((0, 0), (n, n)).copy_from(l_cl);
    for i in 0..n {
        p[(i, i)] -= mu;
    }
    for (row, &s) in plant.compromised().iter().enumerate() {
        p[(n + row, s)] = C64::new(1.0, 0.0);
    }
    let s = backend.singular_values(&p)?;
    let hi = s.iter().copied().fold(0.0, f64::max);
    let lo = s.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(if hi > 0.0 { lo / hi } else { 0.0 })
}
