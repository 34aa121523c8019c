//! Criterion benchmarks of the network layer: seeded generators, Laplacian assembly (dense and
//! CSR) and scenario parsing, at sizes up to a million nodes.
//!
//! Ids follow `benches/lib.rs`: `generate/sparse/<family>-<n>`, `laplacian/dense/<family>-<n>`,
//! `laplacian/csr/<family>-<n>`, `scenario_load/json/<family>-<n>`, `scenario_load/edges/<family>-<n>`.
//! `OBSBLOCK_BENCH_QUICK=1` runs small sizes briefly; `OBSBLOCK_BENCH_SIZES` and
//! `OBSBLOCK_BENCH_FAMILY` override sizes and families.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use obsblock_benches::{
    Family as BenchFamily, bench_id, configure, families, group_settings, sizes,
};
use obsblock_graph::generate::{Family, RoleOverlap, random_roles};
use obsblock_graph::{Network, Rng, Scenario};

const SEED: u64 = 2024;

/// Largest dense Laplacian benchmarked (128 MB).
const DENSE_MAX: usize = 4_000;

fn family(f: BenchFamily, n: usize) -> Family {
    // Every bench family tag is one of obsblock-graph's standard families.
    Family::standard(f.tag(), n).unwrap_or(Family::Ring {
        nodes: n,
        directed: false,
    })
}

fn network(f: BenchFamily, n: usize) -> Network {
    match family(f, n).generate(&mut Rng::seed_from_u64(SEED)) {
        Ok(net) => net,
        Err(e) => panic!("cannot generate {}-{n}: {e}", f.tag()),
    }
}

const ALL: [BenchFamily; 4] = BenchFamily::ALL;

fn generate(c: &mut Criterion) {
    let mut group = c.benchmark_group("generate");
    for f in families(&ALL) {
        for n in sizes(&[1_000, 10_000, 100_000, 1_000_000], &[1_000, 10_000]) {
            group_settings(&mut group, n);
            let fam = family(f, n);
            group.bench_function(bench_id("sparse", Some(f), n), |b| {
                b.iter(|| {
                    fam.generate(&mut Rng::seed_from_u64(SEED))
                        .map(|net| net.arc_count())
                })
            });
        }
    }
    group.finish();
}

fn laplacian(c: &mut Criterion) {
    let mut group = c.benchmark_group("laplacian");
    for f in families(&[BenchFamily::WattsStrogatz, BenchFamily::ErdosRenyi]) {
        // n^2 doubles: sizes above DENSE_MAX (from OBSBLOCK_BENCH_SIZES) are skipped.
        for n in sizes(&[100, 500, 1_000, 2_000], &[100, 500])
            .into_iter()
            .filter(|&n| n <= DENSE_MAX)
        {
            group_settings(&mut group, n);
            let net = network(f, n);
            group.bench_function(bench_id("dense", Some(f), n), |b| {
                b.iter(|| black_box(&net).laplacian())
            });
        }
        for n in sizes(&[1_000, 10_000, 100_000, 1_000_000], &[1_000, 10_000]) {
            group_settings(&mut group, n);
            let net = network(f, n);
            group.bench_function(bench_id("csr", Some(f), n), |b| {
                b.iter(|| black_box(&net).laplacian_csr())
            });
        }
    }
    group.finish();
}

fn scenario_load(c: &mut Criterion) {
    let mut group = c.benchmark_group("scenario_load");
    for f in families(&[BenchFamily::WattsStrogatz]) {
        for n in sizes(&[10_000, 100_000, 1_000_000], &[1_000, 10_000]) {
            group_settings(&mut group, n);
            let net = network(f, n);
            let roles = match random_roles(
                &mut Rng::seed_from_u64(SEED),
                &net,
                2,
                3,
                2,
                RoleOverlap::Disjoint,
            ) {
                Ok(r) => r,
                Err(e) => panic!("roles for {}-{n}: {e}", f.tag()),
            };
            let scenario = match Scenario::new(net, roles) {
                Ok(s) => s,
                Err(e) => panic!("scenario {}-{n}: {e}", f.tag()),
            };
            let json = scenario.to_json_string_pretty();
            let edges = scenario.to_edge_list_string();
            group.bench_function(bench_id("json", Some(f), n), |b| {
                b.iter(|| Scenario::from_json_str(black_box(&json)).is_ok())
            });
            group.bench_function(bench_id("edges", Some(f), n), |b| {
                b.iter(|| Scenario::from_edge_list_str(black_box(&edges)).is_ok())
            });
        }
    }
    group.finish();
}

criterion_group!(name = benches; config = configure(Criterion::default()); targets = generate, laplacian, scenario_load);
criterion_main!(benches);
