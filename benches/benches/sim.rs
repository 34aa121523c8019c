//! Criterion benchmarks of the simulation layer.
//!
//! * `exact_propagation/<backend>/ws-<n>`: a dense Watts–Strogatz loop under rank-one state
//!   feedback propagated exactly over 100 samples (one matrix exponential, then 100 products), at
//!   n = 200 and 1000 (quick: 50, 100).
//! * `csr_matvec/sparse/ws-<n>`: one Laplacian product `y = L x` of the compact CSR form, with
//!   criterion's bytes-per-second throughput (matrix data + one read of x + one write of y), at
//!   n = 10^5 (x in cache) and 10^6 (quick: 10^4).
//! * `memory_triad/stream/<n>`: the streaming loop `a = b + s c` over three arrays of n doubles,
//!   the machine's attainable memory bandwidth to compare the product's throughput with.
//! * `adaptive_steps/sparse/ws-<n>`: 200 Dormand–Prince steps (six Laplacian products plus
//!   rank-one updates each) of the 100,000-node loop (quick: 10,000 nodes, 20 steps).
//! * `adaptive_adversary_check/sparse/ws-<n>`: the adversary check of `obsblock simulate`'s
//!   sparse engine on the same loop: two pairs of runs over `[0, 2]`, 201 samples of ten
//!   recorded nodes, the step capped at `3 / rho` as the pipeline caps it.
//!
//! Before the criterion groups, the target run of the issue is timed once and printed:
//! 10,000 adaptive steps of the 100,000-node network under rank-one state feedback (quick:
//! 10,000 nodes, 500 steps), with the achieved Laplacian-product throughput next to the measured
//! triad bandwidth. `OBSBLOCK_BENCH_SIZES` overrides the dense sizes.

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::DVector;
use obsblock_benches::{
    Backend, Family, backends, bench_id, configure, group_settings, quick, sizes,
};
use obsblock_graph::Rng;
use obsblock_graph::generate::watts_strogatz;
use obsblock_linalg::{Faer, Nalgebra};
use obsblock_sim::{
    AdaptiveOptions, ClosedLoop, CompactCsr, Controller, Gain, InitialState, LinearOperator,
    Network, Record, Stepper, TimeGrid, adversary_check_adaptive, simulate_exact,
};

const SEED: u64 = 2026;

/// Values in [-1, 1) from the seeded generator.
fn values(len: usize, seed: u64) -> Vec<f64> {
    let mut rng = Rng::seed_from_u64(seed);
    (0..len).map(|_| rng.uniform(-1.0, 1.0)).collect()
}

/// A Watts–Strogatz network (degree 6, rewiring 0.1) with actuators at nodes 1 and 2, sensors
/// and compromised nodes spread out, closed with the rank-one state feedback
/// `F2 = g 1^T / (1^T vhat)` (1 is the left eigenvector of the consensus mode).
fn ws_loop<M: LinearOperator>(
    n: usize,
    laplacian: impl FnOnce(&obsblock_graph::Network) -> M,
) -> ClosedLoop<M> {
    let net =
        watts_strogatz(&mut Rng::seed_from_u64(SEED), n, 6, 0.1).expect("Watts-Strogatz network");
    let l = laplacian(&net);
    let sensors = [n / 4, n / 2];
    let compromised = [3 * n / 4, n - 1];
    let network = Network::with_nodes(l, &[0, 1], &sensors, &compromised).expect("network");
    let g = DVector::from_vec(vec![0.6, 0.4]);
    let vhat = DVector::from_vec(values(n, 3)).add_scalar(1.0);
    let f2 = Gain::rank_one(&g, &DVector::from_element(n, 1.0), &vhat).expect("rank-one gain");
    ClosedLoop::new(network, Controller::StateFeedback { f2 }).expect("closed loop")
}

