//! The `h` rules when `dim null(N4) > 1` (issue 14), on seeded networks with more actuators
//! than the blocking set needs, undirected (real modes) and directed (complex pairs), both
//! backends: each rule's `vhat` blocks the mode; the least-gain `h` has a gain no random
//! admissible direction beats (exactly the minimum for a real mode); the closest `h` is the
//! admissible `vhat` nearest `v_p`; with one direction both rules coincide.

#![allow(clippy::unwrap_used)]

use nalgebra::DVector;
use obsblock_assign::{
    DirectionProblem, DirectionRule, Modes, NullSpaceParams, NullSpaceStep, Plant, Spectrum,
    factors_norm, low_rank_factors, normalized_direction,
};
use obsblock_graph::Rng;
use obsblock_linalg::{Backend, C64, Faer, Nalgebra};

mod common;

/// Actuators spread over the network, the last `m` nodes compromised.
fn plant(seed: u64, n: usize, directed: bool, q: usize, m: usize) -> Plant {
    let actuators = (0..q).map(|j| j * (n - m) / q).collect();
    common::seeded_plant(seed, n, directed, actuators, m)
}

fn step<B: Backend>(
    b: &B,
    plant: &Plant,
    s: &Spectrum,
    p: usize,
    rule: DirectionRule,
) -> NullSpaceStep {
    let params = NullSpaceParams {
        direction: rule,
        ..NullSpaceParams::default()
    };
    NullSpaceStep::compute(b, plant, s, p, plant.compromised(), &params).unwrap()
}

/// `||F2||_F` of the one-mode gain for `h` (any scale) in `null(N4)`.
fn gain(step: &NullSpaceStep, s: &Spectrum, p: usize, h: &DVector<C64>) -> f64 {
    let (h, vhat) = normalized_direction(&step.n1, h);
    let g = &step.n2 * &h;
    let (l, r) = low_rank_factors(&s.left_vector(p), &vhat, &g, s.values[p], s.is_real(p)).unwrap();
    factors_norm(&l, &r)
}

fn rules_on<B: Backend>(backend: &B, directed: bool, beaten: &mut usize) -> usize {
    let mut checked = 0;
    for seed in 0..6 {
        let plant = plant(seed, 30, directed, 5, 2);
        let spectrum = Spectrum::compute(backend, &plant).unwrap();
        for p in 1..6 {
            let closest = step(backend, &plant, &spectrum, p, DirectionRule::ClosestToMode);
            let least = step(backend, &plant, &spectrum, p, DirectionRule::LeastGain);
            assert_eq!(closest.freedom(), 3);
            for s in [&closest, &least] {
                assert!(s.residual < 1e-12 && s.blocking_residual < 1e-12);
            }
            let gains = least.rule_gains.unwrap();
            assert_eq!(closest.rule_gains, Some(gains));
            assert!(gains.least_gain <= gains.closest_to_mode * (1.0 + 1e-12));
            let own = gain(&least, &spectrum, p, &least.h);
            assert!((own - gains.least_gain).abs() <= 1e-10 * own);
            // No admissible direction does better: for a real mode (real h, real gain) the
            // minimum is exact; for a pair it is a local minimum: count what beats it.
            let k = &least.blocking_basis;
            let mut rng = Rng::seed_from_u64(100 + seed);
            for _ in 0..300 {
                let y = DVector::from_fn(k.ncols(), |_, _| {
                    C64::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5)
                });
                let mut h = k * y;
                if spectrum.is_real(p) {
                    h = h.map(|z| C64::new(z.re, 0.0));
                }
                let other = gain(&least, &spectrum, p, &h);
                if spectrum.is_real(p) {
                    assert!(
                        other >= gains.least_gain * (1.0 - 1e-9),
                        "{other} < {gains:?}"
                    );
                } else if other < gains.least_gain {
                    *beaten += 1;
                }
            }
            // The closest rule's vhat is nearest v_p among admissible directions (up to phase).
            let v = spectrum.right_vector(p);
            let dist = |vhat: &DVector<C64>| {
                let c = vhat.dotc(&v);
                (v.clone() - vhat * (c / vhat.norm_squared())).norm()
            };
            assert!(dist(&closest.vhat) <= dist(&least.vhat) + 1e-12);
            checked += 1;
        }
    }
    checked
}

