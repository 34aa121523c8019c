//! The bordered matrix `K = [[L - lambda I, conj(w)], [v^H, 0]]` at `lambda_p` of a directed `L`
//! (or a mode by value): one solver of `K` and `K^T` serves the refinement of the eigenpair and
//! the `q - 1` null-space solves, by one of two methods:
//! * a sparse LU of `K`, whose solves are direct, while the factors are affordable
//!   ([`crate::SolverPath::Lu`]);
//! * restarted GMRES on products with `L` (and `L^T`), preconditioned by symmetric Gauss–Seidel
//!   sweeps over `L`'s rows ([`crate::gauss_seidel`]) or by Jacobi ([`crate::Preconditioner`]),
//!   where an LU would fill in ([`crate::SolverPath::Krylov`]): random directed networks (at
//!   10^5 nodes, mean degree 6, about 90 iterations per null-space solve with the sweeps, 330
//!   with Jacobi).
//!
//! Why refine: shift-invert Arnoldi stops at a residual of about `1e-13 * scale`, and on a
//! non-normal `L` the gain amplifies that (a directed 2000-node network with `||F2|| = 249` turned
//! a `2.6e-13` error in `lambda_p` into `9e-9` in `F2`; the dense path, backward stable, was at
//! `1e-11`). With the LU, one Newton step on the eigenpair, with `K` kept fixed (the chord method:
//! `K`'s `lambda` is off by the Arnoldi error, which slows the step by a factor of that error
//! over the gap, nothing more), brings both residuals to rounding level. GMRES forms `K` afresh at
//! every step for nothing, so its steps are Newton's own and converge quadratically, each solved
//! only as far as the square of the residual it starts from. By products, a design runs Arnoldi
//! on `L` alone and gets the blocked mode's left vector from one transposed solve with `K`
//! bordered by `conj(v)` (`left_eigenvector`), before the Newton steps. The null-space solves are
//! then made against the refined eigenpair (by iterative refinement with the LU, or GMRES on the
//! refined `K`).
//!
//! `K` is nonsingular exactly when `lambda` is simple (`w^T v != 0`). A real `lambda` (and real
//! `v`, `w`) is solved in real arithmetic by either method, so real designs stay exactly real.

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DMatrix, DVector};
use obsblock_assign::Modes;
use obsblock_linalg::C64;

use crate::basis::Scalar;
use crate::gauss_seidel::GaussSeidel;
use crate::gmres::{BorderedOperator, GmresParams, Preconditioner};
use crate::kernel::{Kernel, alongside};
use crate::lu::{SparseLu, bordered_entries_complex, bordered_entries_real};
use crate::plant::{diagonal, norm_complex, residual_norm};
use crate::{SparseError, SparseModes, SparsePlant};

/// Newton steps at most, and the relative residual (in units of `scale`) that ends them early.
const NEWTON_STEPS: usize = 3;
const NEWTON_TARGET: f64 = 4.0 * f64::EPSILON;
/// Iterative-refinement corrections of each null-space solve with the LU at most.
const REFINEMENT_STEPS: usize = 3;
/// The null-space solves' name in progress lines and errors.
const NULL_SPACE: &str = "a null-space bordered solve";

/// How `K` is solved.
enum Inverse<'a> {
    Real(SparseLu<f64>),
    Complex(SparseLu<C64>),
    Gmres {
        params: GmresParams,
        /// `L^T` for the transposed products.
        transpose: Kernel,
        /// `diag(L)`, the preconditioner's.
        diagonal: Vec<f64>,
        /// The Gauss–Seidel sweeps over `L`'s rows, when that is the preconditioner.
        sweeps: Option<GaussSeidel<'a>>,
    },
}

/// The bordered matrix at an eigenpair, ready to solve.
pub(crate) struct BorderedSolver<'a> {
    plant: &'a SparsePlant,
    /// `n + 1`.
    n: usize,
    /// The eigenpair `K` was formed at.
    lambda: C64,
    v: DVector<C64>,
    w: DVector<C64>,
    inverse: Inverse<'a>,
    /// GMRES iterations spent so far (0 with the LU).
    iterations: AtomicUsize,
}

