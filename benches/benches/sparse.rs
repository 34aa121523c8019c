//! Benchmarks of the sparse design path (obsblock-sparse) on seeded Watts–Strogatz networks
//! (mean degree 6, rewiring 0.1, 3 actuators, 2 compromised, lambda_p = lambda_2):
//!
//! * `sparse_state_feedback`: Lanczos modes, null-space step by deflated CG, low-rank F2 and its
//!   certificates, criterion-sampled at n = 10^4 and 10^5 (quick: 10^4);
//! * `sparse_output_feedback`: the same plus Algorithm 1 with 10 sensors, at n = 10^5 (quick: 10^4);
//! * `sparse_several_modes`: one state feedback blocking the five slowest nonzero modes
//!   (`lambda_2..lambda_6`, issue 14) against the one-mode design of the same network, at
//!   n = 10^5 (quick: 10^4);
//! * `sparse_leak`: the leak Jacobian of the state-feedback gain (issue 15: `m + r + 1` bordered
//!   solves, here 2 + 1 + 1 in lockstep, and `O(m edges)`) against the design it belongs to, at
//!   n = 10^5 (quick: 10^4); from 5e5 nodes one-shot, both timed in the same process;
//! * `sparse_directed`: state feedback on a strongly connected directed Erdős–Rényi network (mean
//!   degree 6) by products alone (Arnoldi on `L`, bordered GMRES for the left vector, the
//!   Newton steps and the null-space solves), with each GMRES
//!   preconditioner, at n = 10^4 (quick too), and one-shot at 10^5 (full only) with the GMRES
//!   iterations of each;
//! * a one-shot scaling report on stderr for every size (default 10^4, 10^5, 10^6; quick 10^4):
//!   wall time of one design, peak resident memory (VmHWM), the certificate, and the growth
//!   exponent `log(t2/t1) / log(n2/n1)` between consecutive sizes. Sizes of 5e5 and more are only
//!   measured one-shot (ten criterion samples of a 10^6-node design would take minutes).
//!
//! `OBSBLOCK_BENCH_SIZES` overrides the size list. A filter (`cargo bench --bench sparse --
//! sparse_directed`) skips the other groups' one-shots too, and `--list` runs none.

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use obsblock_benches::{Family, bench_id, configure, group_settings, quick, selected, sizes};
use obsblock_graph::generate::{RoleOverlap, erdos_renyi, random_roles, watts_strogatz};
use obsblock_graph::{Network, Rng, Roles};
use obsblock_sparse::{
    GmresParams, Preconditioner, SolverPath, SparseDesign, SparseModeChoice, SparseParams,
    SparsePlant, SparseStateFeedback,
};

const FULL: [usize; 3] = [10_000, 100_000, 1_000_000];
const QUICK: [usize; 1] = [10_000];
/// Largest size sampled by criterion; larger ones are one-shot only.
const SAMPLED_LIMIT: usize = 200_000;

fn network(n: usize, sensors: usize) -> (Network, Roles) {
    let mut rng = Rng::seed_from_u64(0x5BA5_E000 ^ n as u64);
    let net = watts_strogatz(&mut rng, n, 6, 0.1).expect("valid Watts-Strogatz parameters");
    let roles =
        random_roles(&mut rng, &net, 3, sensors, 2, RoleOverlap::Disjoint).expect("roles fit");
    (net, roles)
}

fn plant(net: &Network, roles: &Roles) -> SparsePlant {
    SparsePlant::from_network(net, roles.actuators(), roles.sensors(), roles.compromised())
        .expect("valid plant")
}

