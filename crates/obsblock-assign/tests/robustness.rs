//! The leak Jacobian (issue 15) against central finite differences of full eigendecompositions
//! of perturbed closed loops, on seeded undirected and directed networks (real modes and a
//! complex pair), both backends; and the first-order bound: random sign patterns of relative
//! weight error `eps` never leak more than `eps * worst_case_leak`, and the pattern aligned with
//! the worst row reaches it.

#![allow(clippy::unwrap_used)]

use nalgebra::DMatrix;
use obsblock_assign::{
    BlockingDesign, DesignParams, Leak, ModeChoice, Modes, Plant, perturbed_eigenvector,
};
use obsblock_graph::{Network, Rng};
use obsblock_linalg::{Backend, C64, Faer, Nalgebra};

mod common;

/// A state-feedback design blocking mode `p` of a seeded network (actuators `0..q`, the last
/// `m` nodes compromised): the network, plant, gain and blocked pair.
struct Designed {
    network: Network,
    plant: Plant,
    gain: DMatrix<f64>,
    lambda: C64,
    vhat: nalgebra::DVector<C64>,
}

fn designed<B: Backend>(
    backend: &B,
    seed: u64,
    directed: bool,
    pick: &dyn Fn(&BlockingDesign) -> usize,
) -> Designed {
    let (n, q, m) = (16, 4, 2);
    let network = common::seeded_network(seed, n, directed);
    let plant = common::seeded_plant(seed, n, directed, (0..q).collect(), m);
    let probe = BlockingDesign::new(backend, plant.clone(), &DesignParams::default()).unwrap();
    let params = DesignParams {
        mode: ModeChoice::Index(pick(&probe)),
        ..DesignParams::default()
    };
    let design = BlockingDesign::new(backend, plant.clone(), &params).unwrap();
    let sf = design.state_feedback(backend, &params).unwrap();
    Designed {
        network,
        plant,
        gain: sf.gain.f2,
        lambda: design.mode.lambda,
        vhat: design.mode.step.vhat,
    }
}

/// The leak Jacobian of a design, ten critical edges.
fn leak_of<B: Backend>(backend: &B, d: &Designed) -> Leak {
    Leak::compute(
        backend,
        &d.network,
        &d.plant,
        &d.gain,
        (d.lambda, &d.vhat),
        10,
    )
    .unwrap()
}

fn weights(d: &Designed) -> Vec<f64> {
    d.network.weights()
}

/// Every column of `J` matches the central difference of `C_A v'` in its weight, relative to
/// the largest column.
fn matches_finite_differences<B: Backend>(backend: &B, d: &Designed) {
    let leak = leak_of(backend, d);
    assert!(leak.solve_residual < 1e-14, "{:e}", leak.solve_residual);
    let w = weights(d);
    let biggest = (0..w.len())
        .map(|e| leak.jacobian.column(e).norm())
        .fold(0.0, f64::max);
    assert!(biggest > 0.0);
    for e in 0..w.len() {
        let step = 1e-6 * w[e];
        let at = |sign: f64| {
            let mut moved = w.clone();
            moved[e] += sign * step;
            seen(backend, d, &moved)
        };
        let fd = (at(1.0) - at(-1.0)) / C64::new(2.0 * step, 0.0);
        let err = (&fd - leak.jacobian.column(e)).norm();
        assert!(
            err <= 1e-4 * biggest,
            "edge {e}: {err:e} against {biggest:e}"
        );
    }
}

/// Real modes (undirected), a real mode of a directed network, a complex pair.
fn each_kind<B: Backend>(backend: &B) {
    let slowest = |d: &BlockingDesign| d.mode.index;
    let pair = |d: &BlockingDesign| {
        (1..d.spectrum.len())
            .find(|&i| !d.spectrum.is_real(i))
            .unwrap_or(d.mode.index)
    };
    for seed in 1..=3 {
        matches_finite_differences(backend, &designed(backend, seed, false, &slowest));
        matches_finite_differences(backend, &designed(backend, seed, true, &slowest));
        let d = designed(backend, seed, true, &pair);
        assert!(d.lambda.im != 0.0, "seed {seed}: no complex pair");
        matches_finite_differences(backend, &d);
    }
}

#[test]
fn the_leak_jacobian_matches_finite_differences_faer() {
    each_kind(&Faer);
}

#[test]
fn the_leak_jacobian_matches_finite_differences_nalgebra() {
    each_kind(&Nalgebra);
}

