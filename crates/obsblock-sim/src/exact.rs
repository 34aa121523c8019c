//! Exact propagation of dense loops: `z(t_{k+1}) = exp(A (t_{k+1} - t_k)) z(t_k)`.
//!
//! The transition matrix is computed once per distinct step size (once for a uniform grid, twice
//! when the last step is shorter), so every sample is exact to rounding, with no truncation error
//! growing over time. The cost is one matrix exponential of the block system (order n (1 + p))
//! plus one matrix-vector product per sample.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::Backend;

use crate::SimError;
use crate::closed_loop::{ClosedLoop, InitialState};
use crate::expm::expm;
use crate::grid::TimeGrid;
use crate::operator::LinearOperator;
use crate::trace::{Record, Recorder, Trace};

/// Transition matrices `exp(A h)` for each step size met so far.
pub struct Propagator<'b, B> {
    backend: &'b B,
    a: DMatrix<f64>,
    cache: Vec<(f64, DMatrix<f64>)>,
}

impl<'b, B: Backend> Propagator<'b, B> {
    /// A propagator for `z' = A z`.
    pub fn new(backend: &'b B, a: DMatrix<f64>) -> Self {
        Self {
            backend,
            a,
            cache: Vec::new(),
        }
    }

    /// `exp(A h)`, computed on first use of this step size.
    pub fn transition(&mut self, h: f64) -> Result<&DMatrix<f64>, SimError> {
        let pos = match self
            .cache
            .iter()
            .position(|(s, _)| (s - h).abs() <= 4.0 * f64::EPSILON * h)
        {
            Some(pos) => pos,
            None => {
                let phi = expm(self.backend, &(&self.a * h))?;
                self.cache.push((h, phi));
                self.cache.len() - 1
            }
        };
        Ok(&self.cache[pos].1)
    }

    /// Number of distinct step sizes (matrix exponentials computed).
    pub fn exponentials(&self) -> usize {
        self.cache.len()
    }
}

/// Simulate a loop on a grid by exact propagation, recording everything.
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use obsblock_linalg::Nalgebra;
/// use obsblock_sim::{simulate_exact, ClosedLoop, Controller, InitialState, Network, TimeGrid};
///
/// // Two nodes joined by a unit edge: x1 - x2 decays as exp(-2 t), the mean stays.
/// let l = DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0]);
/// let net = Network::with_nodes(l, &[0], &[0], &[1]).unwrap();
/// let cl = ClosedLoop::new(net, Controller::Open).unwrap();
/// let init = InitialState::new(DVector::from_vec(vec![1.0, -1.0]));
/// let trace = simulate_exact(&Nalgebra, &cl, &init, &TimeGrid::uniform(0.0, 1.0, 0.1).unwrap()).unwrap();
/// let x = trace.state(10).unwrap();
/// assert!((x[0] - (-2.0_f64).exp()).abs() < 1e-14);
/// ```
pub fn simulate_exact<B: Backend, M: LinearOperator>(
    backend: &B,
    cl: &ClosedLoop<M>,
    init: &InitialState,
    grid: &TimeGrid,
) -> Result<Trace, SimError> {
    simulate_exact_with(backend, cl, init, grid, Record::Full)
}

/// [`simulate_exact`] keeping what `record` asks for.
pub fn simulate_exact_with<B: Backend, M: LinearOperator>(
    backend: &B,
    cl: &ClosedLoop<M>,
    init: &InitialState,
    grid: &TimeGrid,
    record: Record,
) -> Result<Trace, SimError> {
    let mut z = cl.initial_vector(init)?;
    let mut prop = Propagator::new(backend, cl.dense_matrix());
    let mut rec = Recorder::new(cl, &record, grid.len())?;
    let times = grid.times();
    rec.push(times[0], z.as_slice());
    let mut next = DVector::zeros(z.len());
    for k in 0..times.len() - 1 {
        let phi = prop.transition(grid.step(k))?;
        phi.mul_to(&z, &mut next);
        std::mem::swap(&mut z, &mut next);
        if z.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t: times[k + 1] });
        }
        rec.push(times[k + 1], z.as_slice());
    }
    Ok(rec.finish())
}