/// Peak resident set size of this process in MiB (Linux `VmHWM`), if known.
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// One design per size, timed once, with its certificate and the growth exponent.
fn scaling_report() {
    let mut previous: Option<(usize, f64)> = None;
    for n in sizes(&FULL, &QUICK) {
        let (net, roles) = network(n, 0);
        let start = Instant::now();
        let design =
            SparseDesign::new(plant(&net, &roles), &SparseParams::default()).expect("design");
        let sf = design.state_feedback().expect("state feedback");
        let secs = start.elapsed().as_secs_f64();
        let c = &sf.certificate;
        let exponent = previous
            .map(|(m, t)| format!("{:.2}", (secs / t).ln() / ((n as f64) / (m as f64)).ln()))
            .unwrap_or_else(|| "-".into());
        eprintln!(
            "sparse one-shot ws-{n}: {secs:.2} s (exponent {exponent}), peak RSS {:.0} MiB, \
             {} Lanczos products, {} CG steps, certificate blocked {:.1e} adversary {:.1e} pbh {:.1e} \
             kept {:.1e}, lambda_p = {:.6}",
            peak_rss_mib().unwrap_or(f64::NAN),
            design.modes.work,
            design.step.solve_iterations,
            c.blocked_residual,
            c.adversary_residual,
            c.pbh_certificate,
            c.max_kept_residual,
            design.lambda.re
        );
        assert!(c.passes(1e-9), "certificate failed at n = {n}: {c:?}");
        previous = Some((n, secs));
    }
}

fn sparse_state_feedback(c: &mut Criterion) {
    if selected("sparse_state_feedback") {
        scaling_report();
    }
    let mut group = c.benchmark_group("sparse_state_feedback");
    for n in sizes(&FULL, &QUICK)
        .into_iter()
        .filter(|&n| n <= SAMPLED_LIMIT)
    {
        group_settings(&mut group, n);
        let (net, roles) = network(n, 0);
        group.bench_function(bench_id("sparse", Some(Family::WattsStrogatz), n), |b| {
            b.iter(|| {
                let design = SparseDesign::new(plant(&net, &roles), &SparseParams::default())
                    .expect("design");
                black_box(design.state_feedback().expect("state feedback"))
            })
        });
    }
    group.finish();
}

fn sparse_output_feedback(c: &mut Criterion) {
    let mut group = c.benchmark_group("sparse_output_feedback");
    let n = if quick() { 10_000 } else { 100_000 };
    group_settings(&mut group, n);
    let (net, roles) = network(n, 10);
    group.bench_function(bench_id("sparse", Some(Family::WattsStrogatz), n), |b| {
        b.iter(|| {
            let design =
                SparseDesign::new(plant(&net, &roles), &SparseParams::default()).expect("design");
            black_box(
                design
                    .output_feedback(None, 1e-10)
                    .expect("output feedback"),
            )
        })
    });
    group.finish();
}

fn sparse_several_modes(c: &mut Criterion) {
    let mut group = c.benchmark_group("sparse_several_modes");
    let n = if quick() { 10_000 } else { 100_000 };
    group_settings(&mut group, n);
    let (net, roles) = network(n, 0);
    for (name, also_block) in [("one-mode", vec![]), ("five-modes", vec![2, 3, 4, 5])] {
        let params = SparseParams {
            mode: SparseModeChoice::Index(1),
            also_block,
            ..SparseParams::default()
        };
        group.bench_function(bench_id(name, Some(Family::WattsStrogatz), n), |b| {
            b.iter(|| {
                let design = SparseDesign::new(plant(&net, &roles), &params).expect("design");
                let sf = design.state_feedback().expect("state feedback");
                assert!(sf.certificate.passes(1e-9), "{:?}", sf.certificate);
                black_box(sf)
            })
        });
    }
    group.finish();
}

