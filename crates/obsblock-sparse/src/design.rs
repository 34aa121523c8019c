//! The whole sparse design: the window of modes, `lambda_p` by index or target, the blocking
//! set, the null-space step by bordered sparse solves, then the low-rank `F2` (and `F1`) with
//! their certificates.
//!
//! Which solver runs ([`SolverPath`]):
//! * by products alone ([`SolverPath::Krylov`]), for a mode by index: on a symmetric `L`,
//!   thick-restart Lanczos for the slowest modes and deflated conjugate gradients for the
//!   bordered solves; on a directed `L`, thick-restart Arnoldi on `L`, and
//!   Gauss–Seidel-preconditioned GMRES ([`crate::bordered`]) for the blocked modes' left
//!   vectors (one transposed solve each, in place of Arnoldi on `L^T`: at 10^6 nodes that run
//!   took as long as the one on `L`, beside it), their Newton steps and the null-space solves.
//!   `O(nnz + m n)` memory, so it reaches a million nodes on small-world networks and random
//!   directed ones, whose LU factors fill in.
//! * by factorizations ([`SolverPath::Lu`]), for any mode (a target value needs it):
//!   shift-invert Arnoldi on a sparse LU of `L - sigma I` and a sparse LU of the bordered matrix,
//!   up to [`LU_NODE_LIMIT`] nodes and [`LU_FLOP_LIMIT`] estimated operations per factorization.
//!
//! [`SolverPath::Auto`] takes products for a symmetric `L`, and for a directed one when a
//! factorization is estimated beyond the LU limits or beyond
//! [`crate::SHIFT_INVERT_PRODUCTS`] Arnoldi steps' worth of work (the rule `obsblock check`
//! uses): a random directed network of 2000 nodes, mean degree 6, already designs faster by
//! products, while a directed ring, whose crowded low spectrum defeats Arnoldi by products,
//! keeps its cheap factorization.

use nalgebra::DMatrix;
use obsblock_assign::DesignError;
use obsblock_assign::{ModeStep, Modes};
use obsblock_linalg::{C64, Faer};

use crate::bordered::BorderedSolver;
use crate::certificate::ClosedLoopOperator;
use crate::deflated::{CgParams, Deflation};
use crate::gmres::GmresParams;
use crate::lu::LuCost;
use crate::modes::{EigenMethod, EigenParams, ModeWindow};
use crate::null_space::{controllability_margin, input_basis};
use crate::{
    Certificate, LowRankGain, SparseError, SparseModes, SparseNullSpace, SparseNullSpaceParams,
    SparsePlant,
};

/// Networks above this many nodes are refused by the LU path (fill-in; see the `lu` module).
pub const LU_NODE_LIMIT: usize = 50_000;

/// The default [`SparseParams::gap_tolerance`], the dense engine's (`1e-8`): eigenvalues closer
/// than this times the scale count as one repeated eigenvalue.
pub const GAP_TOLERANCE: f64 = 1e-8;

/// The default [`SparseParams::lu_flop_limit`]. Measured on this project's 2-core machine
/// (shift LU plus Arnoldi): a directed Erdős–Rényi network of mean degree 6 estimates 1.6e10 at
/// 5000 nodes (3.4 s) and 1.2e11 at 10^4 (19 s), both taken; 9.8e11 at 2 * 10^4, refused, would
/// factor for many minutes in 6 GB. A 2-D grid of 10^6 nodes estimates only 1.2e10.
pub const LU_FLOP_LIMIT: f64 = 1.5e11;

/// How to choose `lambda_p`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SparseModeChoice {
    /// The slowest simple mode other than the consensus mode, by the rule the dense engine
    /// uses ([`obsblock_assign::slowest_nontrivial`]); the window grows until it holds one.
    #[default]
    SlowestNontrivial,
    /// The i-th (0-based) eigenvalue from the low end, ascending by real part (index 0 is the
    /// consensus mode of a Laplacian, index 1 the slowest nontrivial one).
    Index(usize),
    /// The eigenvalue nearest this value.
    Nearest(C64),
}

