//! Shared fixtures of the observer tests (included with `#[path]` by the `observer_*` test files;
//! compiled alone it only checks its own fixtures).

#![allow(clippy::unwrap_used, clippy::expect_used)] // a failed unwrap is a failed test
#![allow(dead_code)]

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, EigenVectors};

/// Laplacian of an undirected unit-weight network from 1-based edges (via the graph crate).
pub fn laplacian(n: usize, edges: &[(usize, usize)]) -> DMatrix<f64> {
    let edges = edges
        .iter()
        .map(|&(i, k)| obsblock_graph::Edge::unit(i - 1, k - 1));
    obsblock_graph::Network::from_edges(n, false, edges)
        .expect("valid network")
        .laplacian()
}

/// The paper's Laplacian (Section IV), from the built-in scenario.
pub fn paper_laplacian() -> DMatrix<f64> {
    obsblock_graph::Scenario::builtin("paper")
        .expect("the paper scenario is built in")
        .network()
        .laplacian()
}

/// Output matrix of 1-based sensor nodes.
pub fn sensors(n: usize, nodes: &[usize]) -> DMatrix<f64> {
    let mut c = DMatrix::zeros(nodes.len(), n);
    for (row, &z) in nodes.iter().enumerate() {
        c[(row, z - 1)] = 1.0;
    }
    c
}

/// Real poles `-1, ..., -n`.
pub fn integer_poles(n: usize) -> Vec<C64> {
    (1..=n).map(|k| C64::new(-(k as f64), 0.0)).collect()
}

/// Largest relative distance from each requested pole to the nearest eigenvalue of `m` (an
/// independent check: no matching, the nearest eigenvalue, plus the count must agree).
pub fn max_nearest_error<B: Backend>(backend: &B, m: &DMatrix<f64>, poles: &[C64]) -> f64 {
    let eig = backend.eigen(m, EigenVectors::None).expect("eigenvalues");
    assert_eq!(eig.values.len(), poles.len());
    poles
        .iter()
        .map(|p| {
            eig.values
                .iter()
                .map(|z| (z - p).norm())
                .fold(f64::INFINITY, f64::min)
                / p.norm().max(1e-300)
        })
        .fold(0.0, f64::max)
}

/// The published state-feedback gain `F2` with the erratum fixed (entry (1,1) is 0.8773).
pub fn published_f2() -> DMatrix<f64> {
    DMatrix::from_row_slice(
        2,
        11,
        &[
            0.8773, 1.0513, 0.8428, 0.7033, 0.6067, 0.2503, -0.6088, -0.8012, -0.8347, -0.9287,
            -1.1584, //
            -0.732, -0.8773, -0.7033, -0.5869, -0.5063, -0.2089, 0.508, 0.6685, 0.6965, 0.7749,
            0.9667,
        ],
    )
}

/// Random test systems' draws, on the graph crate's seeded generator (the workspace's one PRNG).
pub struct TestRng(obsblock_graph::Rng);

impl TestRng {
    /// Seeded.
    pub fn new(seed: u64) -> Self {
        Self(obsblock_graph::Rng::seed_from_u64(seed))
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0.next_f64()
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
    /// Integer in `lo..=hi`.
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + self.0.index(hi - lo + 1)
    }
}

#[test]
fn paper_laplacian_has_zero_row_sums_and_thirteen_edges() {
    let l = paper_laplacian();
    for i in 0..11 {
        assert!(l.row(i).sum().abs() < 1e-15);
    }
    assert_eq!(l.diagonal().sum(), 26.0);
}