/// An eigenpair with its residuals `||L v - lambda v|| / scale`, `||w^T L - lambda w^T|| / scale`.
struct Eigenpair {
    lambda: C64,
    right: DVector<C64>,
    left: DVector<C64>,
    residual: f64,
    left_residual: f64,
}

impl<'a> BorderedSolver<'a> {
    /// `K` at `lambda` with borders `v` (row) and `w` (column), by a sparse LU (`gmres: None`)
    /// or by GMRES with these settings.
    pub(crate) fn new(
        plant: &'a SparsePlant,
        lambda: C64,
        (v, w): (&DVector<C64>, &DVector<C64>),
        gmres: Option<GmresParams>,
    ) -> Result<Self, SparseError> {
        let n = plant.node_count();
        let inverse = if let Some(params) = gmres {
            Inverse::Gmres {
                params,
                transpose: Kernel::new(&plant.laplacian().transpose())?,
                diagonal: diagonal(plant.laplacian()),
                sweeps: (params.preconditioner == Preconditioner::SymmetricGaussSeidel)
                    .then(|| GaussSeidel::new(plant.laplacian())),
            }
        } else if lambda.im == 0.0 {
            let vr: Vec<f64> = v.iter().map(|z| z.re).collect();
            let wr: Vec<f64> = w.iter().map(|z| z.re).collect();
            Inverse::Real(SparseLu::new(
                n + 1,
                &bordered_entries_real(plant, lambda.re, &vr, &wr),
            )?)
        } else {
            Inverse::Complex(SparseLu::new(
                n + 1,
                &bordered_entries_complex(plant, lambda, v.as_slice(), w.as_slice()),
            )?)
        };
        Ok(Self {
            plant,
            n: n + 1,
            lambda,
            v: v.clone(),
            w: w.clone(),
            inverse,
            iterations: AtomicUsize::new(0),
        })
    }

    /// GMRES iterations spent so far (0 with the LU).
    pub(crate) fn iterations(&self) -> usize {
        self.iterations.load(Ordering::Relaxed)
    }

    /// Solve `K X = B` (`transpose`: `K^T X = B`) in place, `b` column-major with `n + 1` rows;
    /// GMRES stops at a residual of `floor` when that is above its own goal. `what` names the
    /// solve in progress lines and errors.
    fn solve(
        &self,
        what: &'static str,
        b: &mut [C64],
        transpose: bool,
        floor: f64,
    ) -> Result<(), SparseError> {
        self.solve_near(what, None, b, transpose, floor)
    }

