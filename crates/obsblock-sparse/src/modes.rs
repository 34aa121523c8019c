//! The few eigenpairs a design needs, computed without a full eigendecomposition: the `k`
//! slowest modes (smallest real part) or the `k` nearest to a target, with right and left
//! eigenvectors, sorted as the dense `obsblock_assign::Spectrum` sorts (ascending real part, then
//! descending imaginary part, so a conjugate pair is adjacent).

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::C64;

use crate::arnoldi::{ArnoldiParams, products_modes, shift_invert_modes};
use crate::lanczos::{LanczosParams, smallest_symmetric};
use crate::{SparseError, SparsePlant};
use obsblock_assign::Modes;

/// Which modes to compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModeWindow {
    /// The `k` modes of smallest real part (for a Laplacian: the slowest; 0 first).
    Slowest(usize),
    /// The `k` eigenvalues nearest to a target.
    Nearest {
        /// The target value.
        target: C64,
        /// How many.
        count: usize,
    },
}

/// Which Krylov method computes the modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EigenMethod {
    /// Lanczos for symmetric `L` with the slowest window, shift-invert Arnoldi otherwise.
    #[default]
    Auto,
    /// Thick-restart Arnoldi on `L` and `L^T` themselves (any `L`, slowest window only; no
    /// factorization): for directed networks whose LU would fill in. Only the modes at the
    /// left edge of Gershgorin's discs (the consensus mode of a Laplacian) are proven slowest
    /// ([`SparseModes::ordered`]).
    Arnoldi,
    /// Thick-restart Lanczos on `L` itself (symmetric `L`, slowest window only; no factorization).
    Lanczos,
    /// Shift-invert Arnoldi on a sparse LU of `L - sigma I` (any `L`, any window).
    ShiftInvert,
}

/// Settings of the eigensolvers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EigenParams {
    /// Which method.
    pub method: EigenMethod,
    /// Lanczos settings.
    pub lanczos: LanczosParams,
    /// Arnoldi settings (shift-invert and products alike).
    pub arnoldi: ArnoldiParams,
}

/// A few eigenpairs of `L`, sorted like the dense spectrum.
#[derive(Debug, Clone)]
pub struct SparseModes {
    /// Eigenvalues.
    pub values: Vec<C64>,
    /// Unit right eigenvectors (n x k).
    pub right: DMatrix<C64>,
    /// Unit left eigenvectors (n x k), `w^T L = lambda w^T`; equal to `right` for symmetric `L`.
    /// A design by products on a directed `L` computes only its blocked modes' left vectors (by
    /// bordered solves, [`SparseModes::has_left`]); the other columns are zero.
    pub left: DMatrix<C64>,
    /// `L` is symmetric (real modes, `w = v`).
    pub symmetric: bool,
    /// `||L v - lambda v|| / scale` per mode.
    pub residuals: Vec<f64>,
    /// The first `accurate` modes reached the eigensolver's full tolerance; the others are a
    /// window above them to a looser one ([`LanczosParams::window_tolerance`]), good for gap
    /// checks but not for gains or certificates.
    pub accurate: usize,
    /// `||w^T L - lambda w^T|| / scale` per mode; infinite where the left vector was not
    /// computed.
    pub left_residuals: Vec<f64>,
    /// Products with `L` (Lanczos) or solves with the LU (Arnoldi) spent.
    pub work: usize,
    /// Which method ran.
    pub method: EigenMethod,
    /// How many of the leading modes are certainly the slowest of the whole spectrum, so that
    /// their indices are the dense engine's: all of them for a symmetric `L`, a window of every
    /// mode or a nearest-target window; for a non-symmetric `L` those of real part below the
    /// bound [`SparseModes::ordered_below`] proves (shift-invert finds the modes nearest the
    /// shift, which a mode of small real part but large imaginary part can escape); by
    /// [`EigenMethod::Arnoldi`], the leading modes at the left edge of Gershgorin's discs.
    pub ordered: usize,
    /// The real symmetric eigenvectors (n x k) for the deflated solves (symmetric only).
    pub(crate) real_vectors: Option<DMatrix<f64>>,
}

/// A slowest-modes window of a non-symmetric `L` grows (doubling) to at most this many times
/// the modes asked for while its ordering is not proven.
pub const WINDOW_GROWTH: usize = 8;

