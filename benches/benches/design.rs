//! Criterion benchmarks of the whole observability-blocking design (obsblock-assign) on seeded
//! Watts–Strogatz networks (mean degree 6, rewiring 0.1, 3 actuators, 5 sensors, 2 compromised,
//! lambda_p = lambda_2), at n = 100, 500, 1000, 2000 on both backends:
//!
//! * `design_state_feedback`: spectrum, null-space step (bordered LU), low-rank F2 and its residual
//!   certificates (kept eigen-residuals, `C_A vhat`, PBH residual); no `O(n^3)` extras;
//! * `design_state_feedback_full`: the same with the full formula `B F2 = V' Lambda V'^{-1} - L`
//!   (what a dense textbook implementation does);
//! * `design_output_feedback`: spectrum, null-space step and Algorithm 1 with automatic Lambda_D;
//! * `design_reference_symmetric_eigen`: one symmetric eigendecomposition of the same Laplacian,
//!   the yardstick of the target (state feedback within 2x of it).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use obsblock_assign::{
    BlockingDesign, DesignParams, Extra, GainFormula, ModeChoice, Plant, VerifyParams,
};
use obsblock_benches::{
    Backend as BenchBackend, Family, backends, bench_id, configure, group_settings, sizes,
};
use obsblock_graph::Rng;
use obsblock_graph::generate::{RoleOverlap, random_roles, watts_strogatz};
use obsblock_linalg::{Backend, Faer, Nalgebra};

const FULL: [usize; 4] = [100, 500, 1000, 2000];
const QUICK: [usize; 2] = [50, 100];

fn plant(n: usize) -> Plant {
    let mut rng = Rng::seed_from_u64(0xDE51_6000 ^ n as u64);
    let net = watts_strogatz(&mut rng, n, 6, 0.1).expect("valid Watts-Strogatz parameters");
    let roles = random_roles(&mut rng, &net, 3, 5, 2, RoleOverlap::Disjoint).expect("roles fit");
    Plant::new(
        net.laplacian(),
        roles.actuators().to_vec(),
        roles.sensors().to_vec(),
        roles.compromised().to_vec(),
    )
    .expect("valid plant")
}

fn params(formula: GainFormula) -> DesignParams {
    DesignParams {
        mode: ModeChoice::Index(1),
        formula,
        verify: VerifyParams {
            closed_loop_spectrum: Extra::Never,
            pbh_blocked: Extra::Never,
            pbh_all_modes: Extra::Never,
            ..Default::default()
        },
        ..Default::default()
    }
}

fn state_feedback<B: Backend>(b: B, plant: &Plant, params: &DesignParams) {
    let design = BlockingDesign::new(&b, plant.clone(), params).expect("design");
    black_box(design.state_feedback(&b, params).expect("state feedback"));
}

fn output_feedback<B: Backend>(b: B, plant: &Plant, params: &DesignParams) {
    let design = BlockingDesign::new(&b, plant.clone(), params).expect("design");
    black_box(design.output_feedback(&b, params).expect("output feedback"));
}

fn reference<B: Backend>(b: B, plant: &Plant, _: &DesignParams) {
    black_box(
        b.symmetric_eigen(plant.laplacian(), true)
            .expect("symmetric eigen"),
    );
}

fn dispatch(
    f: fn(Nalgebra, &Plant, &DesignParams),
    g: fn(Faer, &Plant, &DesignParams),
) -> impl Fn(&Plant, &DesignParams, BenchBackend) {
    move |p, q, b| match b {
        BenchBackend::Nalgebra => f(Nalgebra, p, q),
        BenchBackend::Faer => g(Faer, p, q),
    }
}

fn benches_all(c: &mut Criterion) {
    let sf = dispatch(state_feedback::<Nalgebra>, state_feedback::<Faer>);
    let of = dispatch(output_feedback::<Nalgebra>, output_feedback::<Faer>);
    let re = dispatch(reference::<Nalgebra>, reference::<Faer>);
    bench_with(
        c,
        "design_reference_symmetric_eigen",
        GainFormula::LowRank,
        &re,
    );
    bench_with(c, "design_state_feedback", GainFormula::LowRank, &sf);
    bench_with(c, "design_state_feedback_full", GainFormula::Full, &sf);
    bench_with(c, "design_output_feedback", GainFormula::LowRank, &of);
}

fn bench_with(
    c: &mut Criterion,
    operation: &str,
    formula: GainFormula,
    job: &dyn Fn(&Plant, &DesignParams, BenchBackend),
) {
    let mut group = c.benchmark_group(operation);
    let params = params(formula);
    for n in sizes(&FULL, &QUICK) {
        group_settings(&mut group, n);
        let plant = plant(n);
        for backend in backends().iter() {
            group.bench_function(
                bench_id(backend, Some(Family::WattsStrogatz), n),
                |bencher| bencher.iter(|| job(&plant, &params, backend)),
            );
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = configure(Criterion::default());
    targets = benches_all
}
criterion_main!(benches);
