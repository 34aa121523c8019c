//! The null-space step shared by every approach (Algorithm 1, steps 2-4, in general labelling):
//! a basis `N = [N1; N2]` of `null([L - lambda_p I, B])`, its rows `N4` at the blocking set, a
//! direction `h` in `null(N4)`, and `vhat = N1 h` (zero on the blocking set), `g = N2 h`.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::{Backend, C64, LinalgError, RankTolerance};

use crate::scalar::{Field, to_c64_matrix};
use crate::{DesignError, DirectionProblem, DirectionRule, Modes, Plant, RuleGains, Spectrum};

/// How to compute the basis of `null([L - lambda_p I, B])`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NullSpaceMethod {
    /// One LU of the bordered matrix `[[L - lambda I, conj(w_p)], [v_p^H, 0]]` (order n+1) and
    /// `q - 1` solves: the basis is `v_p` (with zero input) plus the particular solutions for a
    /// basis of the inputs `u` with `w_p^T B u = 0`. About `2/3 n^3` flops, real arithmetic for a
    /// real `lambda_p`. Needs `lambda_p` simple; where the bordered matrix is singular to working
    /// precision all the same (weights over many orders of magnitude), the step falls back to
    /// [`NullSpaceMethod::Svd`] and records it in [`NullSpaceStep::method`].
    #[default]
    Bordered,
    /// The right singular vectors of a full SVD of `[L - lambda I, B]` (n x (n+q), complex): the
    /// textbook route, orthonormal, several times more expensive. Kept for cross-checks.
    Svd,
}

impl NullSpaceMethod {
    /// The method's name as reports print it (`bordered`, `svd`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Bordered => "bordered",
            Self::Svd => "svd",
        }
    }
}

/// The result of the null-space step for one mode and one blocking set.
#[derive(Debug, Clone)]
pub struct NullSpaceStep {
    /// The eigenvalue of `L` being blocked.
    pub lambda: C64,
    /// First `n` rows of the null-space basis (n x q).
    pub n1: DMatrix<C64>,
    /// Last `q` rows of the null-space basis (q x q).
    pub n2: DMatrix<C64>,
    /// The blocking set (0-based) whose rows make `N4`.
    pub blocking_set: Vec<usize>,
    /// Rows of `N1` at the blocking set.
    pub n4: DMatrix<C64>,
    /// Orthonormal basis of `null(N4)` (q x k, k >= 1).
    pub blocking_basis: DMatrix<C64>,
    /// The chosen direction `h` (so `vhat = N1 h`).
    pub h: DVector<C64>,
    /// The modified eigenvector: unit 2-norm, first significant entry real and positive.
    pub vhat: DVector<C64>,
    /// The actuation direction `g = N2 h`: `(L - lambda I) vhat + B g = 0`.
    pub g: DVector<C64>,
    /// `||(L - lambda I) vhat + B g|| / (scale ||vhat||)`: should be a few eps.
    pub residual: f64,
    /// `max |vhat_k|` over the blocking set: should be a few eps.
    pub blocking_residual: f64,
    /// How the basis was computed.
    pub method: NullSpaceMethod,
    /// `||F2||_F` of the one-mode state feedback under each `h` rule, when `dim null(N4) > 1`.
    pub rule_gains: Option<RuleGains>,
}

/// Tolerances of the null-space step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NullSpaceParams {
    /// How to compute the basis.
    pub method: NullSpaceMethod,
    /// `lambda_p` counts as uncontrollable when `||B^T w_p|| <= controllability_tolerance` for the
    /// unit left eigenvector (the PBH test at a simple eigenvalue).
    pub controllability_tolerance: f64,
    /// Rank decision for `N4`: singular values below `rank_tolerance * sigma_max` count as zero.
    pub rank_tolerance: f64,
    /// How to choose `h` when `dim null(N4) > 1`.
    pub direction: DirectionRule,
}

impl Default for NullSpaceParams {
    fn default() -> Self {
        Self {
            method: NullSpaceMethod::Bordered,
            controllability_tolerance: 1e-10,
            rank_tolerance: 1e-10,
            direction: DirectionRule::ClosestToMode,
        }
    }
}