/// `max_s |(C_A v')_s|` for weights `w_e (1 + eps sigma_e)`.
fn leak_for(d: &Designed, eps: f64, signs: &[f64]) -> f64 {
    let moved: Vec<f64> = weights(d)
        .iter()
        .zip(signs)
        .map(|(w, s)| w * (1.0 + eps * s))
        .collect();
    seen(&Faer, d, &moved)
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// `C_A v'` of the design's closed loop on the network with `weights`.
fn seen<B: Backend>(backend: &B, d: &Designed, weights: &[f64]) -> nalgebra::DVector<C64> {
    let blocked = (d.lambda, &d.vhat);
    perturbed_eigenvector(backend, &d.network, &d.plant, &d.gain, blocked, weights)
        .unwrap()
        .select_rows(d.plant.compromised().iter())
}

#[test]
fn the_first_order_bound_holds_and_is_reached() {
    let eps = 1e-6;
    let mut rng = Rng::seed_from_u64(11);
    for (seed, directed) in [(1, false), (2, false), (1, true)] {
        let d = designed(&Faer, seed, directed, &|d: &BlockingDesign| d.mode.index);
        assert_eq!(d.lambda.im, 0.0);
        let leak = leak_of(&Faer, &d);
        let bound = eps * leak.worst_case_leak;
        for _ in 0..50 {
            let signs: Vec<f64> = (0..d.network.edge_count())
                .map(|_| if rng.chance(0.5) { 1.0 } else { -1.0 })
                .collect();
            let observed = leak_for(&d, eps, &signs);
            assert!(
                observed <= bound * (1.0 + 1e-3),
                "seed {seed}: {observed:e} > {bound:e}"
            );
        }
        // A real mode of a real closed loop: J is real up to one phase, and the signs of the
        // worst row reach the bound.
        let row = leak.jacobian.row(leak.worst_row);
        let phase = row
            .iter()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap();
        let phase = phase / phase.norm();
        let aligned: Vec<f64> = row.iter().map(|z| (z / phase).re.signum()).collect();
        let reached = leak_for(&d, eps, &aligned);
        assert!(
            reached >= bound * 0.99,
            "seed {seed}: {reached:e} < {bound:e}"
        );
        // How far first order is off for larger errors, on the same aligned pattern (printed
        // for the record: `cargo test ... -- --nocapture`).
        for big in [1e-4, 1e-2, 5e-2, 1e-1] {
            let ratio = leak_for(&d, big, &aligned) / (big * leak.worst_case_leak);
            eprintln!(
                "seed {seed} directed {directed}: eps {big:e}: observed / first order {ratio:.4}"
            );
        }
    }
}

#[test]
fn mismatched_inputs_are_refused_in_words() {
    let d = designed(&Faer, 1, false, &|d: &BlockingDesign| d.mode.index);
    let wrong = d.gain.rows(0, 2).into_owned();
    let err =
        Leak::compute(&Faer, &d.network, &d.plant, &wrong, (d.lambda, &d.vhat), 10).unwrap_err();
    assert!(err.to_string().contains("actuators x nodes"), "{err}");
    let err = perturbed_eigenvector(
        &Faer,
        &d.network,
        &d.plant,
        &d.gain,
        (d.lambda, &d.vhat),
        &[1.0],
    )
    .unwrap_err();
    assert!(err.to_string().contains("perturbed weights"), "{err}");
    let other = common::seeded_network(9, d.plant.node_count(), false);
    let err = Leak::compute(&Faer, &other, &d.plant, &d.gain, (d.lambda, &d.vhat), 10).unwrap_err();
    assert!(err.to_string().contains("not the plant's"), "{err}");
    let mut bad = weights(&d);
    bad[0] = -1.0;
    let err = perturbed_eigenvector(
        &Faer,
        &d.network,
        &d.plant,
        &d.gain,
        (d.lambda, &d.vhat),
        &bad,
    )
    .unwrap_err();
    assert!(err.to_string().contains("weight"), "{err}");
}

#[test]
fn the_monte_carlo_leak_stays_under_the_bound_for_small_errors_and_is_reproducible() {
    use obsblock_assign::{MonteCarloParams, monte_carlo_leak};
    let d = designed(&Faer, 2, false, &|d: &BlockingDesign| d.mode.index);
    let leak = leak_of(&Faer, &d);
    let run = |relative_error: f64| {
        let params = MonteCarloParams {
            relative_error,
            samples: 40,
            seed: 3,
        };
        let blocked = (d.lambda, &d.vhat);
        let (network, plant, worst) = (&d.network, &d.plant, leak.worst_case_leak);
        monte_carlo_leak(
            &Faer,
            network,
            plant,
            &d.gain,
            blocked,
            worst,
            &params,
            &|_| {},
        )
    };
    let small = run(1e-6).unwrap();
    assert_eq!(small.observed.len(), 40);
    assert!(small.max() <= small.first_order_bound * (1.0 + 1e-3));
    assert!(small.median() > 0.0 && small.median() <= small.max());
    assert_eq!(small.observed, run(1e-6).unwrap().observed);
    let worst = &small.worst_weights;
    assert_eq!(worst.len(), d.network.edge_count());
    assert!(
        weights(&d)
            .iter()
            .zip(worst)
            .all(|(w, x)| (x / w - 1.0).abs() <= 1e-6)
    );
    let refused = run(1.5);
    assert!(refused.unwrap_err().to_string().contains("(0, 1)"));
}
