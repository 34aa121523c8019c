//! The null-space step on the sparse path: the same mathematics as
//! `obsblock_assign::NullSpaceStep` with its default bordered method, without any dense `n x n`
//! matrix. The basis of `null([L - lambda_p I, B])` is `N1 = [v_p, x_1..x_{q-1}]`,
//! `N2 = [0, u_1..u_{q-1}]`, where the `u_j` span `{u : w_p^T B u = 0}` and `x_j` solves the
//! bordered system `(L - lambda I) x_j + conj(w_p) mu = -B u_j`, `v_p^H x_j = 0` (by deflated
//! conjugate gradients for symmetric `L`, by a sparse LU of the bordered matrix otherwise).
//! Then `N4` = rows of `N1` at the blocking set, and `h` in `null(N4)` by the rule both engines
//! share, [`obsblock_assign::DirectionProblem::choose`].

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::{Backend, C64, Faer, RankTolerance};

use crate::plant::norm_complex;
use crate::{SparseError, SparsePlant};

/// Tolerances of the null-space step (the dense path's defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparseNullSpaceParams {
    /// `lambda_p` counts as uncontrollable when `||B^T w_p|| / ||w_p||` is at most this.
    pub controllability_tolerance: f64,
    /// Singular values of `N4` below `rank_tolerance * sigma_max` count as zero.
    pub rank_tolerance: f64,
    /// How to choose `h` when `dim null(N4) > 1` (the rule both engines share).
    pub direction: obsblock_assign::DirectionRule,
}

impl Default for SparseNullSpaceParams {
    fn default() -> Self {
        Self {
            controllability_tolerance: 1e-10,
            rank_tolerance: 1e-10,
            direction: obsblock_assign::DirectionRule::ClosestToMode,
        }
    }
}

/// The result of the null-space step (dense `q`-sized pieces, `n x q` tall pieces).
#[derive(Debug, Clone)]
pub struct SparseNullSpace {
    /// `lambda_p`.
    pub lambda: C64,
    /// First `n` rows of the basis (n x q).
    pub n1: DMatrix<C64>,
    /// Last `q` rows of the basis (q x q).
    pub n2: DMatrix<C64>,
    /// The blocking set (0-based).
    pub blocking_set: Vec<usize>,
    /// Rows of `N1` at the blocking set.
    pub n4: DMatrix<C64>,
    /// Orthonormal basis of `null(N4)`.
    pub blocking_basis: DMatrix<C64>,
    /// The chosen `h`.
    pub h: DVector<C64>,
    /// `vhat = N1 h`: unit norm, first significant entry real positive, zero on the blocking set.
    pub vhat: DVector<C64>,
    /// `g = N2 h`: `(L - lambda I) vhat + B g = 0`.
    pub g: DVector<C64>,
    /// `||(L - lambda I) vhat + B g|| / (scale ||vhat||)`.
    pub residual: f64,
    /// `max |vhat_k|` over the blocking set.
    pub blocking_residual: f64,
    /// Largest relative residual of the `q - 1` bordered solves.
    pub solve_residual: f64,
    /// Krylov iterations spent on the bordered solves (0 for the LU path).
    pub solve_iterations: usize,
    /// `||F2||_F` of the one-mode state feedback under each `h` rule, when `dim null(N4) > 1`.
    pub rule_gains: Option<obsblock_assign::RuleGains>,
}

/// `||B^T w|| / ||w||`, the PBH controllability margin at a simple eigenvalue.
pub(crate) fn controllability_margin(plant: &SparsePlant, w: &DVector<C64>) -> f64 {
    plant
        .actuators()
        .iter()
        .map(|&r| w[r].norm_sqr())
        .sum::<f64>()
        .sqrt()
        / w.norm()
}