/// Which solver the design used or should use (the module doc has the rule of `Auto`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverPath {
    /// Products for a symmetric `L` and for a directed one whose LU would cost more than
    /// products; the LU otherwise, and for a mode by value.
    #[default]
    Auto,
    /// Products with `L` alone (a mode by index only): Lanczos and deflated conjugate gradients
    /// for a symmetric `L`, Arnoldi and preconditioned GMRES for a directed one.
    Krylov,
    /// Shift-invert Arnoldi and bordered sparse LU.
    Lu,
}

/// Every setting of a sparse design.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseParams {
    /// Which mode to block.
    pub mode: SparseModeChoice,
    /// Further modes to block with the same gain (issue 14), 0-based indices from the low end as
    /// in [`SparseModeChoice::Index`] (not with [`SparseModeChoice::Nearest`]). Their eigenpairs
    /// come from the same window; each gets its own blocking set and null-space step.
    pub also_block: Vec<usize>,
    /// Modes computed beyond those needed, to show that `lambda_p` is simple. Without sensors
    /// they are a window computed only to [`crate::LanczosParams::window_tolerance`] (they
    /// enter no gain); with sensors they widen the choice of `Lambda_D` and are computed to full
    /// accuracy. Default 1, the nearest mode above: in a crowded low spectrum every further one
    /// is slower to converge (10^6-node WS networks: 10-25% of the design time per extra mode).
    pub extra_modes: usize,
    /// At least this many modes (e.g. the `k` slowest for partial observer placement).
    pub min_modes: usize,
    /// Which solver.
    pub path: SolverPath,
    /// Eigensolver settings (the design sets [`crate::LanczosParams::accurate`] itself).
    pub eigen: EigenParams,
    /// Deflated CG settings (symmetric `L`, by products).
    pub cg: CgParams,
    /// GMRES settings (directed `L`, by products).
    pub gmres: GmresParams,
    /// Null-space tolerances.
    pub null_space: SparseNullSpaceParams,
    /// `lambda_p` must be at least `gap_tolerance * scale` from every other computed mode,
    /// after subtracting both residual bounds ([`SparseModes::separation`]; when a window mode's
    /// looser bound is what fails, the window is recomputed to full accuracy first).
    pub gap_tolerance: f64,
    /// Largest network for the LU path.
    pub lu_node_limit: usize,
    /// Largest estimated cost of one real LU factorization ([`LuCost::flops`]) the LU path
    /// takes on; above it the design fails at once instead of factoring for minutes (networks
    /// without small vertex separators, such as random directed ones, fill in almost densely).
    pub lu_flop_limit: f64,
}

impl Default for SparseParams {
    fn default() -> Self {
        Self {
            mode: SparseModeChoice::default(),
            also_block: Vec::new(),
            extra_modes: 1,
            min_modes: 0,
            path: SolverPath::Auto,
            eigen: EigenParams::default(),
            cg: CgParams::default(),
            gmres: GmresParams::default(),
            null_space: SparseNullSpaceParams::default(),
            gap_tolerance: GAP_TOLERANCE,
            lu_node_limit: LU_NODE_LIMIT,
            lu_flop_limit: LU_FLOP_LIMIT,
        }
    }
}

/// A sparse design: the computed modes, the blocked one, and its null-space step.
#[derive(Debug, Clone)]
pub struct SparseDesign {
    /// The plant.
    pub plant: SparsePlant,
    /// The computed modes (sorted like the dense spectrum).
    pub modes: SparseModes,
    /// Index of `lambda_p` among `modes` (equal to the dense index for [`SparseModeChoice::Index`]).
    pub index: usize,
    /// `lambda_p`.
    pub lambda: C64,
    /// Distance from `lambda_p` to the nearest other computed mode.
    pub gap: f64,
    /// The solver that ran.
    pub path: SolverPath,
    /// The null-space step (blocking at the compromised nodes).
    pub step: SparseNullSpace,
    /// The further modes blocked with the same gain ([`SparseParams::also_block`]), in order.
    pub also: Vec<SparseBlockedMode>,
}

/// A further blocked mode: its place among the computed modes and its null-space step.
#[derive(Debug, Clone)]
pub struct SparseBlockedMode {
    /// Index among the computed modes (the dense index).
    pub index: usize,
    /// The eigenvalue.
    pub lambda: C64,
    /// Distance to the nearest other computed mode.
    pub gap: f64,
    /// Its null-space step at its own blocking set.
    pub step: SparseNullSpace,
}

