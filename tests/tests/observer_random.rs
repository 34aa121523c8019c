//! Pole placement on 120 seeded random systems (n up to 30, one to five inputs, real poles and
//! complex pairs) on both backends: every result is within the tolerance derived from its own
//! reported conditioning, misses are flagged, and every failure is a typed error.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a failed unwrap is a failed test

#[path = "observer_common.rs"]
mod common;

use common::{TestRng, max_nearest_error};
use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, Faer, Nalgebra};
use obsblock_observer::{PlaceError, PlaceParams, PlaceWarning, place};

struct Case {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    poles: Vec<C64>,
}

fn case(seed: u64) -> Case {
    let mut rng = TestRng::new(seed);
    // Single input only for small n: with one input the eigenvectors are determined and their
    // conditioning grows exponentially with n.
    let m = rng.int(1, 5);
    let n = if m == 1 {
        rng.int(2, 8)
    } else {
        // Up to six states per input (n up to 30 with five inputs): the conditioning of
        // placement grows exponentially in n / m, and far beyond that random poles are hopeless.
        rng.int(m.max(2), 6 * m)
    };
    let scale = 1.0 / (n as f64).sqrt();
    let a = DMatrix::from_fn(n, n, |_, _| rng.normal() * scale);
    let b = DMatrix::from_fn(n, m, |_, _| rng.normal());
    let mut poles = Vec::with_capacity(n);
    while poles.len() < n {
        let re = -0.2 - 4.8 * rng.uniform();
        if n - poles.len() >= 2 && rng.uniform() < 0.4 {
            let im = 0.1 + 2.9 * rng.uniform();
            poles.push(C64::new(re, im));
            poles.push(C64::new(re, -im));
        } else {
            poles.push(C64::new(re, 0.0));
        }
    }
    Case { a, b, poles }
}

fn random_systems<B: Backend>(backend: B) {
    let params = PlaceParams::default();
    let (mut accurate, mut multi_input, mut multi_accurate, mut typed_failures) = (0, 0, 0, 0);
    let mut worst_ratio: f64 = 0.0;
    for seed in 0..120 {
        let c = case(seed);
        let n = c.a.nrows();
        match place(&backend, &c.a, &c.b, &c.poles, &params) {
            Ok(p) => {
                assert_eq!(p.gain.shape(), (c.b.ncols(), n));
                assert!(
                    p.gain.iter().all(|x| x.is_finite()),
                    "seed {seed}: non-finite gain"
                );
                let indep = max_nearest_error(&backend, &(&c.a - &c.b * &p.gain), &c.poles);
                // The tolerance derived from the reported conditioning bounds both the reported
                // and the independently recomputed error.
                let tol = p.predicted_error.max(1e-13);
                assert!(
                    p.max_rel_error <= tol,
                    "seed {seed} (n {n}, m {}): {:e} > {tol:e}",
                    c.b.ncols(),
                    p.max_rel_error
                );
                assert!(indep <= tol, "seed {seed}: independent {indep:e} > {tol:e}");
                worst_ratio = worst_ratio.max(p.max_rel_error / tol);
                // A miss is never silent.
                if p.max_rel_error > params.accuracy {
                    assert!(
                        p.warnings
                            .iter()
                            .any(|w| matches!(w, PlaceWarning::PolesMissed { .. }))
                    );
                }
                let good = p.max_rel_error < 1e-8;
                accurate += usize::from(good);
                if c.b.ncols() > 1 {
                    multi_input += 1;
                    multi_accurate += usize::from(good);
                }
            }
            Err(e @ PlaceError::Uncontrollable { .. }) => {
                typed_failures += 1;
                assert!(e.to_string().contains("cannot be moved"), "{e}");
            }
            Err(e @ PlaceError::IllConditioned { .. }) => {
                typed_failures += 1;
                assert!(e.to_string().contains("partial placement"), "{e}");
            }
            Err(e) => panic!(
                "seed {seed} (n {n}, m {}): unexpected error {e}",
                c.b.ncols()
            ),
        }
    }
    println!(
        "{}: {accurate}/120 within 1e-8 ({multi_accurate}/{multi_input} multi-input), {typed_failures} typed failures, \
         worst error / tolerance {worst_ratio:.2e}",
        B::NAME
    );
    assert!(
        multi_accurate * 100 >= multi_input * 85,
        "{multi_accurate}/{multi_input}"
    );
}

#[test]
fn random_systems_nalgebra() {
    random_systems(Nalgebra);
}

#[test]
fn random_systems_faer() {
    random_systems(Faer);
}
