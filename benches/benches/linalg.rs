//! Criterion benchmarks of the linear-algebra backends on random Laplacians: symmetric
//! eigendecomposition (values and vectors, undirected graph), general eigendecomposition (values
//! and right vectors, directed graph) and the null space of `[L - lambda I, B]` (undirected,
//! `lambda = lambda_2`, four actuators), at n = 100, 500, 1000, 2000.
//!
//! Ids follow `benches/lib.rs`: `<operation>/<backend>/er-<n>`. `OBSBLOCK_BENCH_QUICK=1` runs
//! n = 50, 100 briefly; `OBSBLOCK_BENCH_SIZES` and `OBSBLOCK_BENCH_BACKEND` override sizes and
//! backends. Large sizes use flat sampling with criterion's minimum of 10 samples.
//!
//! The nalgebra backend is unblocked and single threaded: one general eigendecomposition at
//! n = 2000 takes minutes and a null space (QR + Jacobi SVD) several, so by default it is measured
//! only up to n = 1000 for `eigen` and `null_space` (all sizes for `symmetric_eigen`).
//! `OBSBLOCK_BENCH_NALGEBRA_MAX=<n>` moves that cap (`0` = no cap).
//!
//! The matrices are built here from a seeded Erdős–Rényi graph (edge probability `2 ln(n) / n`,
//! weights in [0.5, 1.5)) drawn from the workspace's one PRNG (`obsblock_graph::Rng`), so the
//! bench depends on no other obsblock crate than obsblock-linalg and that generator.

use std::hint::black_box;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, SamplingMode, criterion_group, criterion_main};
use nalgebra::DMatrix;
use obsblock_benches::{
    Backend as BenchBackend, Family, backends, bench_id, configure, group_settings, sizes,
};
use obsblock_graph::Rng;
use obsblock_linalg::{Backend, C64, EigenVectors, Faer, Nalgebra, RankTolerance};

const SEED: u64 = 0x0B5B_10C5;
const FULL: [usize; 4] = [100, 500, 1000, 2000];
const QUICK: [usize; 2] = [50, 100];
/// Largest n measured on nalgebra for `eigen` and `null_space` unless overridden.
const NALGEBRA_CAP: usize = 1000;
/// Environment variable that moves [`NALGEBRA_CAP`] (`0` = no cap).
const ENV_NALGEBRA_MAX: &str = "OBSBLOCK_BENCH_NALGEBRA_MAX";

/// Whether the nalgebra backend is measured for `operation` at size `n`.
fn nalgebra_measured(operation: &str, n: usize) -> bool {
    if operation == "symmetric_eigen" {
        return true;
    }
    let cap = match std::env::var(ENV_NALGEBRA_MAX) {
        Ok(v) => v.trim().parse::<usize>().unwrap_or_else(|_| {
            eprintln!("obsblock-benches: error: {ENV_NALGEBRA_MAX}={v:?} is not a node count");
            std::process::exit(2)
        }),
        Err(_) => NALGEBRA_CAP,
    };
    cap == 0 || n <= cap
}

/// Actuators of the null-space benchmark.
const ACTUATORS: usize = 4;

/// The Laplacian (`L[k][i] = -w` for an edge i -> k, row sums zero) of a seeded ER graph.
fn laplacian(n: usize, directed: bool) -> DMatrix<f64> {
    let mut rng = Rng::seed_from_u64(SEED ^ n as u64 ^ if directed { 1 << 40 } else { 0 });
    let p = (2.0 * (n as f64).ln() / n as f64).min(1.0);
    let mut l = DMatrix::zeros(n, n);
    for i in 0..n {
        for k in 0..n {
            if i == k || (!directed && k < i) || !rng.chance(p) {
                continue;
            }
            let w = rng.uniform(0.5, 1.5);
            l[(k, i)] -= w;
            l[(k, k)] += w;
            if !directed {
                l[(i, k)] -= w;
                l[(i, i)] += w;
            }
        }
    }
    l
}