/// A state-feedback gain in low-rank form with its certificates.
#[derive(Debug, Clone)]
pub struct SparseStateFeedback {
    /// `F2 = left * right`.
    pub gain: LowRankGain,
    /// Residual certificates (of the first blocked mode).
    pub certificate: Certificate,
    /// The certificates of the further blocked modes, in the order of [`SparseDesign::also`].
    pub also_certificates: Vec<Certificate>,
    /// With several modes, the condition number of the coupling matrix `W^T Vhat`
    /// ([`obsblock_assign::several_modes_factors`]).
    pub coupling_condition: Option<f64>,
}

/// An output-feedback gain (Algorithm 1) with its certificates.
#[derive(Debug, Clone)]
pub struct SparseOutputFeedback {
    /// `Lambda_D` (h values, in sensor-column order of `V_h`).
    pub lambda_d: Vec<C64>,
    /// Their indices among the computed modes.
    pub lambda_d_indices: Vec<usize>,
    /// `F1` (q x h).
    pub f1: DMatrix<f64>,
    /// 2-norm condition number of `C_O V_h` with unit columns.
    pub condition: f64,
    /// Largest imaginary part dropped from `F1`, relative to `max |F1|`.
    pub imaginary_residual: f64,
    /// Residual certificates of the first blocked mode (kept = the members of `Lambda_D` that
    /// are not blocked).
    pub certificate: Certificate,
    /// The certificates of the further blocked modes, in the order of [`SparseDesign::also`].
    pub also_certificates: Vec<Certificate>,
}

impl SparseDesign {
    /// Compute the modes, choose `lambda_p`, and run the null-space step at the compromised nodes.
    pub fn new(plant: SparsePlant, params: &SparseParams) -> Result<Self, SparseError> {
        Self::with_blocking(plant, params, &mut |plant, _, _| {
            Ok(plant.compromised().to_vec())
        })
    }

    /// As [`SparseDesign::new`], blocking at the set `choose(plant, lambda_p, complex)` returns
    /// (the pipeline passes `obsblock_assign::BlockingSet::decide`: the compromised nodes or a
    /// minimum cutset, by the rule both engines share), called once per blocked mode, the first
    /// one first, then [`SparseParams::also_block`] in order.
    pub fn with_blocking(
        plant: SparsePlant,
        params: &SparseParams,
        choose: &mut BlockingChoice<'_>,
    ) -> Result<Self, SparseError> {
        let krylov = krylov_path(&plant, params, window_estimate(params))?;
        let n = plant.node_count();
        let mut eigen = params.eigen;
        eigen.method = method_of(krylov, plant.is_symmetric());
        if !params.also_block.is_empty() && matches!(params.mode, SparseModeChoice::Nearest(_)) {
            return Err(SparseError::Unsupported {
                reason:
                    "further modes to block are given by index; give the first one by index too"
                        .into(),
            });
        }
        if let Some(&i) = params.also_block.iter().find(|&&i| i >= n) {
            return Err(SparseError::NoSuchMode {
                index: i + 1,
                modes: n,
            });
        }
        // Every blocked mode is computed to full accuracy.
        let min_modes = params
            .also_block
            .iter()
            .map(|&i| i + 1)
            .fold(params.min_modes, usize::max);
        let window_params = SparseParams {
            min_modes,
            ..params.clone()
        };
        let (mut modes, p, window) = choose_mode(&plant, &window_params, eigen)?;
        let blocked: Vec<usize> = std::iter::once(p)
            .chain(params.also_block.iter().copied())
            .collect();
        if let Some(&i) = blocked.iter().find(|&&i| i >= modes.len()) {
            return Err(SparseError::NoSuchMode {
                index: i + 1,
                modes: modes.len(),
            });
        }
        let tolerance = params.gap_tolerance * plant.scale();
        // A directed L has no residual bound on its eigenvalues' errors (`separation` is the
        // plain gap): its window counts as close within its own residuals, with room to spare.
        let loose = (modes.accurate..modes.len())
            .map(|j| modes.worst_residual(j))
            .fold(0.0, f64::max)
            * plant.scale();
        let close = |modes: &SparseModes, i: usize| {
            let within = if modes.symmetric {
                modes.separation(i, plant.scale())
            } else {
                modes.gap(i) - 100.0 * loose
            };
            within < tolerance && modes.gap(i) >= tolerance
        };
        if modes.accurate < modes.len() && blocked.iter().any(|&i| close(&modes, i)) {
            // A close neighbour within the window's residual bound: compute it accurately.
            eigen.lanczos.accurate = None;
            modes = SparseModes::compute_sides(&plant, window, &eigen, false)?;
        }
        obsblock_assign::distinct_modes(&modes, &blocked)?;
        obsblock_graph::progress::report(|| {
            format!(
                "{} slowest modes computed; the null-space step of mode {}",
                modes.len(),
                p + 1
            )
        });
        let mut steps = Vec::with_capacity(blocked.len());
        for &i in &blocked {
            let gap = modes.gap(i);
            let step = block_mode(&plant, &mut modes, i, krylov, params, choose)?;
            steps.push(SparseBlockedMode {
                index: i,
                lambda: step.lambda,
                gap,
                step,
            });
        }
        let first = steps.remove(0);
        Ok(Self {
            plant,
            modes,
            index: p,
            lambda: first.lambda,
            gap: first.gap,
            path: if krylov {
                SolverPath::Krylov
            } else {
                SolverPath::Lu
            },
            step: first.step,
            also: steps,
        })
    }

