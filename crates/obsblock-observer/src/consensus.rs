//! The consensus variant of the distributed observers (end of Section III-C): when a local pair
//! `(C_Oi, -L)` is not observable but the union of the local sensors is, observer `i` adds
//! `sum_j a_ij (xhat_j - xhat_i)` over the actuation nodes it talks to. The stacked errors then
//! obey `e' = -(I_q ⊗ L + blockdiag(K_i C_Oi) + A_c ⊗ I_n) e` with `A_c` the Laplacian of the
//! communication graph (the paper writes `I_n ⊗ L`; the identity is `q x q`).
//!
//! The paper leaves the joint design open. This implementation, for undirected networks
//! (symmetric `L`):
//! 1. splits the state, per node, into the unobservable subspace `U_i` of `(C_Oi, -L)` (the
//!    eigenvectors `v` of `L` with `C_Oi v = 0`, per eigenspace) and its orthogonal complement
//!    `O_i`, both invariant under `L`;
//! 2. designs `K_i = O_i K_o` on the observable part with [`crate::observer_gain`]'s default rule
//!    (`K_i` does not touch `U_i`, where it could not act anyway);
//! 3. scales the communication weights by a coupling gain `gamma` from a geometric grid and keeps
//!    the `gamma` with the most negative spectral abscissa of the stacked error matrix;
//! 4. certifies: the stacked matrix is Hurwitz (spectral abscissa below `-1e-9 norm`), computed
//!    with the backend's eigenvalues; otherwise [`ObserverError::ConsensusNotCertified`].
//!
//! Note: for a connected undirected network the zero mode is seen by every sensor, so the local
//! errors already decay without coupling, at the slowest unobservable rate; the coupling speeds
//! them up. Both abscissas are reported.

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, RankTolerance};

use crate::distributed::{local_sets, output_matrix};
use crate::pbh::observability_margins_with;
use crate::poles::spectrum;
use crate::util::norm_bound;
use crate::{LocalFailure, ObserverError, PlaceParams, observer_gain};

/// Eigenvalues of `L` within this relative distance form one eigenspace.
const CLUSTER_TOL: f64 = 1e-9;
/// Coupling gains tried: `gamma = GRID_BASE^j * scale`, `j = GRID_LO..=GRID_HI`.
const GRID: (f64, i32, i32) = (2.0, -6, 12);

/// One consensus observer.
#[derive(Debug, Clone, PartialEq)]
pub struct ConsensusObserver {
    /// The actuation node, 0-based.
    pub node: usize,
    /// Its local sensors, 0-based.
    pub sensors: Vec<usize>,
    /// `K_i` (n x h_i).
    pub k: DMatrix<f64>,
    /// Dimension of the part of the state its own sensors observe.
    pub observable_dimension: usize,
    /// Spectral norm of `K_i`.
    pub gain_norm: f64,
}

/// A certified consensus-observer design.
#[derive(Debug, Clone, PartialEq)]
pub struct ConsensusDesign {
    /// One observer per actuation node.
    pub observers: Vec<ConsensusObserver>,
    /// The coupling gain `gamma`: the observers use weights `gamma * a_ij`.
    pub coupling: f64,
    /// Spectral abscissa (largest real part) of the stacked error matrix with the coupling
    /// (negative: certified Hurwitz).
    pub spectral_abscissa: f64,
    /// The same without coupling (`gamma = 0`), for comparison.
    pub abscissa_without_coupling: f64,
}