    /// [`BorderedSolver::solve`], by GMRES with `K` formed at the eigenpair `at` when given
    /// (forming it costs nothing); the LU's `K` stays at its own.
    fn solve_near(
        &self,
        what: &'static str,
        at: Option<&Eigenpair>,
        b: &mut [C64],
        transpose: bool,
        floor: f64,
    ) -> Result<(), SparseError> {
        let cols = b.len() / self.n;
        match &self.inverse {
            Inverse::Gmres { .. } => {
                let pair = match at {
                    Some(at) => (at.lambda, &at.right, &at.left),
                    None => (self.lambda, &self.v, &self.w),
                };
                self.iterate(what, pair, b, transpose, floor)?;
            }
            Inverse::Complex(lu) => lu.solve_in_place(b, cols, transpose)?,
            Inverse::Real(lu) => {
                // Real and imaginary parts as 2 * cols real columns.
                let mut parts: Vec<f64> = b.iter().map(|z| z.re).collect();
                parts.extend(b.iter().map(|z| z.im));
                lu.solve_in_place(&mut parts, 2 * cols, transpose)?;
                let (re, im) = parts.split_at(b.len());
                for ((z, &a), &c) in b.iter_mut().zip(re).zip(im) {
                    *z = C64::new(a, c);
                }
            }
        }
        if b.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
            return Err(SparseError::Factorization {
                reason: "the bordered matrix is singular: lambda_p is not simple".into(),
            });
        }
        Ok(())
    }

    /// `K^T [x; mu] = [b; 0]` for every column `b` of `rhs` (n rows), that is
    /// `(L^T - lambda I) x + conj(v) mu = b`, `w^H x = 0`: the `x` (n x c) and the `mu`.
    pub(crate) fn transpose_solves(
        &self,
        rhs: &DMatrix<C64>,
    ) -> Result<(DMatrix<C64>, Vec<C64>), SparseError> {
        let (n, cols) = (self.n - 1, rhs.ncols());
        let mut b = vec![C64::new(0.0, 0.0); self.n * cols];
        for (j, column) in rhs.column_iter().enumerate() {
            b[j * self.n..j * self.n + n]
                .iter_mut()
                .zip(column.iter())
                .for_each(|(a, &z)| *a = z);
        }
        self.solve("an adjoint bordered solve", &mut b, true, 0.0)?;
        let x = DMatrix::from_fn(n, cols, |i, j| b[j * self.n + i]);
        Ok((x, (0..cols).map(|j| b[j * self.n + n]).collect()))
    }

    /// Refine mode `p` of `modes` (and its conjugate) in place by Newton steps with this solver,
    /// which must have been formed at the mode's current value and vectors; a mode without a
    /// left vector ([`SparseModes::has_left`]) gets one first, from a solver formed with
    /// `w = conj(v)` ([`BorderedSolver::left_eigenvector`]).
    pub(crate) fn refine_mode(&self, modes: &mut SparseModes, p: usize) -> Result<(), SparseError> {
        let plant = self.plant;
        let owned;
        let transpose = match &self.inverse {
            Inverse::Gmres { transpose, .. } => transpose,
            _ => {
                owned = Kernel::new(&plant.laplacian().transpose())?;
                &owned
            }
        };
        let mut pair = Eigenpair {
            lambda: modes.values[p],
            right: modes.right_vector(p),
            left: modes.left_vector(p),
            residual: modes.residuals[p],
            left_residual: modes.left_residuals[p],
        };
        if !modes.has_left(p) {
            // Alone, not alongside the right vector's first correction: that one takes a third
            // of the iterations, and the pair would share the cores for the whole of the longer.
            let left = self.left_eigenvector()?;
            let real = pair.lambda.im == 0.0;
            pair = self.evaluate(transpose, pair.right.clone(), left, real, false);
        }
        for _step in 0..NEWTON_STEPS {
            let next = self.newton_step(transpose, &pair, modes.symmetric)?;
            let before = pair.residual.max(pair.left_residual);
            let after = next.residual.max(next.left_residual);
            if after >= before {
                break;
            }
            pair = next;
            if after <= NEWTON_TARGET {
                break;
            }
        }
        let conjugate = modes.conjugate_of(p);
        let mut store = |i: usize, conj: bool| {
            let c = |z: &C64| if conj { z.conj() } else { *z };
            modes.values[i] = c(&pair.lambda);
            modes
                .right
                .column_mut(i)
                .copy_from(&pair.right.map(|z| c(&z)));
            modes
                .left
                .column_mut(i)
                .copy_from(&pair.left.map(|z| c(&z)));
            modes.residuals[i] = pair.residual;
            modes.left_residuals[i] = pair.left_residual;
            if let Some(real) = modes.real_vectors.as_mut() {
                real.column_mut(i).copy_from(&pair.right.map(|z| z.re));
            }
        };
        store(p, false);
        if let Some(c) = conjugate {
            store(c, true);
        }
        Ok(())
    }

    /// The unit left eigenvector at `lambda`, with no guess of it: formed with
    /// `w = conj(v)`, `K^T [w; mu] = [0; 1]` reads `(L^T - lambda I) w + conj(v) mu = 0`,
    /// `v^T w = 1`; multiplying the first rows by `v^T` gives `mu ||v||^2 = 0`, so `w` is the left
    /// eigenvector, which `v^T w = 1` admits exactly when `lambda` is simple. One transposed
    /// solve, in place of Arnoldi's run on `L^T` (a design needs the left vectors of its blocked
    /// modes only).
    fn left_eigenvector(&self) -> Result<DVector<C64>, SparseError> {
        let n = self.n - 1;
        let mut b = vec![C64::new(0.0, 0.0); self.n];
        b[n] = C64::new(1.0, 0.0);
        self.solve("the left eigenvector's bordered solve", &mut b, true, 0.0)?;
        Ok(unit(b[..n].iter().copied()))
    }

    /// One Newton step: the two-sided Rayleigh quotient `theta`, then both sides'
    /// [`BorderedSolver::corrected`] vectors (the right one alone for a symmetric `L`), `K` at
    /// the current pair by GMRES (Newton's method) or at the solver's own by the LU (the chord
    /// method).
    fn newton_step(
        &self,
        transpose: &Kernel,
        pair: &Eigenpair,
        symmetric: bool,
    ) -> Result<Eigenpair, SparseError> {
        let real = pair.lambda.im == 0.0;
        let (theta, _) = self.quotient(&pair.right, &pair.left, real);
        // The step need not be more accurate than the residual it aims at: the square of the
        // current one (inexact Newton), or rounding.
        let floor = self.floor(pair.residual.max(pair.left_residual));
        let (right, left) = if symmetric {
            let right = self.corrected(pair, theta, None, floor)?;
            (right.clone(), right)
        } else {
            let (right, left) = alongside(
                || self.corrected(pair, theta, None, floor),
                || self.corrected(pair, theta, Some(transpose), floor),
            );
            (right?, left?)
        };
        Ok(self.evaluate(transpose, right, left, real, symmetric))
    }

    /// The absolute residual a Newton correction from relative residual `r` is solved to.
    fn floor(&self, r: f64) -> f64 {
        NEWTON_TARGET.max(r * r) * self.plant.scale().max(f64::MIN_POSITIVE)
    }

    /// The two-sided Rayleigh quotient `w^T L v / w^T v` (real for a real mode), and `L v`.
    fn quotient(&self, v: &DVector<C64>, w: &DVector<C64>, real: bool) -> (C64, Vec<C64>) {
        let mut lv = vec![C64::new(0.0, 0.0); v.len()];
        self.plant.apply_complex(v.as_slice(), &mut lv);
        let theta = bilinear(w.as_slice(), &lv) / bilinear(w.as_slice(), v.as_slice());
        (if real { C64::new(theta.re, 0.0) } else { theta }, lv)
    }

    /// Newton's correction of one side of `pair` at `theta`, unit: `v + z` with
    /// `K [z; mu] = [-(L - theta I) v; 0]`, or (`transpose` given, `L^T` by it) `w + z'` with
    /// `K^T [z'; mu'] = [-(L^T - theta I) w; 0]`, each solved to the absolute residual `floor`.
    fn corrected(
        &self,
        pair: &Eigenpair,
        theta: C64,
        transpose: Option<&Kernel>,
        floor: f64,
    ) -> Result<DVector<C64>, SparseError> {
        let x = if transpose.is_some() {
            &pair.left
        } else {
            &pair.right
        };
        let mut lx = vec![C64::new(0.0, 0.0); x.len()];
        match transpose {
            Some(t) => t.apply(x.as_slice(), &mut lx),
            None => self.plant.apply_complex(x.as_slice(), &mut lx),
        }
        let mut rhs: Vec<C64> = lx
            .iter()
            .zip(x.iter())
            .map(|(a, b)| -(a - b * theta))
            .collect();
        rhs.push(C64::new(0.0, 0.0));
        let what = "a Newton step's bordered solve";
        self.solve_near(what, Some(pair), &mut rhs, transpose.is_some(), floor)?;
        Ok(unit(x.iter().zip(&rhs).map(|(a, b)| a + b)))
    }

    /// The eigenpair of these unit vectors: their quotient and both residuals.
    fn evaluate(
        &self,
        transpose: &Kernel,
        right: DVector<C64>,
        left: DVector<C64>,
        real: bool,
        symmetric: bool,
    ) -> Eigenpair {
        let scale = self.plant.scale().max(f64::MIN_POSITIVE);
        let (lambda, mut lx) = self.quotient(&right, &left, real);
        let residual = residual_norm(&lx, right.as_slice(), lambda) / scale;
        let left_residual = if symmetric {
            residual
        } else {
            transpose.apply(left.as_slice(), &mut lx);
            residual_norm(&lx, left.as_slice(), lambda) / scale
        };
        Eigenpair {
            lambda,
            right,
            left,
            residual,
            left_residual,
        }
    }

    /// The `q - 1` particular solutions `(L - lambda I) x_j = -B u_j`, `v^H x_j = 0`, against the
    /// (refined) eigenpair `lambda`, `v`, `w`: by iterative refinement with the LU, or by GMRES
    /// on `K` at that eigenpair. Returns `(xs, worst relative residual, GMRES iterations of
    /// this solver so far)`.
    pub(crate) fn null_solves(
        &self,
        lambda: C64,
        v: &DVector<C64>,
        w: &DVector<C64>,
        inputs: &DMatrix<C64>,
    ) -> Result<(DMatrix<C64>, f64, usize), SparseError> {
        let plant = self.plant;
        let n = plant.node_count();
        let cols = inputs.ncols();
        let bordered = Bordered {
            plant,
            lambda,
            v: v.as_slice(),
            w: w.as_slice(),
            ww: w.norm_squared(),
        };
        let mut rhs = vec![C64::new(0.0, 0.0); (n + 1) * cols];
        for j in 0..cols {
            for (a, &r) in plant.actuators().iter().enumerate() {
                rhs[j * (n + 1) + r] = -inputs[(a, j)];
            }
        }
        let mut x = rhs.clone();
        // GMRES restarts from its true residual until that meets its goal: it refines itself.
        let corrections = match &self.inverse {
            Inverse::Gmres { .. } => {
                self.iterate(NULL_SPACE, (lambda, v, w), &mut x, false, 0.0)?;
                0
            }
            _ => {
                self.solve(NULL_SPACE, &mut x, false, 0.0)?;
                REFINEMENT_STEPS
            }
        };
        let mut worst = 0.0;
        for step in 0..=corrections {
            let mut correction = rhs.clone();
            worst = 0.0_f64;
            for (c, b) in x.chunks(n + 1).zip(correction.chunks_mut(n + 1)) {
                worst = worst.max(bordered.subtract_product(c, b));
            }
            if worst <= NEWTON_TARGET || step == corrections {
                break;
            }
            self.solve(NULL_SPACE, &mut correction, false, 0.0)?;
            for (a, b) in x.iter_mut().zip(&correction) {
                *a += b;
            }
        }
        let xs = DMatrix::from_fn(n, cols, |i, j| x[j * (n + 1) + i]);
        Ok((xs, worst, self.iterations()))
    }

    /// GMRES on `K` (`transpose`: `K^T`) formed at the eigenpair `(lambda, v, w)`, every column
    /// of `b` (`n + 1` rows) in place: in real arithmetic, real and imaginary parts apart, when
    /// `lambda` is real.
    fn iterate(
        &self,
        what: &'static str,
        (lambda, v, w): (C64, &DVector<C64>, &DVector<C64>),
        b: &mut [C64],
        transpose: bool,
        floor: f64,
    ) -> Result<(), SparseError> {
        let Inverse::Gmres {
            params,
            transpose: lt,
            diagonal,
            sweeps,
        } = &self.inverse
        else {
            return Err(SparseError::Unsupported {
                reason: "GMRES asked of a factored bordered matrix".into(),
            });
        };
        let plant = self.plant;
        let scale = plant.scale().max(f64::MIN_POSITIVE);
        // K: column conj(w), row conj(v) (the row is applied without conjugation); K^T swaps them.
        let (column, row) = if transpose { (v, w) } else { (w, v) };
        let preconditioner = (&diagonal[..], sweeps.as_ref().map(|s| (s, transpose)));
        // The columns are independent solves, taken two at a time: each one's Gauss–Seidel
        // sweeps are sequential and leave a core idle. Not all at once: each solve holds a
        // basis of `restart + augment + 1` vectors (450 MB at 10^6 nodes).
        let mut run = |solve: &(dyn Fn(&mut [C64]) -> Result<usize, SparseError> + Sync)| {
            for pair in b.chunks_mut(2 * self.n) {
                let (first, second) = pair.split_at_mut(self.n.min(pair.len()));
                let (spent, more) = alongside(
                    || solve(first),
                    || {
                        if second.is_empty() {
                            Ok(0)
                        } else {
                            solve(second)
                        }
                    },
                );
                self.iterations.fetch_add(spent? + more?, Ordering::Relaxed);
            }
            Ok(())
        };
        if lambda.im == 0.0 {
            let real = |z: &DVector<C64>| z.iter().map(|c| c.re).collect::<Vec<f64>>();
            let (column, row) = (real(column), real(row));
            let product = |x: &[f64], y: &mut [f64]| apply(plant, lt, transpose, x, y);
            let op =
                BorderedOperator::new(&product, preconditioner, lambda.re, (&column, &row), scale);
            run(&|part| {
                let mut spent = 0;
                for imaginary in [false, true] {
                    let pick = |z: &C64| if imaginary { z.im } else { z.re };
                    let rhs: Vec<f64> = part.iter().map(pick).collect();
                    let (x, k) = solve_one(&op, &rhs, (scale, floor), params, what)?;
                    spent += k;
                    for (z, a) in part.iter_mut().zip(x) {
                        if imaginary { z.im = a } else { z.re = a }
                    }
                }
                Ok(spent)
            })
        } else {
            let conj = |z: &DVector<C64>| z.iter().map(|c| c.conj()).collect::<Vec<C64>>();
            let (column, row) = (conj(column), conj(row));
            let product = |x: &[C64], y: &mut [C64]| apply(plant, lt, transpose, x, y);
            let op =
                BorderedOperator::new(&product, preconditioner, lambda, (&column, &row), scale);
            run(&|part| {
                let (x, k) = solve_one(&op, part, (scale, floor), params, what)?;
                part.copy_from_slice(&x);
                Ok(k)
            })
        }
    }
}