    /// Every blocked mode, the first one first: index, `lambda`, null-space step.
    pub fn blocked(&self) -> impl Iterator<Item = (usize, C64, &SparseNullSpace)> {
        std::iter::once((self.index, self.lambda, &self.step))
            .chain(self.also.iter().map(|m| (m.index, m.lambda, &m.step)))
    }

    /// Indices of the accurately computed modes other than the blocked ones (and their conjugates).
    fn kept_indices(&self) -> Vec<usize> {
        let blocked: Vec<usize> = self
            .blocked()
            .flat_map(|(i, _, _)| std::iter::once(i).chain(self.modes.conjugate_of(i)))
            .collect();
        (0..self.modes.accurate)
            .filter(|i| !blocked.contains(i))
            .collect()
    }

    /// The low-rank state-feedback gain `F2` and its certificates, one per blocked mode (kept =
    /// every other accurately computed mode). One mode: the rank-one (rank-two for a pair) gain;
    /// several: `F2 = G (W^T Vhat)^{-1} W^T` ([`obsblock_assign::several_modes_factors`]).
    pub fn state_feedback(&self) -> Result<SparseStateFeedback, SparseError> {
        let (gain, coupling_condition) = if self.also.is_empty() {
            let w = self.modes.left_vector(self.index);
            let real = self.modes.is_real(self.index);
            (LowRankGain::new(&w, &self.step, real)?, None)
        } else {
            let steps: Vec<ModeStep<'_>> = self
                .blocked()
                .map(|(index, _, step)| ModeStep {
                    index,
                    vhat: &step.vhat,
                    g: &step.g,
                })
                .collect();
            let f = obsblock_assign::several_modes_factors(&Faer, &self.modes, &steps)?;
            let gain = LowRankGain {
                left: f.left,
                right: f.right,
                imaginary_residual: f.imaginary_residual,
            };
            (gain, Some(f.coupling_condition))
        };
        let kept = self.kept_indices();
        let kept_values: Vec<C64> = kept.iter().map(|&i| self.modes.values[i]).collect();
        let kept_vectors = self.modes.right.select_columns(kept.iter());
        let apply = |x: &[C64]| gain.apply_complex(x);
        let op = ClosedLoopOperator {
            plant: &self.plant,
            state_gain: &apply,
        };
        let norm = gain.frobenius_norm();
        let mut certificates = self.certify_blocked(&op, &kept_values, &kept_vectors, norm);
        let certificate = certificates.remove(0);
        Ok(SparseStateFeedback {
            gain,
            certificate,
            also_certificates: certificates,
            coupling_condition,
        })
    }

    /// One certificate per blocked mode (the first first) of the closed loop `op` with gain norm
    /// `norm`, each checking the same kept eigenpairs.
    pub(crate) fn certify_blocked(
        &self,
        op: &ClosedLoopOperator<'_>,
        kept_values: &[C64],
        kept_vectors: &DMatrix<C64>,
        norm: f64,
    ) -> Vec<Certificate> {
        self.blocked()
            .map(|(index, lambda, step)| {
                let v = self.modes.right_vector(index);
                op.certify(lambda, &step.vhat, &v, kept_values, kept_vectors, norm)
            })
            .collect()
    }