/// An orthonormal basis (q x (q-1)) of the inputs `u` with `c^T u = 0`, `c = B^T w`: the
/// orthogonal complement of `conj(c)`, by Gram–Schmidt (twice) of the unit vectors against it.
pub(crate) fn input_basis(plant: &SparsePlant, w: &DVector<C64>) -> DMatrix<C64> {
    let q = plant.actuators().len();
    let mut basis: Vec<DVector<C64>> = Vec::with_capacity(q);
    let c = DVector::from_iterator(q, plant.actuators().iter().map(|&r| w[r].conj()));
    basis.push(c.unscale(c.norm()));
    // Try the unit vectors in order of least overlap with conj(c).
    let mut order: Vec<usize> = (0..q).collect();
    order.sort_by(|&a, &b| c[a].norm().total_cmp(&c[b].norm()));
    for &e in &order {
        if basis.len() == q {
            break;
        }
        let mut u = DVector::<C64>::zeros(q);
        u[e] = C64::new(1.0, 0.0);
        for _pass in 0..2 {
            for b in &basis {
                let proj = b.dotc(&u);
                u -= b * proj;
            }
        }
        let nrm = u.norm();
        if nrm > 1e-8 {
            basis.push(u.unscale(nrm));
        }
    }
    DMatrix::from_fn(q, q - 1, |i, j| basis[j + 1][i])
}

impl SparseNullSpace {
    /// Assemble the step from the particular solutions `xs` (n x (q-1)) for the `inputs`
    /// (q x (q-1)), then choose `h` and normalise exactly as the dense path does.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn assemble(
        plant: &SparsePlant,
        lambda: C64,
        (v, w): (&DVector<C64>, &DVector<C64>),
        inputs: &DMatrix<C64>,
        xs: DMatrix<C64>,
        blocking_set: &[usize],
        params: &SparseNullSpaceParams,
        solve_residual: f64,
        solve_iterations: usize,
    ) -> Result<Self, SparseError> {
        let n = plant.node_count();
        let q = plant.actuators().len();
        let mut n1 = DMatrix::<C64>::zeros(n, q);
        let mut n2 = DMatrix::<C64>::zeros(q, q);
        n1.column_mut(0).copy_from(v);
        for j in 0..q - 1 {
            n1.column_mut(j + 1).copy_from(&xs.column(j));
            n2.column_mut(j + 1).copy_from(&inputs.column(j));
        }
        let n4 = n1.select_rows(blocking_set.iter());
        let svd = Faer.svd_complex(&n4)?;
        let sigma_max = svd.s.iter().copied().fold(0.0, f64::max);
        let threshold = RankTolerance::Relative(params.rank_tolerance).threshold(
            n4.nrows(),
            n4.ncols(),
            sigma_max,
        );
        let rank = svd.s.iter().filter(|&&s| s > threshold).count();
        if rank == q {
            let sigma_min = svd.s.iter().copied().fold(f64::INFINITY, f64::min);
            return Err(obsblock_assign::DesignError::NoBlockingDirection {
                lambda,
                sigma_min: sigma_min / sigma_max,
            }
            .into());
        }
        let blocking_basis = svd.v.columns(rank, q - rank).into_owned();
        let direction = obsblock_assign::DirectionProblem {
            n1: &n1,
            n2: &n2,
            blocking_basis: &blocking_basis,
            lambda,
            v_p: v,
            w_p: w,
            real: lambda.im == 0.0,
        }
        .choose(params.direction)?;
        let (h, vhat) = (direction.h, direction.vhat);
        let g = &n2 * &h;
        let mut r = vec![C64::new(0.0, 0.0); n];
        plant.apply_complex(vhat.as_slice(), &mut r);
        for (ri, z) in r.iter_mut().zip(vhat.iter()) {
            *ri -= z * lambda;
        }
        for (j, &a) in plant.actuators().iter().enumerate() {
            r[a] += g[j];
        }
        let rn = norm_complex(&r);
        let residual = rn / (plant.scale().max(f64::MIN_POSITIVE) * vhat.norm());
        let blocking_residual = blocking_set
            .iter()
            .map(|&k| vhat[k].norm())
            .fold(0.0, f64::max);
        Ok(Self {
            lambda,
            n1,
            n2,
            blocking_set: blocking_set.to_vec(),
            n4,
            blocking_basis,
            h,
            vhat,
            g,
            residual,
            blocking_residual,
            solve_residual,
            solve_iterations,
            rule_gains: direction.gains,
        })
    }

    /// Dimension of `null(N4)`.
    pub fn freedom(&self) -> usize {
        self.blocking_basis.ncols()
    }
}
