//! Luenberger observer gains by duality.
//!
//! The observer `xhat' = -L xhat + B u + K (y_O - C_O xhat)` has error dynamics
//! `e' = -(L + K C_O) e`. Transposing, `-(L + K C_O)^T = -L^T - C_O^T K^T = A - B G` with
//! `A = -L^T`, `B = C_O^T`, `G = K^T`: so `G = place(-L^T, C_O^T, poles)` and `K = G^T`
//! (MATLAB's `place(A', C', p)'`). The eigenvalues of `-(L + K C_O)` are recomputed from `K` to
//! check the result independently of the dual problem.
//!
//! The PBH controllability test of the dual pair is the observability test of `(C_O, -L)`, so an
//! uncontrollable dual mode is reported as [`ObserverError::Unobservable`].
//!
//! # Default poles
//! When no poles are given, the observer speeds up the slow modes only (partial placement):
//! with `h` sensors, the `k = min(n, 2h)` slowest modes of `-L` (largest real parts, the zero
//! mode first) move to `-rho (1 + j / k)`, `j = 1..k`, where `rho` is the decay rate of the slowest
//! kept mode (`|Re|` of the `(k+1)`-th slowest mode of `-L`), or, when every mode moves, the
//! fastest rate `max |Re(lambda)|` (1 if `L = 0`). The error then decays at least at rate `rho`,
//! the moved poles stay within a factor 2 of the network's own time scale (a pole closer than a
//! quarter spacing `rho / (4k)` to a kept mode is pushed to that distance, since near-coincident
//! moved and kept eigenvalues are sensitive), and `k <= 2h` keeps the
//! small placement problem well conditioned (full placement of all n poles through few sensors is
//! not, see [`crate::PlaceWarning::PolesMissed`]).

use std::fmt;

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors};

use crate::error::fmt_c;
use crate::util::check_finite;
use crate::{
    ModalSet, PartialPlacement, PlaceError, PlaceMethod, PlaceParams, PlaceWarning, Placement,
    place, place_partial,
};

/// Why an observer could not be designed.
#[derive(Debug, Clone, PartialEq)]
pub enum ObserverError {
    /// `(C_O, -L)` is not observable: the sensors cannot see this mode of `-L`.
    Unobservable {
        /// The mode of `-L` (an eigenvalue of `-L`).
        mode: C64,
        /// Its PBH observability margin.
        margin: f64,
        /// The threshold it fell below.
        threshold: f64,
    },
    /// Some local pairs `(C_Oi, -L)` of a distributed design are not observable.
    LocalUnobservable {
        /// Each failing actuation node with its sensors and the worst mode.
        failures: Vec<LocalFailure>,
        /// Whether the union of all local sensors observes the network.
        union_observable: bool,
    },
    /// The consensus variant was asked for but could not be certified.
    ConsensusNotCertified {
        /// What is missing, in words.
        what: String,
    },
    /// Any other placement failure (shapes, poles, numerics).
    Place(PlaceError),
}

/// One actuation node whose local sensors miss a mode.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalFailure {
    /// The actuation node, 0-based (messages print it 1-based).
    pub node: usize,
    /// Its sensors, 0-based.
    pub sensors: Vec<usize>,
    /// The worst unobservable mode of `-L`.
    pub mode: C64,
    /// Its margin.
    pub margin: f64,
}

impl fmt::Display for ObserverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unobservable {
                mode,
                margin,
                threshold,
            } => write!(
                f,
                "the sensors cannot observe the mode {} of -L (PBH margin {margin:.2e} below {threshold:.1e}); \
                 add a sensor that sees this mode",
                fmt_c(*mode)
            ),
            Self::LocalUnobservable {
                failures,
                union_observable,
            } => {
                write!(f, "local observers are not all possible:")?;
                for x in failures {
                    let s: Vec<String> = x.sensors.iter().map(|s| (s + 1).to_string()).collect();
                    write!(
                        f,
                        " node {} (sensors {}) cannot observe mode {} (margin {:.2e});",
                        x.node + 1,
                        s.join(", "),
                        fmt_c(x.mode),
                        x.margin
                    )?;
                }
                if *union_observable {
                    write!(
                        f,
                        " the union of the local sensors is observable, so the consensus variant of Section III-C \
                         applies (observers exchange estimates; `distributed_consensus_observers`)"
                    )
                } else {
                    write!(
                        f,
                        " even the union of the local sensors does not observe the network; add sensors"
                    )
                }
            }
            Self::ConsensusNotCertified { what } => {
                write!(f, "consensus observers not certified: {what}")
            }
            Self::Place(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ObserverError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Place(e) => Some(e),
            _ => None,
        }
    }
}