    /// Output feedback by Algorithm 1 (every blocked mode in `Lambda_D`) with `Lambda_D` given (matched to the nearest computed
    /// modes) or chosen greedily among the computed modes to keep `C_O V_h` best conditioned.
    pub fn output_feedback(
        &self,
        lambda_d: Option<&[C64]>,
        singular_tolerance: f64,
    ) -> Result<SparseOutputFeedback, SparseError> {
        crate::output_feedback::design(self, lambda_d, singular_tolerance)
    }
}

/// Chooses the blocking set from the plant, `lambda_p` and whether it is complex.
pub type BlockingChoice<'a> =
    dyn FnMut(&SparsePlant, C64, bool) -> Result<Vec<usize>, SparseError> + 'a;

/// The null-space step of mode `p` of `modes` at the blocking set `choose` returns: the
/// conditions of Theorems 1-3 for that mode (simple, enough actuators, controllable), then the
/// `q - 1` bordered solves. For a directed `L` (or a mode by value) the bordered matrix's solver
/// (LU or GMRES) first refines the mode's eigenpair in `modes`.
fn block_mode(
    plant: &SparsePlant,
    modes: &mut SparseModes,
    p: usize,
    krylov: bool,
    params: &SparseParams,
    choose: &mut BlockingChoice<'_>,
) -> Result<SparseNullSpace, SparseError> {
    let tolerance = params.gap_tolerance * plant.scale();
    let separation = modes.separation(p, plant.scale());
    if separation < tolerance {
        return Err(DesignError::ModeNotSimple {
            lambda: modes.values[p],
            gap: separation,
            tolerance,
            role: "lambda_p",
        }
        .into());
    }
    let real = modes.is_real(p);
    let blocking_set = choose(plant, modes.values[p], !real)?;
    let q = plant.actuators().len();
    let need = obsblock_assign::actuators_needed(blocking_set.len(), !real);
    if q < need {
        return Err(DesignError::TooFewActuators {
            have: q,
            need,
            blocking_set: blocking_set.len(),
            complex: !real,
            cutset_would_need: None,
        }
        .into());
    }
    let bordered = if krylov && plant.is_symmetric() {
        None
    } else {
        let v = modes.right_vector(p);
        // Without a left vector, `conj(v)` borders `K` (see `refine_mode`).
        let w = if modes.has_left(p) {
            modes.left_vector(p)
        } else {
            v.map(|z| z.conj())
        };
        let gmres = krylov.then_some(params.gmres);
        let solver = BorderedSolver::new(plant, modes.values[p], (&v, &w), gmres)?;
        let (before, gap) = (modes.values[p], modes.gap(p));
        solver.refine_mode(modes, p)?;
        refined_within(modes, p, (before, gap), params.eigen.arnoldi.tolerance)?;
        Some(solver)
    };
    let lambda = modes.values[p];
    let v = modes.right_vector(p);
    let w = modes.left_vector(p);
    let margin = controllability_margin(plant, &w);
    if margin <= params.null_space.controllability_tolerance {
        return Err(DesignError::Uncontrollable {
            lambda,
            margin,
            tolerance: params.null_space.controllability_tolerance,
        }
        .into());
    }
    let inputs = input_basis(plant, &w);
    let (xs, solve_residual, solve_iterations) = match &bordered {
        None => deflated_solves(plant, modes, p, &inputs, &params.cg)?,
        Some(solver) => solver.null_solves(lambda, &v, &w, &inputs)?,
    };
    SparseNullSpace::assemble(
        plant,
        lambda,
        (&v, &w),
        &inputs,
        xs,
        &blocking_set,
        &params.null_space,
        solve_residual,
        solve_iterations,
    )
}