/// `[L - lambda_2 I, B]` with actuators spread over the nodes.
fn pencil(l: &DMatrix<f64>) -> DMatrix<C64> {
    let n = l.nrows();
    let lambda = match Faer.symmetric_eigen(l, false) {
        Ok(e) => e.values[1.min(n - 1)],
        Err(e) => panic!("cannot set up the null-space bench at n = {n}: {e}"),
    };
    let mut s = DMatrix::from_fn(n, n + ACTUATORS, |i, j| {
        if j < n {
            C64::new(l[(i, j)] - if i == j { lambda } else { 0.0 }, 0.0)
        } else {
            C64::new(0.0, 0.0)
        }
    });
    for k in 0..ACTUATORS {
        s[(k * n / ACTUATORS, n + k)] = C64::new(1.0, 0.0);
    }
    s
}

fn settings(group: &mut BenchmarkGroup<'_, WallTime>, n: usize) {
    group_settings(group, n);
    group.sampling_mode(if n >= 500 {
        SamplingMode::Flat
    } else {
        SamplingMode::Auto
    });
}

/// One benchmark input: which operation, on which matrix.
enum Input {
    /// `symmetric_eigen` with vectors of an undirected Laplacian.
    Symmetric(DMatrix<f64>),
    /// `eigen` with right vectors of a directed Laplacian.
    General(DMatrix<f64>),
    /// `null_space` of `[L - lambda I, B]`.
    Pencil(DMatrix<C64>),
}

impl Input {
    fn operation(&self) -> &'static str {
        match self {
            Input::Symmetric(_) => "symmetric_eigen",
            Input::General(_) => "eigen",
            Input::Pencil(_) => "null_space",
        }
    }

    fn build(operation: &str, n: usize) -> Input {
        match operation {
            "symmetric_eigen" => Input::Symmetric(laplacian(n, false)),
            "eigen" => Input::General(laplacian(n, true)),
            _ => Input::Pencil(pencil(&laplacian(n, false))),
        }
    }

    /// Run the operation on backend `b`; a failure stops the bench (it would time an error path).
    fn run<B: Backend>(&self, b: B) {
        let ok = match self {
            Input::Symmetric(a) => b.symmetric_eigen(a, true).map(|e| drop(black_box(e))),
            Input::General(a) => b.eigen(a, EigenVectors::Right).map(|e| drop(black_box(e))),
            Input::Pencil(s) => b
                .null_space(s, RankTolerance::Default)
                .map(|e| drop(black_box(e))),
        };
        if let Err(e) = ok {
            panic!("{} failed on {}: {e}", self.operation(), B::NAME);
        }
    }
}

fn bench_operation(c: &mut Criterion, operation: &str) {
    let mut group = c.benchmark_group(operation);
    for n in sizes(&FULL, &QUICK) {
        settings(&mut group, n);
        let input = Input::build(operation, n);
        for backend in backends().iter() {
            if backend == BenchBackend::Nalgebra && !nalgebra_measured(operation, n) {
                continue;
            }
            let id = bench_id(backend, Some(Family::ErdosRenyi), n);
            group.bench_function(id, |bencher| match backend {
                BenchBackend::Nalgebra => bencher.iter(|| input.run(Nalgebra)),
                BenchBackend::Faer => bencher.iter(|| input.run(Faer)),
            });
        }
    }
    group.finish();
}

fn symmetric_eigen(c: &mut Criterion) {
    bench_operation(c, "symmetric_eigen");
}

fn eigen(c: &mut Criterion) {
    bench_operation(c, "eigen");
}

fn null_space(c: &mut Criterion) {
    bench_operation(c, "null_space");
}

criterion_group! {
    name = benches;
    config = configure(Criterion::default());
    targets = symmetric_eigen, eigen, null_space
}
criterion_main!(benches);