fn exact_propagation(c: &mut Criterion) {
    let mut group = c.benchmark_group("exact_propagation");
    for n in sizes(&[200, 1000], &[50, 100]) {
        group_settings(&mut group, n);
        let cl = ws_loop(n, |net| net.laplacian());
        let init = InitialState::new(DVector::from_vec(values(n, 1)));
        let grid = TimeGrid::uniform(0.0, 10.0, 0.1).expect("grid");
        for backend in backends().iter() {
            group.bench_function(bench_id(backend, Some(Family::WattsStrogatz), n), |b| {
                match backend {
                    Backend::Nalgebra => {
                        b.iter(|| simulate_exact(&Nalgebra, &cl, &init, &grid).map(|t| t.samples()))
                    }
                    Backend::Faer => {
                        b.iter(|| simulate_exact(&Faer, &cl, &init, &grid).map(|t| t.samples()))
                    }
                }
            });
        }
    }
    group.finish();
}

/// The compact CSR Laplacian of the benchmark network.
fn sparse_laplacian(net: &obsblock_graph::Network) -> CompactCsr {
    CompactCsr::from_graph(&net.laplacian_csr()).expect("CSR Laplacian")
}

fn large_n() -> usize {
    if quick() { 10_000 } else { 100_000 }
}

fn csr_matvec(c: &mut Criterion) {
    let mut group = c.benchmark_group("csr_matvec");
    group_settings(&mut group, 0);
    // 10^5 nodes: x stays in cache; 10^6: the rewired edges' gathers miss it (prefetched).
    let sizes: &[usize] = if quick() {
        &[10_000]
    } else {
        &[100_000, 1_000_000]
    };
    for &n in sizes {
        let net = watts_strogatz(&mut Rng::seed_from_u64(SEED), n, 6, 0.1)
            .expect("Watts-Strogatz network");
        let l = sparse_laplacian(&net);
        let x = values(n, 5);
        let mut y = vec![0.0; n];
        group.throughput(Throughput::Bytes(l.bytes_per_apply() as u64));
        group.bench_function(bench_id("sparse", Some(Family::WattsStrogatz), n), |b| {
            b.iter(|| {
                l.apply(black_box(&x), &mut y);
                y[0]
            })
        });
    }
    group.finish();
}

/// `a = b + s c` over arrays of `len` doubles.
fn triad(a: &mut [f64], b: &[f64], c: &[f64], s: f64) {
    for ((ai, bi), ci) in a.iter_mut().zip(b).zip(c) {
        *ai = bi + s * ci;
    }
}

/// Triad arrays: 4M doubles (32 MB each, four times the L3 cache) or 1M in quick mode.
fn triad_len() -> usize {
    if quick() { 1 << 20 } else { 1 << 22 }
}

fn memory_triad(c: &mut Criterion) {
    let len = triad_len();
    let (mut a, b, d) = (vec![0.0; len], values(len, 1), values(len, 2));
    let mut group = c.benchmark_group("memory_triad");
    group_settings(&mut group, 0);
    group.throughput(Throughput::Bytes((3 * 8 * len) as u64));
    group.bench_function(bench_id("stream", None, len), |bch| {
        bch.iter(|| {
            triad(black_box(&mut a), black_box(&b), black_box(&d), 1.5);
            a[len / 2]
        })
    });
    group.finish();
}

fn adaptive_steps(c: &mut Criterion) {
    let n = large_n();
    let cl = ws_loop(n, sparse_laplacian);
    let z0 = values(n, 1);
    let steps = if quick() { 20 } else { 200 };
    let mut group = c.benchmark_group("adaptive_steps");
    group_settings(&mut group, n);
    group.bench_function(bench_id("sparse", Some(Family::WattsStrogatz), n), |b| {
        b.iter(|| {
            let mut s = Stepper::new(&cl, 0.0, &z0, AdaptiveOptions::default()).expect("stepper");
            for _ in 0..steps {
                s.step(f64::INFINITY).expect("step");
            }
            s.t()
        })
    });
    group.finish();
}