impl SparseModes {
    /// The `k` slowest modes (all to full accuracy), by the eigensolver a design with `params`
    /// would use: Lanczos for a symmetric `L` (unless `params.path` asks for the LU path),
    /// shift-invert Arnoldi otherwise while one factorization is estimated within the LU path's
    /// limits and within [`SHIFT_INVERT_PRODUCTS`] products' worth of work (estimated before
    /// anything is factored), and beyond them (or with [`crate::SolverPath::Krylov`]) Arnoldi
    /// on `L` by products alone. A shift-invert window may have grown to prove its numbering
    /// ([`SparseModes::ordered`]); it is cut back to `k`. What `obsblock check` reports on the
    /// sparse engine.
    pub fn slowest(
        plant: &SparsePlant,
        k: usize,
        params: &crate::SparseParams,
    ) -> Result<Self, SparseError> {
        let n = plant.node_count();
        if k == 0 || k > n {
            return Err(SparseError::NoSuchMode { index: k, modes: n });
        }
        let index_choice = crate::SparseParams {
            mode: crate::SparseModeChoice::Index(0),
            ..params.clone()
        };
        let eigen = EigenParams {
            method: slowest_method(plant, k, &index_choice)?,
            lanczos: LanczosParams {
                accurate: None,
                ..params.eigen.lanczos
            },
            ..params.eigen
        };
        let mut modes = Self::compute(plant, ModeWindow::Slowest(k), &eigen)?;
        modes.truncate(k);
        Ok(modes)
    }

    /// Compute the window of modes.
    pub fn compute(
        plant: &SparsePlant,
        window: ModeWindow,
        params: &EigenParams,
    ) -> Result<Self, SparseError> {
        Self::compute_sides(plant, window, params, true)
    }

    /// [`SparseModes::compute`]; with `left_vectors` false, Arnoldi by products on a directed
    /// `L` runs on `L` alone and leaves the left vectors to the caller (a design computes those
    /// of its blocked modes by bordered solves): half the products, and at 10^6 nodes the
    /// other run's share of the memory bandwidth.
    pub(crate) fn compute_sides(
        plant: &SparsePlant,
        window: ModeWindow,
        params: &EigenParams,
        left_vectors: bool,
    ) -> Result<Self, SparseError> {
        let n = plant.node_count();
        let use_lanczos = match (params.method, window) {
            (EigenMethod::Lanczos, ModeWindow::Nearest { .. }) => {
                return Err(SparseError::Unsupported {
                    reason: "Lanczos computes the slowest modes only; use the shift-invert method for a target value".into(),
                });
            }
            (EigenMethod::Arnoldi, ModeWindow::Nearest { .. }) => {
                return Err(SparseError::Unsupported {
                    reason: "Arnoldi by products computes the slowest modes only; use the shift-invert method for a target value".into(),
                });
            }
            (EigenMethod::Arnoldi, ModeWindow::Slowest(k)) => {
                let k = k.min(n);
                let accurate = params.lanczos.accurate.unwrap_or(k).min(k);
                let window = params.lanczos.window_tolerance;
                let mut modes = products_modes(
                    plant,
                    (k, accurate),
                    (window, left_vectors),
                    &params.arnoldi,
                )?;
                modes.sort_like_dense();
                if !modes.symmetric {
                    let edge =
                        gershgorin(plant).low + 10.0 * params.arnoldi.tolerance * plant.scale();
                    modes.ordered = modes.values.iter().take_while(|z| z.re <= edge).count();
                }
                return Ok(modes);
            }
            (EigenMethod::Lanczos, _) => true,
            (EigenMethod::Auto, ModeWindow::Slowest(_)) => plant.is_symmetric(),
            _ => false,
        };
        if let (true, ModeWindow::Slowest(k)) = (use_lanczos, window) {
            let modes = smallest_symmetric(plant, k.min(n), &params.lanczos)?;
            let right = modes.vectors.map(|x| C64::new(x, 0.0));
            return Ok(Self {
                values: modes.values.iter().map(|&x| C64::new(x, 0.0)).collect(),
                left: right.clone(),
                right,
                symmetric: true,
                left_residuals: modes.residuals.clone(),
                residuals: modes.residuals,
                accurate: modes.accurate,
                work: modes.matvecs,
                method: EigenMethod::Lanczos,
                ordered: modes.values.len(),
                real_vectors: Some(modes.vectors),
            });
        }
        let (target, count) = match window {
            ModeWindow::Slowest(k) => (C64::new(-1e-3 * plant.scale().max(1e-300), 0.0), k),
            ModeWindow::Nearest { target, count } => (target, count),
        };
        let asked = count.min(n);
        let mut count = asked;
        let mut proven: Option<Self> = None;
        loop {
            let mut modes = match (
                shift_invert_modes(plant, target, count, &params.arnoldi),
                proven,
            ) {
                (Ok(modes), _) => modes,
                // A grown window that fails keeps the last one, its numbering only partly
                // proven (the report says so).
                (Err(_), Some(last)) => return Ok(last),
                (Err(e), None) => return Err(e),
            };
            modes.sort_like_dense();
            if plant.is_symmetric() || matches!(window, ModeWindow::Nearest { .. }) {
                return Ok(modes);
            }
            let sigma = target.re + params.arnoldi.shift_offset * plant.scale();
            let below = if count >= n {
                f64::INFINITY
            } else {
                modes.ordered_below(plant, sigma)
            };
            modes.ordered = modes.values.iter().take_while(|z| z.re < below).count();
            if modes.ordered >= asked.min(modes.len())
                || count >= n
                || count >= WINDOW_GROWTH * asked
            {
                return Ok(modes);
            }
            proven = Some(modes);
            count = (2 * count).min(n);
        }
    }