/// The design (modes, null-space step, `F2`) and, separately, the leak Jacobian of its gain.
fn sparse_leak(c: &mut Criterion) {
    let mut group = c.benchmark_group("sparse_leak");
    for n in sizes(&[100_000, 1_000_000], &QUICK) {
        if n > SAMPLED_LIMIT && !selected("sparse_leak") {
            continue;
        }
        let (net, roles) = network(n, 0);
        let design_once = || {
            let design =
                SparseDesign::new(plant(&net, &roles), &SparseParams::default()).expect("design");
            let sf = design.state_feedback().expect("state feedback");
            (design, sf)
        };
        let leak_of = |design: &SparseDesign, sf: &obsblock_sparse::SparseStateFeedback| {
            design
                .leak(&net, &sf.gain, 0, 10, &SparseParams::default())
                .expect("leak Jacobian")
        };
        if n > SAMPLED_LIMIT {
            let start = Instant::now();
            let (design, sf) = design_once();
            let designed = start.elapsed().as_secs_f64();
            let start = Instant::now();
            let leak = leak_of(&design, &sf);
            let leaked = start.elapsed().as_secs_f64();
            eprintln!(
                "sparse_leak one-shot ws-{n}: design {designed:.2} s, leak Jacobian {leaked:.2} s \
                 ({:.2} of the design), worst-case leak {:.4e}, solve residual {:.1e}, peak RSS {:.0} MiB",
                leaked / designed,
                leak.worst_case_leak,
                leak.solve_residual,
                peak_rss_mib().unwrap_or(f64::NAN)
            );
            continue;
        }
        group_settings(&mut group, n);
        group.bench_function(bench_id("design", Some(Family::WattsStrogatz), n), |b| {
            b.iter(|| black_box(design_once()))
        });
        let (design, sf) = design_once();
        group.bench_function(
            bench_id("leak-jacobian", Some(Family::WattsStrogatz), n),
            |b| b.iter(|| black_box(leak_of(&design, &sf))),
        );
    }
    group.finish();
}

/// A strongly connected directed Erdős–Rényi network of mean degree 6 with 4 actuators (its
/// slowest nontrivial mode may be a complex pair, which needs `2m = 4`) and 2 compromised nodes.
fn directed_plant(n: usize) -> SparsePlant {
    let mut rng = Rng::seed_from_u64(0xD1_2EC7 ^ n as u64);
    let net = erdos_renyi(&mut rng, n, 6 * n, true, true).expect("valid Erdos-Renyi parameters");
    let roles = random_roles(&mut rng, &net, 4, 0, 2, RoleOverlap::Disjoint).expect("roles fit");
    plant(&net, &roles)
}

/// The directed design with GMRES preconditioned by `preconditioner`.
fn directed_design(
    plant: &SparsePlant,
    preconditioner: Preconditioner,
) -> (SparseDesign, SparseStateFeedback) {
    let params = SparseParams {
        path: SolverPath::Krylov,
        gmres: GmresParams {
            preconditioner,
            ..GmresParams::default()
        },
        ..SparseParams::default()
    };
    let design = SparseDesign::new(plant.clone(), &params).expect("directed design");
    let sf = design.state_feedback().expect("state feedback");
    assert!(sf.certificate.passes(1e-9), "{:?}", sf.certificate);
    (design, sf)
}

fn sparse_directed(c: &mut Criterion) {
    let preconditioners = [
        ("jacobi", Preconditioner::Jacobi),
        ("gauss-seidel", Preconditioner::SymmetricGaussSeidel),
    ];
    if !quick() && selected("sparse_directed") {
        let n = 100_000;
        let plant = directed_plant(n);
        for (name, preconditioner) in preconditioners {
            let start = Instant::now();
            let (design, sf) = directed_design(&plant, preconditioner);
            eprintln!(
                "sparse_directed one-shot er-{n} {name}: {:.2} s, {} Arnoldi products, {} GMRES \
                 iterations, ||F2|| {:.9}, blocked residual {:.1e}",
                start.elapsed().as_secs_f64(),
                design.modes.work,
                design.step.solve_iterations,
                sf.gain.frobenius_norm(),
                sf.certificate.blocked_residual
            );
        }
    }
    let mut group = c.benchmark_group("sparse_directed");
    let n = 10_000;
    group_settings(&mut group, n);
    let plant = directed_plant(n);
    for (name, preconditioner) in preconditioners {
        group.bench_function(bench_id(name, Some(Family::ErdosRenyi), n), |b| {
            b.iter(|| black_box(directed_design(&plant, preconditioner)))
        });
    }
    group.finish();
}

criterion_group!(
    name = benches;
    config = configure(Criterion::default());
    targets = sparse_state_feedback, sparse_output_feedback, sparse_several_modes, sparse_leak,
        sparse_directed
);
criterion_main!(benches);