fn adaptive_adversary_check(c: &mut Criterion) {
    let n = large_n();
    let cl = ws_loop(n, sparse_laplacian);
    let init = InitialState::new(DVector::from_vec(values(n, 1)));
    let vhat = DVector::from_vec(values(n, 5));
    let grid = TimeGrid::uniform(0.0, 2.0, 0.01).expect("grid");
    let rho = cl.network().laplacian().max_abs_row_sum();
    let opts = AdaptiveOptions {
        rtol: 1e-8,
        atol: 1e-8,
        max_step: Some(3.0 / rho),
        record: Record::Nodes((0..10).map(|k| k * (n / 10)).collect()),
        ..AdaptiveOptions::default()
    };
    let mut group = c.benchmark_group("adaptive_adversary_check");
    group_settings(&mut group, n);
    group.bench_function(bench_id("sparse", Some(Family::WattsStrogatz), n), |b| {
        b.iter(|| {
            let (check, stats) =
                adversary_check_adaptive(&cl, &init, &vhat, &grid, &opts).expect("check");
            (check.open_loop_difference, stats.accepted)
        })
    });
    group.finish();
}

/// CPU time (user + system, all threads) of this process so far, from `/proc/self/stat` (Linux;
/// `None` elsewhere). On a shared machine it tells the cost apart from the waiting.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// The 1-minute load average, to judge how shared the machine was during the run.
fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// The target run, timed once: 10,000 adaptive steps of the 100,000-node loop.
fn target_run() {
    let (n, steps) = if quick() {
        (10_000, 500)
    } else {
        (100_000, 10_000)
    };
    let cl = ws_loop(n, sparse_laplacian);
    let z0 = values(n, 1);
    let (start, cpu0) = (Instant::now(), cpu_seconds());
    let mut s = Stepper::new(&cl, 0.0, &z0, AdaptiveOptions::default()).expect("stepper");
    for _ in 0..steps {
        s.step(f64::INFINITY).expect("step");
    }
    let total = start.elapsed().as_secs_f64();
    let cpu = match (cpu0, cpu_seconds()) {
        (Some(a), Some(b)) => format!("{:.1} s CPU over all threads", b - a),
        _ => "CPU time unknown".into(),
    };
    let load = load_average().map_or("unknown".into(), |l| format!("{l:.1}"));
    let stats = s.stats();
    // Time the Laplacian products alone, as many as the run made.
    let l = cl.network().laplacian();
    let mut y = vec![0.0; n];
    let start = Instant::now();
    for _ in 0..stats.applications.min(2000) {
        l.apply(black_box(&z0), &mut y);
    }
    let per_matvec = start.elapsed().as_secs_f64() / stats.applications.min(2000) as f64;
    let gbs = l.bytes_per_apply() as f64 / per_matvec / 1e9;
    let len = triad_len();
    let (mut a, b, d) = (vec![0.0; len], values(len, 1), values(len, 2));
    triad(&mut a, &b, &d, 1.5);
    let start = Instant::now();
    let reps = 20;
    for _ in 0..reps {
        triad(black_box(&mut a), black_box(&b), black_box(&d), 1.5);
    }
    let triad_gbs = (3 * 8 * len * reps) as f64 / start.elapsed().as_secs_f64() / 1e9;
    eprintln!(
        "adaptive target run: n = {n}, nnz(L) = {}, {} accepted + {} rejected steps to t = {:.1} in {total:.2} s wall, {cpu}, \
         load average {load} on {} cores ({:.2} ms per step; {} operator applications, Laplacian products {:.0}% of the time); \
         CSR product {:.2} GB/s vs triad bandwidth {triad_gbs:.2} GB/s ({:.0}%)",
        cl.network().laplacian().nnz(),
        stats.accepted,
        stats.rejected,
        s.t(),
        std::thread::available_parallelism().map_or(1, |p| p.get()),
        1e3 * total / steps as f64,
        stats.applications,
        100.0 * per_matvec * stats.applications as f64 / total,
        gbs,
        100.0 * gbs / triad_gbs,
    );
}

fn benches(c: &mut Criterion) {
    target_run();
    exact_propagation(c);
    csr_matvec(c);
    memory_triad(c);
    adaptive_steps(c);
    adaptive_adversary_check(c);
}

criterion_group!(name = sim; config = configure(Criterion::default()); targets = benches);
criterion_main!(sim);