/// Mode `p` after its Newton steps, which started from the eigensolver's value `before` at
/// distance `gap` from the other computed modes: both residuals within `tolerance` (the left one
/// may have started from a bordered solve, not the eigensolver) and moved less than a quarter of
/// `gap`, so still the mode the eigensolver found; or why not.
pub(crate) fn refined_within(
    modes: &SparseModes,
    p: usize,
    (before, gap): (C64, f64),
    tolerance: f64,
) -> Result<(), SparseError> {
    let residual = modes.worst_residual(p);
    let moved = (modes.values[p] - before).norm();
    if residual <= tolerance && moved <= 0.25 * gap {
        return Ok(());
    }
    Err(SparseError::RefinementFailed {
        lambda: before,
        residual,
        tolerance,
        moved,
        gap,
    })
}

/// Whether a design with `params` runs by products alone (else by factorizations), by the rule
/// of the module doc, or why it can do neither: products asked for with a target value, or the
/// LU beyond its node limit or estimated factorization cost (checked before anything is
/// factored). `modes` is the size of the window to compute, for the cost of products.
pub(crate) fn krylov_path(
    plant: &SparsePlant,
    params: &SparseParams,
    modes: usize,
) -> Result<bool, SparseError> {
    let by_value = matches!(params.mode, SparseModeChoice::Nearest(_));
    match params.path {
        SolverPath::Krylov if by_value => Err(SparseError::Unsupported {
            reason:
                "by products the sparse engine finds the slowest modes only; a mode by value needs \
                     the LU path (shift-invert; solver lu or auto)"
                    .into(),
        }),
        SolverPath::Krylov => Ok(true),
        SolverPath::Auto if plant.is_symmetric() && !by_value => Ok(true),
        SolverPath::Auto if !by_value => {
            let n = plant.node_count();
            let m = crate::arnoldi::basis_size(modes, n, &params.eigen.arnoldi) as f64;
            let step = plant.nnz() as f64 + m * n as f64;
            let budget = params
                .lu_flop_limit
                .min(crate::SHIFT_INVERT_PRODUCTS * step);
            match lu_fits(plant, params, budget) {
                Ok(()) => Ok(false),
                Err(SparseError::Unsupported { .. } | SparseError::FactorsTooCostly { .. }) => {
                    Ok(true)
                }
                Err(e) => Err(e),
            }
        }
        SolverPath::Auto | SolverPath::Lu => {
            lu_fits(plant, params, params.lu_flop_limit).map(|()| false)
        }
    }
}

/// Whether the LU path may factor `plant`: within the node limit and the operation `limit`.
fn lu_fits(plant: &SparsePlant, params: &SparseParams, limit: f64) -> Result<(), SparseError> {
    let n = plant.node_count();
    if n > params.lu_node_limit {
        return Err(SparseError::Unsupported {
            reason: format!(
                "{n} nodes is above the LU path's limit of {} (sparse LU of L - sigma I fills in on networks \
                 without small separators); choose the mode by index to design by products",
                params.lu_node_limit
            ),
        });
    }
    let cost = LuCost::estimate(plant)?;
    if cost.flops > limit {
        return Err(SparseError::FactorsTooCostly {
            flops: cost.flops,
            entries: cost.entries,
            limit,
        });
    }
    Ok(())
}

/// The window a design computes, as far as is known before its modes: for the cost of products.
fn window_estimate(params: &SparseParams) -> usize {
    let index = match params.mode {
        SparseModeChoice::Index(i) => i,
        _ => 1,
    };
    let top = params.also_block.iter().copied().fold(index, usize::max);
    (top + 1).max(params.min_modes) + params.extra_modes
}

/// The eigensolver of a path.
pub(crate) fn method_of(krylov: bool, symmetric: bool) -> EigenMethod {
    match (krylov, symmetric) {
        (true, true) => EigenMethod::Lanczos,
        (true, false) => EigenMethod::Arnoldi,
        (false, _) => EigenMethod::ShiftInvert,
    }
}