    /// For the modes nearest the real shift `sigma` (this window): every eigenvalue of `L` of
    /// real part below the returned bound is among them. Gershgorin puts the spectrum in the
    /// disc `|z - c| <= rho` (`c = (min(L_ii - r_i) + max(L_ii + r_i)) / 2`, `r_i` the row's
    /// off-diagonal sum; for a Laplacian `c = rho = max L_ii`); a mode outside the window has
    /// `|z - sigma| >= R` (the window's farthest), and both together give
    /// `Re z >= (R^2 - sigma^2 - rho^2 + c^2) / (2 (c - sigma))`. `O(nnz)`.
    pub fn ordered_below(&self, plant: &SparsePlant, sigma: f64) -> f64 {
        let Gershgorin { c, rho, .. } = gershgorin(plant);
        let reach = self
            .values
            .iter()
            .map(|z| (z - sigma).norm())
            .fold(0.0, f64::max);
        if c <= sigma {
            return f64::NEG_INFINITY;
        }
        (reach * reach - sigma * sigma - rho * rho + c * c) / (2.0 * (c - sigma))
    }

    /// Whether mode `i`'s left vector was computed (always, but for a design by products on a
    /// directed `L`, whose non-blocked modes have none).
    pub fn has_left(&self, i: usize) -> bool {
        self.left_residuals[i].is_finite()
    }

    /// The larger of mode `i`'s right and left residuals (the right one alone where the left
    /// vector was not computed).
    pub fn worst_residual(&self, i: usize) -> f64 {
        if self.has_left(i) {
            self.residuals[i].max(self.left_residuals[i])
        } else {
            self.residuals[i]
        }
    }

    /// Keep the first `k` modes only (a grown window cut back to what was asked for).
    pub fn truncate(&mut self, k: usize) {
        let k = k.min(self.len());
        self.values.truncate(k);
        self.residuals.truncate(k);
        self.left_residuals.truncate(k);
        self.right = self.right.columns(0, k).into_owned();
        self.left = self.left.columns(0, k).into_owned();
        self.real_vectors = self
            .real_vectors
            .take()
            .map(|v| v.columns(0, k).into_owned());
        self.accurate = self.accurate.min(k);
        self.ordered = self.ordered.min(k);
    }

    /// Sort ascending by real part, then descending imaginary part (as the dense spectrum).
    pub(crate) fn sort_like_dense(&mut self) {
        let n = self.right.nrows();
        let k = self.len();
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&a, &b| {
            let (x, y) = (self.values[a], self.values[b]);
            x.re.total_cmp(&y.re).then(y.im.total_cmp(&x.im))
        });
        self.values = order.iter().map(|&i| self.values[i]).collect();
        self.residuals = order.iter().map(|&i| self.residuals[i]).collect();
        self.left_residuals = order.iter().map(|&i| self.left_residuals[i]).collect();
        self.right = DMatrix::from_fn(n, k, |r, c| self.right[(r, order[c])]);
        self.left = DMatrix::from_fn(n, k, |r, c| self.left[(r, order[c])]);
    }
}

