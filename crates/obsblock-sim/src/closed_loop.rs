//! A network with its controller and observers, as one linear system `z' = A z` in error
//! coordinates.
//!
//! # Why error coordinates
//!
//! The state is `z = [x; e_1; ...; e_p]` with `e_i = x - xhat_i` the estimation error of
//! observer i (p = 0 without observers, 1 for the observer-based loop, q for the distributed
//! one). In these coordinates the system matrix is block upper triangular,
//!
//! ```text
//! [ -(L + B F2)   B E_1 F2  ...  B E_p F2        ]      (E_i = e_i e_i^T; for one observer: B F2)
//! [     0      -(L + K_1 C_O1)      0            ]
//! [     0             0     ... -(L + K_p C_Op)  ]
//! ```
//!
//! and the zero blocks are exact zeros in floating point.
//!
//! The observer blocks carry the large gains: in the paper's distributed case two measurements
//! per observer place eleven poles, and the gains reach 6e5 for the poles -1..-11 (3e10 when
//! those poles are doubled; the gains grow like a high power of the pole radius). `L + K C_O` is
//! then far from normal and its eigenvalues are very sensitive to perturbations. In the
//! coordinates `[x; xhat_1; ...]` the same loop has full off-diagonal blocks (`K_i C_Oi` below
//! the diagonal, `B F` everywhere above): rounding errors of relative size `2^-53` in entries of
//! size `|K|` no longer respect the triangular structure, they couple the plant and the observers
//! through the hypersensitive observer spectrum, and the estimation error `x - xhat` is then
//! recovered by cancellation between two large, nearly equal numbers. Measured on the paper's
//! distributed loop with exact propagation of both forms (test `sim_paper`): error coordinates
//! agree with a direct evaluation to 5e-12, the `[x; xhat]` form only to 8e-8; with the poles
//! doubled the `[x; xhat]` simulation overflows (an independent check with other tools saw
//! "errors" of 1e48) while error coordinates stay finite and bounded. In error coordinates
//! each block is only perturbed within itself, the estimation errors decay as designed and `x`
//! sees them only through the one-way coupling.

use nalgebra::{DMatrix, DVector};

use crate::SimError;
use crate::error::check_finite_vector;
use crate::network::{Controller, Network, Sparse};
use crate::operator::LinearOperator;

/// An observer in normalised form: its output matrix (sparse and dense) and gain.
#[derive(Debug, Clone)]
struct ObserverBlock {
    c: Sparse,
    k: DMatrix<f64>,
}

/// Where the loop starts: the plant state and, optionally, each observer's initial estimate
/// (zero by default, as in the paper, so that `e_i(0) = x(0)`).
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// `x(0)`.
    pub x: DVector<f64>,
    /// `xhat_i(0)`, one per observer; `None` means all zero.
    pub estimates: Option<Vec<DVector<f64>>>,
}

impl InitialState {
    /// Start at `x(0)` with every observer at zero.
    pub fn new(x: DVector<f64>) -> Self {
        Self { x, estimates: None }
    }

    /// Give each observer's initial estimate.
    pub fn with_estimates(mut self, estimates: Vec<DVector<f64>>) -> Self {
        self.estimates = Some(estimates);
        self
    }
}

/// A closed loop `z' = A z` over the Laplacian type `M`; see the module docs for the coordinates.
#[derive(Debug, Clone)]
pub struct ClosedLoop<M> {
    network: Network<M>,
    controller: Controller,
    observers: Vec<ObserverBlock>,
}

impl<M: LinearOperator> ClosedLoop<M> {
    /// Close the loop of `network` with `controller`, checking every gain's shape and values.
    pub fn new(network: Network<M>, controller: Controller) -> Result<Self, SimError> {
        controller.check(network.nodes(), network.inputs(), network.c_o().nrows())?;
        let observers = match &controller {
            Controller::ObserverBased { k, .. } => vec![ObserverBlock {
                c: network.c_o_sparse.clone(),
                k: k.clone(),
            }],
            Controller::Distributed { observers, .. } => observers
                .iter()
                .map(|o| ObserverBlock {
                    c: Sparse::from_dense(&o.c_o),
                    k: o.k.clone(),
                })
                .collect(),
            _ => Vec::new(),
        };
        Ok(Self {
            network,
            controller,
            observers,
        })
    }