impl NullSpaceStep {
    /// Run the step for eigenvalue `p` of `spectrum` and the given blocking set.
    ///
    /// `h` rule: when `null(N4)` has dimension `k > 1`, [`NullSpaceParams::direction`] chooses
    /// (see [`DirectionRule`]; by default `vhat` closest to the open-loop `v_p`).
    pub fn compute<B: Backend>(
        backend: &B,
        plant: &Plant,
        spectrum: &Spectrum,
        p: usize,
        blocking_set: &[usize],
        params: &NullSpaceParams,
    ) -> Result<Self, DesignError> {
        let lambda = spectrum.values[p];
        let v = spectrum.right_vector(p);
        let w = spectrum.left_vector(p);
        // PBH at a simple eigenvalue: rank [L - lambda I, B] < n iff w_p^T B = 0.
        let margin = plant
            .actuators()
            .iter()
            .map(|&r| w[r].norm_sqr())
            .sum::<f64>()
            .sqrt()
            / w.norm();
        if margin <= params.controllability_tolerance {
            return Err(DesignError::Uncontrollable {
                lambda,
                margin,
                tolerance: params.controllability_tolerance,
            });
        }
        let by_svd = || svd_basis(backend, plant, lambda, params.controllability_tolerance);
        let by_bordered = || match spectrum.is_real(p) {
            true => bordered::<f64, B>(
                backend,
                plant,
                lambda.re,
                &v.map(|z| z.re),
                &w.map(|z| z.re),
            )
            .map(|(n1, n2)| (to_c64_matrix(&n1), to_c64_matrix(&n2))),
            false => bordered::<C64, B>(backend, plant, lambda, &v, &w),
        };
        let mut method = params.method;
        let (n1, n2) = match method {
            // The bordered matrix is nonsingular in exact arithmetic at a simple eigenvalue, but
            // weights over many orders of magnitude can make it singular to working precision;
            // the SVD basis does not need it.
            NullSpaceMethod::Bordered => match by_bordered() {
                Err(DesignError::Linalg(LinalgError::Singular { .. })) => {
                    method = NullSpaceMethod::Svd;
                    by_svd()?
                }
                other => other?,
            },
            NullSpaceMethod::Svd => by_svd()?,
        };
        let n4 = n1.select_rows(blocking_set.iter());
        let svd = backend.svd_complex(&n4)?;
        let sigma_max = svd.s.iter().copied().fold(0.0, f64::max);
        let threshold = RankTolerance::Relative(params.rank_tolerance).threshold(
            n4.nrows(),
            n4.ncols(),
            sigma_max,
        );
        let rank = svd.s.iter().filter(|&&s| s > threshold).count();
        let q = n1.ncols();
        if rank == q {
            let sigma_min = svd.s.iter().copied().fold(f64::INFINITY, f64::min);
            return Err(DesignError::NoBlockingDirection {
                lambda,
                sigma_min: sigma_min / sigma_max,
            });
        }
        let blocking_basis = svd.v.columns(rank, q - rank).into_owned();
        let direction = DirectionProblem {
            n1: &n1,
            n2: &n2,
            blocking_basis: &blocking_basis,
            lambda,
            v_p: &v,
            w_p: &w,
            real: spectrum.is_real(p),
        }
        .choose(params.direction)?;
        let mut step = Self {
            lambda,
            n1,
            n2,
            blocking_set: blocking_set.to_vec(),
            n4,
            blocking_basis,
            h: direction.h,
            vhat: direction.vhat,
            g: DVector::zeros(q),
            residual: 0.0,
            blocking_residual: 0.0,
            method,
            rule_gains: direction.gains,
        };
        step.certify(plant);
        Ok(step)
    }

    /// The same step with direction `h` (in `null(N4)`; normalised as every rule's), with its
    /// own `g` and residuals.
    pub fn with_direction(&self, plant: &Plant, h: &DVector<C64>) -> Self {
        let (h, vhat) = crate::direction::normalized_direction(&self.n1, h);
        let mut step = Self {
            h,
            vhat,
            ..self.clone()
        };
        step.certify(plant);
        step
    }

    /// Dimension of `null(N4)`: the freedom left in choosing `vhat`.
    pub fn freedom(&self) -> usize {
        self.blocking_basis.ncols()
    }