/// The consensus variant for actuation nodes `actuators` with communication Laplacian
/// `communication` (q x q, symmetric, connected), optional local sensor sets, and the feedback
/// gain `f2` (used only to validate shapes: the controller is unchanged).
pub fn distributed_consensus_observers<B: Backend>(
    backend: &B,
    l: &DMatrix<f64>,
    actuators: &[usize],
    f2: &DMatrix<f64>,
    sensors: Option<&[Vec<usize>]>,
    communication: &DMatrix<f64>,
    params: &PlaceParams,
) -> Result<ConsensusDesign, ObserverError> {
    let n = l.nrows();
    let q = actuators.len();
    let sets = local_sets(l, actuators, f2, sensors)?;
    let missing = |what: String| ObserverError::ConsensusNotCertified { what };
    if l != &l.transpose() {
        return Err(missing(
            "the design needs a symmetric L (an undirected network)".into(),
        ));
    }
    if communication.shape() != (q, q) || communication != &communication.transpose() {
        return Err(missing(format!(
            "the communication Laplacian must be a symmetric {q} x {q} matrix"
        )));
    }
    crate::util::check_finite("communication Laplacian", communication)?;
    let comm = backend.symmetric_eigen(communication, false)?;
    if q > 1 && crate::util::exceeds(1e-12 * norm_bound(communication), comm.values[1]) {
        return Err(missing(
            "the communication graph of the actuation nodes is not connected".into(),
        ));
    }
    let mut union: Vec<usize> = sets.iter().flatten().copied().collect();
    union.sort_unstable();
    union.dedup();
    let a = -l;
    let u =
        observability_margins_with(backend, &a, &output_matrix(n, &union), params.pbh_threshold)?;
    if !u.passed {
        let failures = vec![LocalFailure {
            node: actuators[0],
            sensors: union,
            mode: u.worst.mode,
            margin: u.worst.margin,
        }];
        return Err(ObserverError::LocalUnobservable {
            failures,
            union_observable: false,
        });
    }
    let eig = backend.symmetric_eigen(l, true)?;
    let v = eig
        .vectors
        .ok_or_else(|| missing("no eigenvectors from the backend".into()))?;
    let scale = eig.values.iter().map(|x| x.abs()).fold(1.0, f64::max);
    let mut observers = Vec::with_capacity(q);
    for (&node, set) in actuators.iter().zip(&sets) {
        let c = output_matrix(n, set);
        let o = observable_basis(backend, &eig.values, &v, &c, scale)?;
        let k = if o.ncols() == 0 {
            DMatrix::zeros(n, set.len())
        } else {
            let lo = o.transpose() * l * &o;
            let co = &c * &o;
            let design = observer_gain(backend, &lo, &co, None, params)?;
            &o * design.k
        };
        let gain_norm = crate::util::thin_norm2(backend, &k)?;
        observers.push(ConsensusObserver {
            node,
            sensors: set.clone(),
            k,
            observable_dimension: o.ncols(),
            gain_norm,
        });
    }
    let stacked = |gamma: f64| -> DMatrix<f64> {
        let mut m = DMatrix::<f64>::zeros(q * n, q * n);
        for (i, obs) in observers.iter().enumerate() {
            let c = output_matrix(n, &obs.sensors);
            let block = -(l + &obs.k * c);
            m.view_mut((i * n, i * n), (n, n)).copy_from(&block);
            for j in 0..q {
                let w = gamma * communication[(i, j)];
                if w != 0.0 {
                    for d in 0..n {
                        m[(i * n + d, j * n + d)] -= w;
                    }
                }
            }
        }
        m
    };
    let abscissa = |gamma: f64| -> Result<f64, ObserverError> {
        Ok(spectrum(backend, &stacked(gamma))?
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max))
    };
    let abscissa_without_coupling = abscissa(0.0)?;
    let base = scale / norm_bound(communication).max(f64::MIN_POSITIVE);
    let mut best = (0.0, abscissa_without_coupling);
    for j in GRID.1..=GRID.2 {
        let gamma = base * GRID.0.powi(j);
        let alpha = abscissa(gamma)?;
        if alpha < best.1 {
            best = (gamma, alpha);
        }
    }
    let margin = 1e-9 * scale;
    if crate::util::exceeds(best.1, -margin) || best.1 == -margin {
        return Err(missing(format!(
            "no coupling gain on the grid makes the stacked error matrix Hurwitz (best spectral abscissa {:.2e})",
            best.1
        )));
    }
    Ok(ConsensusDesign {
        observers,
        coupling: best.0,
        spectral_abscissa: best.1,
        abscissa_without_coupling,
    })
}

/// Orthonormal basis of the part of the state observed by `c`: per eigenspace `V_c` of `L`, the
/// directions `V_c N_perp` where `C V_c` has full column rank.
fn observable_basis<B: Backend>(
    backend: &B,
    values: &nalgebra::DVector<f64>,
    v: &DMatrix<f64>,
    c: &DMatrix<f64>,
    scale: f64,
) -> Result<DMatrix<f64>, ObserverError> {
    let n = values.len();
    let mut cols = Vec::new();
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n && (values[end] - values[start]).abs() <= CLUSTER_TOL * scale {
            end += 1;
        }
        let vc = v.columns(start, end - start).into_owned();
        let cv = c * &vc;
        let svd = backend.svd(&cv)?;
        // Right singular vectors of C V_c with nonzero singular value: the observed directions.
        let smax = svd.s.iter().copied().fold(0.0, f64::max);
        let thr = RankTolerance::Relative(1e-8).threshold(cv.nrows(), cv.ncols(), smax.max(1.0));
        let rank = svd.s.iter().filter(|&&s| s > thr).count();
        for r in 0..rank {
            cols.push(&vc * svd.v.column(r));
        }
        start = end;
    }
    Ok(if cols.is_empty() {
        DMatrix::zeros(n, 0)
    } else {
        DMatrix::from_columns(&cols)
    })
}