impl From<PlaceError> for ObserverError {
    fn from(e: PlaceError) -> Self {
        match e {
            // The dual pair's uncontrollable mode mu of -L^T is an unobservable mode of -L.
            PlaceError::Uncontrollable {
                mode,
                margin,
                threshold,
            } => Self::Unobservable {
                mode,
                margin,
                threshold,
            },
            other => Self::Place(other),
        }
    }
}

impl From<obsblock_linalg::LinalgError> for ObserverError {
    fn from(e: obsblock_linalg::LinalgError) -> Self {
        Self::Place(PlaceError::Linalg(e))
    }
}

/// Which poles the observer got.
#[derive(Debug, Clone, PartialEq)]
pub enum ObserverPoles {
    /// All `n` poles were placed.
    Full,
    /// Only these modes of `-L` were moved (partial placement, e.g. the default rule); the
    /// other modes of `-L` are kept.
    Partial {
        /// The modes of `-L` that were moved.
        moved_modes: Vec<C64>,
        /// Largest relative change of a kept mode (when checked densely).
        kept_max_error: Option<f64>,
    },
}

/// An observer gain and its checks.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverDesign {
    /// `K` (n x h): `eig(-(L + K C_O))` are the requested poles (plus the kept modes for partial).
    pub k: DMatrix<f64>,
    /// The requested (or default) poles, in placement order.
    pub poles: Vec<C64>,
    /// The recomputed eigenvalues of `-(L + K C_O)` matched to `poles`.
    pub achieved_poles: Vec<C64>,
    /// Largest relative pole error.
    pub max_rel_error: f64,
    /// Condition number of the placed eigenvector matrix.
    pub eigenvector_condition: f64,
    /// Spectral norm of `K`.
    pub gain_norm: f64,
    /// The placement method used.
    pub method: PlaceMethod,
    /// Full or partial placement.
    pub placement: ObserverPoles,
    /// Warnings of the placement (pole misses, large gains).
    pub warnings: Vec<PlaceWarning>,
}

impl ObserverDesign {
    /// The method as reported in JSON (`"knv0"`, `"direct-eigenvector"`, with `"partial-"` prefix).
    pub fn method_name(&self) -> String {
        match self.placement {
            ObserverPoles::Full => self.method.name().to_string(),
            ObserverPoles::Partial { .. } => format!("partial-{}", self.method.name()),
        }
    }
}

fn check_observer_input(l: &DMatrix<f64>, c_o: &DMatrix<f64>) -> Result<(), ObserverError> {
    if l.nrows() != l.ncols() || l.nrows() == 0 {
        return Err(PlaceError::DimensionMismatch {
            what: format!(
                "L is {} x {}; it must be square and non-empty",
                l.nrows(),
                l.ncols()
            ),
        }
        .into());
    }
    if c_o.ncols() != l.nrows() || c_o.nrows() == 0 {
        return Err(PlaceError::DimensionMismatch {
            what: format!(
                "C_O is {} x {}; it needs {} columns and at least one row (sensor)",
                c_o.nrows(),
                c_o.ncols(),
                l.nrows()
            ),
        }
        .into());
    }
    check_finite("L", l)?;
    check_finite("C_O", c_o)?;
    Ok(())
}

/// Observer gain `K` (n x h) with `eig(-(L + K C_O)) = poles`; `None` applies the default rule of
/// the module docs (partial placement of the slow modes).
pub fn observer_gain<B: Backend>(
    backend: &B,
    l: &DMatrix<f64>,
    c_o: &DMatrix<f64>,
    poles: Option<&[C64]>,
    params: &PlaceParams,
) -> Result<ObserverDesign, ObserverError> {
    check_observer_input(l, c_o)?;
    let a = -l.transpose();
    let b = c_o.transpose();
    match poles {
        Some(p) => {
            let placement = place(backend, &a, &b, p, params)?;
            finish_full(backend, l, c_o, placement, params)
        }
        None => {
            let (modes, new_poles) = default_poles(backend, l, c_o.nrows())?;
            observer_gain_partial(backend, l, c_o, &modes, &new_poles, params)
        }
    }
}