    /// `g = N2 h` and the residuals of the chosen direction.
    fn certify(&mut self, plant: &Plant) {
        self.g = &self.n2 * &self.h;
        let l = plant.laplacian().map(|x| C64::new(x, 0.0));
        let mut r = &l * &self.vhat - self.vhat.map(|z| z * self.lambda);
        for (j, &a) in plant.actuators().iter().enumerate() {
            r[a] += self.g[j];
        }
        self.residual = r.norm() / (plant.scale().max(f64::MIN_POSITIVE) * self.vhat.norm());
        self.blocking_residual = self
            .blocking_set
            .iter()
            .map(|&k| self.vhat[k].norm())
            .fold(0.0, f64::max);
    }
}

/// Bordered-system basis: `N1 = [v_p, x_1..x_{q-1}]`, `N2 = [0, u_1..u_{q-1}]` where the `u_j`
/// are an orthonormal basis of `{u : w_p^T B u = 0}` and `(L - lambda I) x_j = -B u_j`, `x_j` orthogonal
/// to `v_p`, from one LU of `M = [[L - lambda I, conj(w_p)], [v_p^H, 0]]` (nonsingular because
/// `lambda` is simple: `w_p^T conj(w_p) > 0` and `v_p^H v_p > 0`).
fn bordered<T: Field, B: Backend>(
    backend: &B,
    plant: &Plant,
    lambda: T,
    v: &DVector<T>,
    w: &DVector<T>,
) -> Result<(DMatrix<T>, DMatrix<T>), DesignError> {
    let n = plant.node_count();
    let actuators = plant.actuators();
    let q = actuators.len();
    let mut m = DMatrix::<T>::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n))
        .copy_from(&plant.laplacian().map(T::real_value));
    for i in 0..n {
        m[(i, i)] -= lambda;
        m[(i, n)] = w[i].conjugate();
        m[(n, i)] = v[i].conjugate();
    }
    // Inputs u with c^T u = 0, c = B^T w: the orthogonal complement of conj(c).
    let c = DMatrix::from_fn(q, 1, |j, _| w[actuators[j]].conjugate());
    let qr = T::qr(backend, &c)?;
    let inputs = qr.q.columns(1, q - 1).into_owned();
    let mut rhs = DMatrix::<T>::zeros(n + 1, q - 1);
    for j in 0..q - 1 {
        for (a, &r) in actuators.iter().enumerate() {
            rhs[(r, j)] = -inputs[(a, j)];
        }
    }
    let lu = T::lu(backend, &m)?;
    let x = lu.solve(&rhs)?;
    let mut n1 = DMatrix::<T>::zeros(n, q);
    let mut n2 = DMatrix::<T>::zeros(q, q);
    n1.column_mut(0).copy_from(v);
    for j in 0..q - 1 {
        n1.column_mut(j + 1).copy_from(&x.view((0, j), (n, 1)));
        n2.column_mut(j + 1).copy_from(&inputs.column(j));
    }
    Ok((n1, n2))
}

/// Textbook basis from the full SVD of `S = [L - lambda I, B]`.
fn svd_basis<B: Backend>(
    backend: &B,
    plant: &Plant,
    lambda: C64,
    controllability_tolerance: f64,
) -> Result<(DMatrix<C64>, DMatrix<C64>), DesignError> {
    let n = plant.node_count();
    let q = plant.actuators().len();
    let mut s = DMatrix::<C64>::zeros(n, n + q);
    s.view_mut((0, 0), (n, n))
        .copy_from(&plant.laplacian().map(|x| C64::new(x, 0.0)));
    for i in 0..n {
        s[(i, i)] -= lambda;
    }
    for (j, &r) in plant.actuators().iter().enumerate() {
        s[(r, n + j)] = C64::new(1.0, 0.0);
    }
    let null = backend.null_space(&s, RankTolerance::Default)?;
    if null.basis.ncols() != q {
        let sigma_max = null.singular_values.iter().copied().fold(0.0, f64::max);
        let margin = null.singular_values.get(n - 1).copied().unwrap_or(0.0) / sigma_max;
        return Err(DesignError::Uncontrollable {
            lambda,
            margin,
            tolerance: controllability_tolerance,
        });
    }
    let n1 = null.basis.rows(0, n).into_owned();
    let n2 = null.basis.rows(n, q).into_owned();
    Ok((n1, n2))
}