    /// The plant.
    pub fn network(&self) -> &Network<M> {
        &self.network
    }

    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Number of nodes n.
    pub fn nodes(&self) -> usize {
        self.network.nodes()
    }

    /// Number of observers p (0, 1, or q).
    pub fn observers(&self) -> usize {
        self.observers.len()
    }

    /// Dimension of `z = [x; e_1; ...; e_p]`: `n (1 + p)`.
    pub fn state_dim(&self) -> usize {
        self.nodes() * (1 + self.observers())
    }

    /// `z(0) = [x(0); x(0) - xhat_1(0); ...]`, after checking lengths and values.
    pub fn initial_vector(&self, init: &InitialState) -> Result<DVector<f64>, SimError> {
        let n = self.nodes();
        if init.x.len() != n {
            return Err(SimError::InitialStateLength {
                expected: n,
                found: init.x.len(),
            });
        }
        check_finite_vector("x(0)", init.x.as_slice())?;
        let p = self.observers();
        let mut z = DVector::zeros(n * (1 + p));
        z.rows_mut(0, n).copy_from(&init.x);
        match &init.estimates {
            None => {
                for i in 0..p {
                    z.rows_mut(n * (1 + i), n).copy_from(&init.x);
                }
            }
            Some(est) => {
                if est.len() != p {
                    return Err(SimError::EstimateCount {
                        expected: p,
                        found: est.len(),
                    });
                }
                for (i, xhat) in est.iter().enumerate() {
                    if xhat.len() != n {
                        return Err(SimError::EstimateLength {
                            observer: i + 1,
                            expected: n,
                            found: xhat.len(),
                        });
                    }
                    check_finite_vector(
                        &format!("initial estimate of observer {}", i + 1),
                        xhat.as_slice(),
                    )?;
                    z.rows_mut(n * (1 + i), n).copy_from(&(&init.x - xhat));
                }
            }
        }
        Ok(z)
    }

    /// The input `u` (length q) at block state `z`.
    pub fn input(&self, z: &[f64]) -> Vec<f64> {
        let n = self.nodes();
        let x = &z[..n];
        match &self.controller {
            Controller::ObserverBased { f2, .. } => {
                // u = -F2 xhat = -F2 (x - e).
                let mut u = vec![0.0; self.network.inputs()];
                f2.mul_add(-1.0, x, &mut u);
                f2.mul_add(1.0, &z[n..2 * n], &mut u);
                u
            }
            Controller::Distributed { f2, .. } => (0..self.network.inputs())
                .map(|i| {
                    let e = &z[n * (1 + i)..n * (2 + i)];
                    -f2.row_dot(i, x) + f2.row_dot(i, e)
                })
                .collect(),
            _ => self.input_sampled(&|j| x[j], &self.input_dots(x)),
        }
    }

    /// The functionals of `x` the input of a loop without observers needs beyond single entries
    /// ([`Gain::dots`](crate::Gain) of a state-feedback gain; none for the other loops).
    pub(crate) fn input_dots(&self, x: &[f64]) -> Vec<f64> {
        match &self.controller {
            Controller::StateFeedback { f2 } => f2.dots(x),
            _ => Vec::new(),
        }
    }

    /// The input of a loop without observers from `x` entry by entry (only the sensors are
    /// read) and its [`ClosedLoop::input_dots`].
    pub(crate) fn input_sampled(&self, x: &dyn Fn(usize) -> f64, dots: &[f64]) -> Vec<f64> {
        let mut u = vec![0.0; self.network.inputs()];
        match &self.controller {
            Controller::OutputFeedback { f1 } => {
                let y = self.network.c_o_sparse.mul_at(x);
                for (j, &yj) in y.iter().enumerate() {
                    for (ui, fij) in u.iter_mut().zip(f1.column(j).iter()) {
                        *ui -= fij * yj;
                    }
                }
            }
            Controller::StateFeedback { f2 } => f2.mul_add_dots(-1.0, dots, &mut u),
            _ => {}
        }
        u
    }