/// Observer gain moving only `modes` to `poles`. `modes` are modes `mu` of `-L` with the
/// RIGHT eigenvectors of `L` (`L v = -mu v`): these are the left eigenpairs of the dual
/// `A = -L^T`. [`crate::slowest_modes`]`(backend, &(-l.transpose()), k)` computes them densely.
pub fn observer_gain_partial<B: Backend>(
    backend: &B,
    l: &DMatrix<f64>,
    c_o: &DMatrix<f64>,
    modes: &ModalSet,
    poles: &[C64],
    params: &PlaceParams,
) -> Result<ObserverDesign, ObserverError> {
    check_observer_input(l, c_o)?;
    let a = -l.transpose();
    let b = c_o.transpose();
    let PartialPlacement {
        placement,
        moved_modes,
        kept_max_error,
        ..
    } = place_partial(backend, &a, &b, modes, poles, params)?;
    // The partial check recomputed eig(A - B G) = eig(-(L + K C_O))^T densely (or checked the
    // invariant subspace for large n); the spectra of a matrix and its transpose coincide.
    let k = placement.gain.transpose();
    Ok(ObserverDesign {
        k,
        poles: placement.poles,
        achieved_poles: placement.achieved_poles,
        max_rel_error: placement.max_rel_error,
        eigenvector_condition: placement.eigenvector_condition,
        gain_norm: placement.gain_norm,
        method: placement.method,
        placement: ObserverPoles::Partial {
            moved_modes,
            kept_max_error,
        },
        warnings: placement.warnings,
    })
}

/// Recompute `eig(-(L + K C_O))` from the transposed gain and report.
fn finish_full<B: Backend>(
    backend: &B,
    l: &DMatrix<f64>,
    c_o: &DMatrix<f64>,
    placement: Placement,
    params: &PlaceParams,
) -> Result<ObserverDesign, ObserverError> {
    let k = placement.gain.transpose();
    let computed = crate::poles::spectrum(backend, &-(l + &k * c_o))?;
    let floor = crate::poles::error_floor(crate::util::norm_bound(l), &placement.poles);
    let (achieved, max_rel_error) = crate::poles::matched(&placement.poles, &computed, floor);
    let mut warnings = placement.warnings.clone();
    // The primal recomputation is the one reported; keep the warning consistent with it.
    warnings.retain(|w| !matches!(w, PlaceWarning::PolesMissed { .. }));
    if crate::util::exceeds(max_rel_error, params.accuracy) {
        warnings.push(PlaceWarning::PolesMissed {
            max_rel_error,
            accuracy: params.accuracy,
            eigenvector_condition: placement.eigenvector_condition,
        });
    }
    Ok(ObserverDesign {
        k,
        poles: placement.poles,
        achieved_poles: achieved,
        max_rel_error,
        eigenvector_condition: placement.eigenvector_condition,
        gain_norm: placement.gain_norm,
        method: placement.method,
        placement: ObserverPoles::Full,
        warnings,
    })
}

/// The default observer poles of the module docs: the modes to move (left eigenpairs of
/// `-L^T`) and their new poles.
pub fn default_poles<B: Backend>(
    backend: &B,
    l: &DMatrix<f64>,
    sensors: usize,
) -> Result<(ModalSet, Vec<C64>), ObserverError> {
    let n = l.nrows();
    let a = -l.transpose();
    let k = n.min(2 * sensors.max(1));
    let modes = crate::slowest_modes(backend, &a, k)?;
    let k = modes.len();
    let all: Vec<C64> = backend
        .eigen(&a, EigenVectors::None)?
        .values
        .iter()
        .copied()
        .collect();
    let rho = if k < n {
        // The slowest kept mode: the largest real part among the modes not moved.
        let mut re: Vec<f64> = all.iter().map(|z| z.re).collect();
        re.sort_by(|x, y| y.total_cmp(x));
        re[k].abs()
    } else {
        all.iter().map(|z| z.re.abs()).fold(0.0, f64::max)
    };
    let rho = if rho > 0.0 { rho } else { 1.0 };
    // Keep a quarter of the spacing away from the kept modes: a new pole close to a kept
    // eigenvalue makes that eigenvalue sensitive (the pair approaches a Jordan block).
    let moved = crate::poles::match_poles(modes.values(), &all, 1.0);
    let kept: Vec<C64> = (0..n)
        .filter(|i| !moved.contains(i))
        .map(|i| all[i])
        .collect();
    let gap = rho / (4.0 * k as f64);
    let poles = (1..=k)
        .map(|j| {
            let mut p = -rho * (1.0 + j as f64 / k as f64);
            let nearest = kept
                .iter()
                .min_by(|x, y| (x.re - p).abs().total_cmp(&(y.re - p).abs()));
            if let Some(mu) = nearest.filter(|mu| (mu.re - p).abs() < gap && mu.im.abs() < gap) {
                p = if p <= mu.re { mu.re - gap } else { mu.re + gap };
            }
            C64::new(p, 0.0)
        })
        .collect();
    Ok((modes, poles))
}