#[test]
fn least_gain_is_the_minimum_and_closest_the_nearest_undirected() {
    let mut beaten = 0;
    assert_eq!(rules_on(&Faer, false, &mut beaten), 30);
    assert_eq!(rules_on(&Nalgebra, false, &mut beaten), 30);
    assert_eq!(beaten, 0);
}

#[test]
fn least_gain_never_loses_to_closest_on_directed_networks() {
    let mut beaten = 0;
    assert_eq!(rules_on(&Faer, true, &mut beaten), 30);
    // Complex pairs: a local minimum, and no random direction of 300 per mode beats it.
    assert_eq!(beaten, 0);
}

#[test]
fn with_one_direction_the_rules_coincide_and_report_no_gains() {
    let plant = plant(3, 20, false, 3, 2);
    let spectrum = Spectrum::compute(&Faer, &plant).unwrap();
    let a = step(&Faer, &plant, &spectrum, 1, DirectionRule::ClosestToMode);
    let b = step(&Faer, &plant, &spectrum, 1, DirectionRule::LeastGain);
    assert_eq!(a.freedom(), 1);
    assert!(a.rule_gains.is_none() && b.rule_gains.is_none());
    assert!((&a.vhat - &b.vhat).norm() < 1e-14);
    let problem = DirectionProblem {
        n1: &a.n1,
        n2: &a.n2,
        blocking_basis: &a.blocking_basis,
        lambda: a.lambda,
        v_p: &spectrum.right_vector(1),
        w_p: &spectrum.left_vector(1),
        real: true,
    };
    let d = problem.choose(DirectionRule::LeastGain).unwrap();
    assert_eq!(d.gains, None);
}

/// The least-leak direction (issue 15) leaks no more than either rule's, blocks the mode, and
/// its reported leak is the leak of its own gain; random admissible directions do not beat it
/// by more than the search's resolution. Undirected (real modes) and directed (pairs).
#[test]
fn the_least_leak_direction_leaks_least() {
    use obsblock_assign::{Leak, least_leak_direction};
    let mut rng = Rng::seed_from_u64(11);
    let mut ratios = Vec::new();
    for directed in [false, true] {
        for seed in 0..3 {
            let network = common::seeded_network(seed, 30, directed);
            let plant = plant(seed, 30, directed, 5, 2);
            let spectrum = Spectrum::compute(&Faer, &plant).unwrap();
            let p = if directed {
                (1..10).find(|&i| !spectrum.is_real(i)).unwrap()
            } else {
                1
            };
            let closest = step(&Faer, &plant, &spectrum, p, DirectionRule::ClosestToMode);
            let found =
                least_leak_direction(&Faer, &network, &plant, &spectrum, p, &closest).unwrap();
            assert!(found.least_leak <= found.closest_to_mode.min(found.least_gain));
            let s = &found.step;
            assert!(s.residual < 1e-12 && s.blocking_residual < 1e-12);
            let real = spectrum.is_real(p);
            let w = spectrum.left_vector(p);
            let leak_of = |vhat: &DVector<C64>, g: &DVector<C64>| {
                let (l, r) = low_rank_factors(&w, vhat, g, s.lambda, real).unwrap();
                let f2 = &l * &r;
                Leak::compute(&Faer, &network, &plant, &f2, (s.lambda, vhat), 0)
                    .unwrap()
                    .worst_case_leak
            };
            let own = leak_of(&s.vhat, &s.g);
            assert!(
                (own - found.least_leak).abs() <= 1e-9 * own,
                "{own} vs {}",
                found.least_leak
            );
            for _ in 0..20 {
                let y = DVector::from_fn(closest.freedom(), |_, _| {
                    C64::new(
                        rng.uniform(-1.0, 1.0),
                        if real { 0.0 } else { rng.uniform(-1.0, 1.0) },
                    )
                });
                let h = &closest.blocking_basis * y;
                let h = if real {
                    h.map(|z| C64::new(z.re, 0.0))
                } else {
                    h
                };
                let other = closest.with_direction(&plant, &h);
                if other.blocking_residual < 1e-10 {
                    let l = leak_of(&other.vhat, &other.g);
                    assert!(
                        l >= found.least_leak * (1.0 - 1e-2),
                        "random {l} < {}",
                        found.least_leak
                    );
                }
            }
            ratios.push(found.least_leak / found.closest_to_mode.min(found.least_gain));
        }
    }
    eprintln!("least leak / best rule: {ratios:.3?}");
}