/// `y = L x`, or `L^T x` by its kernel.
fn apply<T: Scalar>(plant: &SparsePlant, lt: &Kernel, transpose: bool, x: &[T], y: &mut [T]) {
    if transpose {
        lt.apply(x, y);
    } else {
        plant.update(x, y, |lx, _, _| lx);
    }
}

/// One GMRES solve from zero (none for a zero right side): the solution and its iterations.
fn solve_one<T: Scalar>(
    op: &BorderedOperator<'_, T>,
    rhs: &[T],
    (scale, floor): (f64, f64),
    params: &GmresParams,
    what: &'static str,
) -> Result<(Vec<T>, usize), SparseError> {
    let mut x = vec![T::zero(); rhs.len()];
    if rhs.iter().all(|z| z.is_zero()) {
        return Ok((x, 0));
    }
    let iterations = crate::gmres::solve(op, rhs, &mut x, scale, floor, params, what)?;
    Ok((x, iterations))
}

/// `K` at an eigenpair, applied by products with `L`.
struct Bordered<'a> {
    plant: &'a SparsePlant,
    lambda: C64,
    v: &'a [C64],
    w: &'a [C64],
    /// `||w||^2`.
    ww: f64,
}

impl Bordered<'_> {
    /// `b -= K [x; mu]`; returns the residual of the first `n` rows without its `conj(w)`
    /// component (which a consistent right side makes zero), relative to `scale ||x||`.
    fn subtract_product(&self, xm: &[C64], b: &mut [C64]) -> f64 {
        let n = self.v.len();
        let (x, mu) = (&xm[..n], xm[n]);
        let mut lx = vec![C64::new(0.0, 0.0); n];
        self.plant.apply_complex(x, &mut lx);
        for i in 0..n {
            b[i] -= lx[i] - x[i] * self.lambda + self.w[i].conj() * mu;
        }
        b[n] -= self.v.iter().zip(x).map(|(a, c)| a.conj() * c).sum::<C64>();
        let along = bilinear(self.w, &b[..n]) / self.ww;
        let rn = b[..n]
            .iter()
            .zip(self.w)
            .map(|(r, z)| (r - z.conj() * along).norm_sqr())
            .sum::<f64>()
            .sqrt();
        let scale = self.plant.scale().max(f64::MIN_POSITIVE);
        let xn = norm_complex(x).max(1.0 / scale);
        rn / (scale * xn)
    }
}

/// `a^T b` (no conjugation).
fn bilinear(a: &[C64], b: &[C64]) -> C64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The unit vector along the given entries.
fn unit(entries: impl Iterator<Item = C64>) -> DVector<C64> {
    let v: Vec<C64> = entries.collect();
    let mut v = DVector::from_vec(v);
    let nrm = v.norm();
    v.unscale_mut(nrm);
    v
}
