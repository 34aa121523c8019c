//! Criterion benchmarks of pole placement.
//!
//! * `place/<backend>/<n>`: full robust placement (KNV0) at n = 10, 20, 50 on seeded random
//!   systems: `A` Gaussian with entries of variance `1/n`, `B` Gaussian with `m = max(2, n/5)`
//!   inputs, poles a seeded mix of reals and conjugate pairs with real parts in [-5, -0.2].
//!   The systems are written to `$TMPDIR/obsblock-place-systems.json` (`{"a", "b", "poles"}`
//!   per size, the `obsblock place` format) so that other tools can be timed on the same input.
//! * `place/<backend>/ws-<n>` (full runs only): the hard cases, observers of Watts–Strogatz
//!   networks (degree 4, rewiring 0.1) with n = 40 / 5 sensors and n = 100 / 10 sensors, poles
//!   evenly spread over [-3, -1]; also written to the JSON file (keys `ws-40`, `ws-100`).
//! * `place_partial/<backend>/ws-<n>`: partial placement of the 10 slowest modes of an observer on
//!   a Watts–Strogatz network (degree 4, rewiring 0.1, unit weights) observed by 10 sensors, at
//!   n = 500 and 2000. The modal data (10 left eigenpairs) are computed once outside the timing,
//!   as a sparse eigensolver would supply them; the timed call is `place_partial` with the
//!   residual check (`full_check_limit = 0`).
//!
//! `OBSBLOCK_BENCH_QUICK=1`: full placement at n = 10, 20 and partial at n = 100, 200, briefly.

use std::fmt::Write as _;
use std::hint::black_box;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use nalgebra::DMatrix;
use obsblock_benches::{
    Backend as BenchBackend, Family, backends, bench_id, configure, group_settings, quick, sizes,
};
use obsblock_graph::Rng;
use obsblock_graph::generate::watts_strogatz;
use obsblock_linalg::{Backend, C64, Faer, Nalgebra};
use obsblock_observer::{ModalSet, PlaceParams, place, place_partial, slowest_modes};

const SEED: u64 = 0x91AC_E5EE_D000_0001;
const MOVED: usize = 10;
const SENSORS: usize = 10;

/// Seeded uniforms (the graph crate's xoshiro256**) and Box–Muller normals.
struct Gen(Rng);

impl Gen {
    fn uniform(&mut self) -> f64 {
        self.0.next_f64()
    }
    fn normal(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * self.uniform()).cos()
    }
}

/// A placement problem: `A`, `B`, poles.
type System = (DMatrix<f64>, DMatrix<f64>, Vec<C64>);

/// The random system of size `n` (see the module docs).
fn system(n: usize) -> System {
    let mut g = Gen(Rng::seed_from_u64(SEED ^ n as u64));
    let m = (n / 5).max(2);
    let s = 1.0 / (n as f64).sqrt();
    let a = DMatrix::from_fn(n, n, |_, _| g.normal() * s);
    let b = DMatrix::from_fn(n, m, |_, _| g.normal());
    let mut poles = Vec::with_capacity(n);
    while poles.len() < n {
        let re = -0.2 - 4.8 * g.uniform();
        if n - poles.len() >= 2 && g.uniform() < 0.3 {
            let im = 0.1 + 2.9 * g.uniform();
            poles.extend([C64::new(re, im), C64::new(re, -im)]);
        } else {
            poles.push(C64::new(re, 0.0));
        }
    }
    (a, b, poles)
}