/// Modes enough for `lambda_p` (and, with sensors, for the automatic `Lambda_D` window
/// [`obsblock_assign::lambda_d_window`]), and the index of `lambda_p` among them.
fn choose_mode(
    plant: &SparsePlant,
    params: &SparseParams,
    mut eigen: EigenParams,
) -> Result<(SparseModes, usize, ModeWindow), SparseError> {
    let n = plant.node_count();
    let h = plant.sensors().len();
    // Modes the blocked mode at index p (and the further ones) need computed accurately.
    let needed_for = |p: usize| {
        let top = params.also_block.iter().copied().fold(p, usize::max);
        let lambda_d = if h == 0 {
            0
        } else {
            obsblock_assign::lambda_d_window(top, h)
        };
        (p + 1).max(h).max(params.min_modes).max(lambda_d).min(n)
    };
    let slowest = |needed: usize, eigen: &mut EigenParams| {
        let k = (needed + params.extra_modes).min(n);
        // Without sensors no mode above the needed ones enters a gain (see `extra_modes`).
        eigen.lanczos.accurate = Some(if h == 0 { needed } else { k });
        ModeWindow::Slowest(k)
    };
    match params.mode {
        SparseModeChoice::Index(i) => {
            if i >= n {
                return Err(SparseError::NoSuchMode {
                    index: i + 1,
                    modes: n,
                });
            }
            let window = slowest(needed_for(i), &mut eigen);
            let modes = SparseModes::compute_sides(plant, window, &eigen, false)?;
            if i >= modes.len() {
                return Err(SparseError::NoSuchMode {
                    index: i + 1,
                    modes: modes.len(),
                });
            }
            Ok((modes, i, window))
        }
        SparseModeChoice::Nearest(z) => {
            let k = 1 + h.max(params.min_modes) + params.extra_modes;
            let window = ModeWindow::Nearest {
                target: z,
                count: k.min(n),
            };
            let modes = SparseModes::compute(plant, window, &eigen)?;
            let p = modes.nearest(z);
            Ok((modes, p, window))
        }
        SparseModeChoice::SlowestNontrivial => {
            let tolerance = params.gap_tolerance * plant.scale();
            let mut guess = 1.min(n - 1);
            loop {
                let window = slowest(needed_for(guess), &mut eigen);
                let modes = SparseModes::compute_sides(plant, window, &eigen, false)?;
                // The last computed mode's upper neighbour is unknown, unless it is mode n.
                let usable = if modes.len() == n { n } else { modes.len() - 1 };
                let found =
                    obsblock_assign::slowest_nontrivial(&modes, usable, tolerance, plant.scale());
                // The window grows every round, or the search ends: a window that cannot grow
                // (all of n - 1, or fewer modes than asked for came back) would repeat forever.
                let wider = (2 * guess + 1).min(n - 1).min(MAX_DEFAULT_SEARCH);
                match found {
                    Some(p) if needed_for(p) <= needed_for(guess) => {
                        return Ok((modes, p, window));
                    }
                    Some(p) => guess = p,
                    None if usable >= n || wider == guess => {
                        return Err(SparseError::InvalidPlant {
                            reason: format!(
                                "none of the {usable} slowest eigenvalues of L other than the consensus mode 0 is \
                                 simple, so none can be blocked by default; give a mode by index or value"
                            ),
                        });
                    }
                    None => guess = wider,
                }
            }
        }
    }
}

/// The default-mode search of [`SparseModeChoice::SlowestNontrivial`] gives up beyond this index.
const MAX_DEFAULT_SEARCH: usize = 64;

type Solves = (DMatrix<C64>, f64, usize);

/// The `q - 1` bordered solves by deflated CG (symmetric `L`), in lockstep.
fn deflated_solves(
    plant: &SparsePlant,
    modes: &SparseModes,
    p: usize,
    inputs: &DMatrix<C64>,
    cg: &CgParams,
) -> Result<Solves, SparseError> {
    let n = plant.node_count();
    let deflation = Deflation::for_mode(plant, modes, p)?;
    let rhs: Vec<Vec<f64>> = (0..inputs.ncols())
        .map(|j| {
            let mut b = vec![0.0; n];
            for (a, &r) in plant.actuators().iter().enumerate() {
                b[r] = -inputs[(a, j)].re;
            }
            b
        })
        .collect();
    let solutions = deflation.solve_all(&rhs, cg)?;
    let mut xs = DMatrix::<C64>::zeros(n, inputs.ncols());
    let mut residual: f64 = 0.0;
    let mut iterations = 0;
    for (j, s) in solutions.iter().enumerate() {
        for (i, &x) in s.x.iter().enumerate() {
            xs[(i, j)] = C64::new(x, 0.0);
        }
        residual = residual.max(s.residual);
        iterations += s.iterations;
    }
    Ok((xs, residual, iterations))
}