    /// The operator's outputs `y_O = C_O x` at block state `z`.
    pub fn operator_output(&self, z: &[f64]) -> Vec<f64> {
        self.network.c_o_sparse.mul(&z[..self.nodes()])
    }

    /// The adversary's outputs `y_A = C_A x` at block state `z`.
    pub fn adversary_output(&self, z: &[f64]) -> Vec<f64> {
        self.network.c_a_sparse.mul(&z[..self.nodes()])
    }

    /// The plant block `-(L + B F)` of the system matrix with the loop's effective state gain
    /// (`F1 C_O` or `F2`; nothing for the open loop).
    pub fn plant_matrix(&self) -> DMatrix<f64> {
        let mut a = -self.network.laplacian().to_dense();
        let b = self.network.b();
        match &self.controller {
            Controller::Open => {}
            Controller::OutputFeedback { f1 } => a -= b * (f1 * self.network.c_o()),
            Controller::StateFeedback { f2 }
            | Controller::ObserverBased { f2, .. }
            | Controller::Distributed { f2, .. } => a -= b * f2.to_dense(),
        }
        a
    }

    /// The full block system matrix `A` in error coordinates (dimension [`state_dim`](Self::state_dim)).
    pub fn dense_matrix(&self) -> DMatrix<f64> {
        let n = self.nodes();
        let dim = self.state_dim();
        let mut a = DMatrix::zeros(dim, dim);
        a.view_mut((0, 0), (n, n)).copy_from(&self.plant_matrix());
        let l = self.network.laplacian().to_dense();
        let b = self.network.b();
        match &self.controller {
            Controller::ObserverBased { f2, .. } => {
                a.view_mut((0, n), (n, n)).copy_from(&(b * f2.to_dense()));
            }
            Controller::Distributed { f2, .. } => {
                let f = f2.to_dense();
                for i in 0..self.observers() {
                    let coupling = b.column(i) * f.row(i);
                    a.view_mut((0, n * (1 + i)), (n, n)).copy_from(&coupling);
                }
            }
            _ => {}
        }
        for (i, o) in self.observers.iter().enumerate() {
            let c = self.observer_output_matrix(i);
            let block = -(&l + &o.k * c);
            a.view_mut((n * (1 + i), n * (1 + i)), (n, n))
                .copy_from(&block);
        }
        a
    }

    /// The output matrix observer i (0-based) measures through.
    fn observer_output_matrix(&self, i: usize) -> DMatrix<f64> {
        match &self.controller {
            Controller::Distributed { observers, .. } => observers[i].c_o.clone(),
            _ => self.network.c_o().clone(),
        }
    }

    /// The same network closed with another controller.
    pub fn with_controller(&self, controller: Controller) -> Result<Self, SimError>
    where
        M: Clone,
    {
        Self::new(self.network.clone(), controller)
    }
}

impl<M: LinearOperator> LinearOperator for ClosedLoop<M> {
    fn dim(&self) -> usize {
        self.state_dim()
    }

    fn apply(&self, z: &[f64], out: &mut [f64]) {
        let n = self.nodes();
        let u = self.input(z);
        let (out_x, out_e) = out.split_at_mut(n);
        self.network.laplacian().apply_scaled(-1.0, &z[..n], out_x);
        self.network.b_sparse.mul_add(1.0, &u, out_x);
        for (i, (o, out_i)) in self
            .observers
            .iter()
            .zip(out_e.chunks_exact_mut(n))
            .enumerate()
        {
            let e = &z[n * (1 + i)..n * (2 + i)];
            self.network.laplacian().apply(e, out_i);
            let ce = o.c.mul(e);
            for (v, kv) in out_i.iter_mut().zip(0..n) {
                let mut s = *v;
                for (j, &cej) in ce.iter().enumerate() {
                    s += o.k[(kv, j)] * cej;
                }
                *v = -s;
            }
        }
    }

    fn bytes_per_apply(&self) -> usize {
        let gains: usize = self.observers.iter().map(|o| 8 * o.k.len()).sum();
        (1 + self.observers()) * self.network.laplacian().bytes_per_apply() + gains
    }
}