fn matrix_json(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = m
        .row_iter()
        .map(|r| {
            format!(
                "[{}]",
                r.iter()
                    .map(|x| format!("{x:e}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

/// Write the systems in the `obsblock place` format, one per size, keyed by n.
fn dump(systems: &[(String, System)]) {
    let mut s = String::from("{");
    for (i, (n, (a, b, poles))) in systems.iter().enumerate() {
        let p: Vec<String> = poles
            .iter()
            .map(|z| format!("[{:e}, {:e}]", z.re, z.im))
            .collect();
        let sep = if i == 0 { "" } else { "," };
        let _ = write!(
            s,
            "{sep}\n\"{n}\": {{\"a\": {}, \"b\": {}, \"poles\": [{}]}}",
            matrix_json(a),
            matrix_json(b),
            p.join(", ")
        );
    }
    s.push_str("\n}\n");
    let path = std::env::temp_dir().join("obsblock-place-systems.json");
    match std::fs::write(&path, s) {
        Ok(()) => eprintln!("place bench: systems written to {}", path.display()),
        Err(e) => eprintln!("place bench: cannot write {}: {e}", path.display()),
    }
}

fn run_place<B: Backend>(b: B, sys: &System) {
    // An error (reported once by `report`) is timed like a result; both are values of `place`.
    drop(black_box(place(
        &b,
        &sys.0,
        &sys.1,
        &sys.2,
        &PlaceParams::default(),
    )));
}

/// Print the accuracy of one placement (outside the timing).
fn report(backend: BenchBackend, n: usize, sys: &System) {
    let p = match backend {
        BenchBackend::Nalgebra => place(&Nalgebra, &sys.0, &sys.1, &sys.2, &PlaceParams::default()),
        BenchBackend::Faer => place(&Faer, &sys.0, &sys.1, &sys.2, &PlaceParams::default()),
    };
    match p {
        Ok(p) => eprintln!(
            "place {backend} n={n} m={}: max_rel_error {:.2e}, cond {:.2e}, ||K|| {:.3e}, {} sweeps",
            sys.1.ncols(),
            p.max_rel_error,
            p.eigenvector_condition,
            p.gain_norm,
            p.iterations
        ),
        Err(e) => eprintln!("place {backend} n={n}: {e}"),
    }
}

/// `A = -L^T`, `B = C_O^T` for a Watts–Strogatz network (degree 4, rewiring 0.1) with `h` sensors.
fn ws_observer(n: usize, h: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut rng = Rng::seed_from_u64(SEED ^ n as u64);
    let net = match watts_strogatz(&mut rng, n, 4, 0.1) {
        Ok(net) => net,
        Err(e) => panic!("cannot generate the bench network: {e}"),
    };
    let mut b = DMatrix::zeros(n, h);
    for j in 0..h {
        b[(j * n / h, j)] = 1.0;
    }
    (-net.laplacian().transpose(), b)
}

fn full(c: &mut Criterion) {
    let mut group = c.benchmark_group("place");
    let mut systems = Vec::new();
    for n in sizes(&[10, 20, 50], &[10, 20]) {
        group_settings(&mut group, n);
        let sys = system(n);
        for backend in backends().iter() {
            report(backend, n, &sys);
            let id = bench_id(backend, None, n);
            group.bench_function(id, |bencher| match backend {
                BenchBackend::Nalgebra => bencher.iter(|| run_place(Nalgebra, &sys)),
                BenchBackend::Faer => bencher.iter(|| run_place(Faer, &sys)),
            });
        }
        systems.push((n.to_string(), sys));
    }
    // The hard cases: observers of Watts–Strogatz networks, poles spread over [-3, -1].
    if !quick() {
        for (n, h) in [(40, 5), (100, 10)] {
            // Seconds per call at n = 100: criterion's minimum sample count.
            group_settings(&mut group, n);
            group.sample_size(10).sampling_mode(SamplingMode::Flat);
            let (a, b) = ws_observer(n, h);
            let poles = (0..n)
                .map(|j| C64::new(-1.0 - 2.0 * j as f64 / (n - 1) as f64, 0.0))
                .collect();
            let sys = (a, b, poles);
            for backend in backends().iter() {
                report(backend, n, &sys);
                let id = bench_id(backend, Some(Family::WattsStrogatz), n);
                group.bench_function(id, |bencher| match backend {
                    BenchBackend::Nalgebra => bencher.iter(|| run_place(Nalgebra, &sys)),
                    BenchBackend::Faer => bencher.iter(|| run_place(Faer, &sys)),
                });
            }
            systems.push((format!("ws-{n}"), sys));
        }
    }
    group.finish();
    dump(&systems);
}

/// The observer dual of a Watts–Strogatz network with `SENSORS` evenly spread sensors:
/// `A = -L^T`, `B = C_O^T`, the `MOVED` slowest modes and their new poles.
fn partial_problem(n: usize) -> (DMatrix<f64>, DMatrix<f64>, ModalSet, Vec<C64>) {
    let (a, b) = ws_observer(n, SENSORS);
    let modes = match slowest_modes(&Faer, &a, MOVED) {
        Ok(m) => m,
        Err(e) => panic!("cannot compute the slow modes: {e}"),
    };
    let poles = (1..=modes.len())
        .map(|j| C64::new(-1.0 - j as f64 / modes.len() as f64, 0.0))
        .collect();
    (a, b, modes, poles)
}

fn partial(c: &mut Criterion) {
    let mut group = c.benchmark_group("place_partial");
    let params = PlaceParams {
        full_check_limit: 0,
        ..PlaceParams::default()
    };
    for n in sizes(&[500, 2000], &[100, 200]) {
        group_settings(&mut group, n);
        group.sampling_mode(if n >= 500 {
            SamplingMode::Flat
        } else {
            SamplingMode::Auto
        });
        let (a, b, modes, poles) = partial_problem(n);
        for backend in backends().iter() {
            let once = match backend {
                BenchBackend::Nalgebra => place_partial(&Nalgebra, &a, &b, &modes, &poles, &params),
                BenchBackend::Faer => place_partial(&Faer, &a, &b, &modes, &poles, &params),
            };
            match once {
                Ok(p) => eprintln!(
                    "place_partial {backend} n={n}: moved {} modes, max_rel_error {:.2e}, invariance residual {:.2e}, ||K|| {:.3e}",
                    p.moved_modes.len(),
                    p.placement.max_rel_error,
                    p.invariance_residual,
                    p.placement.gain_norm
                ),
                Err(e) => panic!("place_partial failed at n = {n}: {e}"),
            }
            let id = bench_id(backend, Some(Family::WattsStrogatz), n);
            group.bench_function(id, |bencher| match backend {
                BenchBackend::Nalgebra => bencher.iter(|| {
                    black_box(place_partial(&Nalgebra, &a, &b, &modes, &poles, &params).is_ok())
                }),
                BenchBackend::Faer => bencher.iter(|| {
                    black_box(place_partial(&Faer, &a, &b, &modes, &poles, &params).is_ok())
                }),
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = configure(Criterion::default());
    targets = full, partial
}
criterion_main!(benches);