/// Gershgorin's discs of `L` summed up: every eigenvalue has real part at least `low`, and lies
/// in the disc `|z - c| <= rho` (`c` the midpoint of the discs' real extent).
struct Gershgorin {
    low: f64,
    c: f64,
    rho: f64,
}

/// [`Gershgorin`] of the plant's `L`, `O(nnz)`.
fn gershgorin(plant: &SparsePlant) -> Gershgorin {
    let l = plant.laplacian();
    let discs: Vec<(f64, f64)> = crate::plant::diagonal(l)
        .into_iter()
        .enumerate()
        .map(|(r, diagonal)| {
            let (cols, vals) = l.row(r);
            let radius: f64 = cols
                .iter()
                .zip(vals)
                .filter(|(c, _)| **c != r)
                .map(|(_, v)| v.abs())
                .sum();
            (diagonal, radius)
        })
        .collect();
    let low = discs
        .iter()
        .map(|(d, r)| d - r)
        .fold(f64::INFINITY, f64::min);
    let high = discs
        .iter()
        .map(|(d, r)| d + r)
        .fold(f64::NEG_INFINITY, f64::max);
    let c = 0.5 * (low + high);
    let rho = discs
        .iter()
        .map(|(d, r)| (d - c).abs() + r)
        .fold(0.0, f64::max);
    Gershgorin { low, c, rho }
}

/// A design or [`SparseModes::slowest`] on a directed `L` (by [`crate::SolverPath::Auto`])
/// factors only when one factorization costs at most this many Arnoldi steps by products (a product and the orthogonalisation
/// against the basis, `nnz + m n` operations each). Shift-invert converges in a few hundred
/// solves and proves more of the window's numbering, but random directed networks fill in: at
/// mean degree 6, 1000 nodes estimate 1.4e8 operations per factorization and check in 0.64 s
/// against 0.04 s by products (785 of them), 5000 nodes 1.6e10, 41 s against 0.25 s. A directed
/// ring (5.4e4 at 3000 nodes) keeps shift-invert, which proves all of its window in 0.02 s; by
/// products its crowded low spectrum does not converge in 2 * 10^5 products.
pub const SHIFT_INVERT_PRODUCTS: f64 = 1000.0;

/// The eigensolver of the `k` slowest modes by the rule of [`SparseModes::slowest`]: the
/// design's ([`crate::design`]).
fn slowest_method(
    plant: &SparsePlant,
    k: usize,
    params: &crate::SparseParams,
) -> Result<EigenMethod, SparseError> {
    let krylov = crate::design::krylov_path(plant, params, k + 1)?;
    Ok(crate::design::method_of(krylov, plant.is_symmetric()))
}

impl Modes for SparseModes {
    fn len(&self) -> usize {
        self.values.len()
    }
    fn value(&self, i: usize) -> C64 {
        self.values[i]
    }
    fn right_vector(&self, i: usize) -> DVector<C64> {
        self.right.column(i).into_owned()
    }
    fn left_vector(&self, i: usize) -> DVector<C64> {
        self.left.column(i).into_owned()
    }
    fn is_real(&self, i: usize) -> bool {
        self.symmetric || self.values[i].im == 0.0
    }

    /// Distance from mode `i` to the nearest other computed mode, less both residual bounds
    /// (`|theta - lambda| <= ||L v - theta v||` for a symmetric `L`): a lower bound on the
    /// distance to any other eigenvalue in the window. For a non-symmetric `L` the bound does
    /// not hold (eigenvalues of non-normal matrices move by more than the residual), and the
    /// plain gap is returned.
    fn separation(&self, i: usize, scale: f64) -> f64 {
        if !self.symmetric {
            return self.gap(i);
        }
        let z = self.values[i];
        (0..self.len())
            .filter(|&j| j != i)
            .map(|j| (self.values[j] - z).norm() - (self.residuals[i] + self.residuals[j]) * scale)
            .fold(f64::INFINITY, f64::min)
    }
}
