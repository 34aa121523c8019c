//! Blocking several modes at once (issue 14), on seeded random networks, undirected (real modes)
//! and directed (a complex pair with a real mode), on both backends: every blocked mode is an
//! eigenpair `(lambda_i, vhat_i)` of the closed loop, unobservable at the compromised nodes (PBH),
//! every eigenvalue of `L` is kept, every other eigenpair too; for real modes with `q = m + 1`
//! the gain equals the full formula `B F2 = V' Lambda V'^{-1} - L` with the blocked columns
//! replaced; for one mode it is the single-mode gain.

#![allow(clippy::unwrap_used)]

use nalgebra::DMatrix;
use obsblock_assign::{
    DesignError, ModeStep, Modes, NullSpaceParams, NullSpaceStep, Plant, Spectrum, StateFeedback,
    Verification, several_modes_feedback,
};
use obsblock_linalg::{Backend, C64, Faer, Nalgebra};

fn complex(m: &DMatrix<f64>) -> DMatrix<C64> {
    m.map(|x| C64::new(x, 0.0))
}

mod common;

/// Actuators `0..q`, compromised the last `m` nodes.
fn plant(seed: u64, n: usize, directed: bool, q: usize, m: usize) -> Plant {
    common::seeded_plant(seed, n, directed, (0..q).collect(), m)
}

struct Blocked {
    spectrum: Spectrum,
    steps: Vec<(usize, NullSpaceStep)>,
}

fn steps<B: Backend>(backend: &B, plant: &Plant, modes: &[usize]) -> Blocked {
    let spectrum = Spectrum::compute(backend, plant).unwrap();
    let steps = modes
        .iter()
        .map(|&p| {
            let step = NullSpaceStep::compute(
                backend,
                plant,
                &spectrum,
                p,
                plant.compromised(),
                &NullSpaceParams::default(),
            )
            .unwrap();
            (p, step)
        })
        .collect();
    Blocked { spectrum, steps }
}

fn mode_steps(b: &Blocked) -> Vec<ModeStep<'_>> {
    b.steps
        .iter()
        .map(|(index, step)| ModeStep {
            index: *index,
            vhat: &step.vhat,
            g: &step.g,
        })
        .collect()
}

/// Every check of the module docs; returns `F2`.
fn check_design<B: Backend>(backend: &B, plant: &Plant, modes: &[usize]) -> DMatrix<f64> {
    let blocked = steps(backend, plant, modes);
    let spectrum = &blocked.spectrum;
    let design = several_modes_feedback(backend, spectrum, &mode_steps(&blocked)).unwrap();
    let f2 = &design.gain.f2;
    let n = plant.node_count();
    let scale = plant.scale();
    let closed = complex(&(plant.laplacian() + plant.input_matrix() * f2));
    let tol = 1e-9 * scale.max(f2.norm());
    let mut hidden = Vec::new();
    for (p, step) in &blocked.steps {
        let mut pairs = vec![(step.lambda, step.vhat.clone())];
        if let Some(c) = spectrum.conjugate_of(*p) {
            hidden.push(c);
            pairs.push((spectrum.value(c), step.vhat.conjugate()));
        }
        hidden.push(*p);
        for (lambda, vhat) in pairs {
            let residual = (&closed * &vhat - &vhat * lambda).norm();
            assert!(
                residual < tol,
                "blocked pair lambda = {lambda}: residual {residual:e}"
            );
            let seen = complex(&plant.adversary_matrix()) * &vhat;
            assert!(seen.norm() < 1e-12, "C_A vhat = {:e}", seen.norm());
            // PBH: [lambda I - A_cl; C_A] loses rank at the blocked mode.
            let mut pbh = DMatrix::<C64>::zeros(n + plant.compromised().len(), n);
            for i in 0..n {
                for j in 0..n {
                    pbh[(i, j)] =
                        -closed[(i, j)] + if i == j { lambda } else { C64::new(0.0, 0.0) };
                }
            }
            for (r, &k) in plant.compromised().iter().enumerate() {
                pbh[(n + r, k)] = C64::new(1.0, 0.0);
            }
            let s = backend.singular_values(&pbh).unwrap();
            let margin = s[s.len() - 1] / s[0];
            assert!(margin < 1e-10, "PBH margin {margin:e} at lambda = {lambda}");
        }
    }
    assert_eq!(hidden.len(), design.blocked.len());
    // Every other eigenpair is kept.
    for j in (0..n).filter(|j| !hidden.contains(j)) {
        let v = spectrum.right_vector(j);
        let residual = (&closed * &v - &v * spectrum.value(j)).norm();
        assert!(residual < tol, "kept pair {j}: residual {residual:e}");
    }
    // Every eigenvalue is kept: the closed-loop spectrum is the open-loop one.
    let mut open: Vec<C64> = spectrum.values.clone();
    let mut shut: Vec<C64> = backend
        .eigen(
            &(plant.laplacian() + plant.input_matrix() * f2),
            Default::default(),
        )
        .unwrap()
        .values
        .iter()
        .copied()
        .collect();
    let key = |z: &C64| (z.re, z.im);
    open.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
    shut.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
    for (a, b) in open.iter().zip(&shut) {
        assert!((a - b).norm() < 1e-7 * scale.max(f2.norm()), "{a} vs {b}");
    }
    assert!(design.coupling_condition >= 1.0 && design.coupling_condition < 1e8);
    assert!(
        design.gain.imaginary_residual < 1e-10,
        "dropped imaginary part {:e}",
        design.gain.imaginary_residual
    );
    f2.clone()
}

/// `B F2 = V' Lambda V'^{-1} - L` with the columns of `modes` replaced by their `vhat`.
fn full_formula<B: Backend>(backend: &B, plant: &Plant, modes: &[usize]) -> DMatrix<f64> {
    let blocked = steps(backend, plant, modes);
    let spectrum = &blocked.spectrum;
    let mut v = spectrum.right.clone();
    for (p, step) in &blocked.steps {
        v.set_column(*p, &step.vhat);
    }
    let n = plant.node_count();
    let lambda = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(spectrum.values.clone()));
    let vinv = backend
        .lu_complex(&v)
        .unwrap()
        .solve(&DMatrix::identity(n, n))
        .unwrap();
    let bf2 = &v * lambda * vinv - complex(plant.laplacian());
    bf2.select_rows(plant.actuators().iter()).map(|z| z.re)
}

fn relative(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

fn undirected_agrees_with_the_full_formula<B: Backend>(backend: &B) {
    for seed in 0..6 {
        let n = 14 + seed as usize;
        // q = m + 1 = 3: null(N4) is one-dimensional, so each vhat is unique.
        let plant = plant(seed, n, false, 3, 2);
        let modes = [1, 2, 4];
        let f2 = check_design(backend, &plant, &modes);
        let full = full_formula(backend, &plant, &modes);
        let error = relative(&f2, &full);
        assert!(
            error < 1e-6,
            "seed {seed}: F2 differs from the full formula by {error:e}"
        );
    }
}

#[test]
fn three_real_modes_of_undirected_networks_nalgebra() {
    undirected_agrees_with_the_full_formula(&Nalgebra);
}

#[test]
fn three_real_modes_of_undirected_networks_faer() {
    undirected_agrees_with_the_full_formula(&Faer);
}

fn complex_pair_and_real_mode<B: Backend>(backend: &B) {
    let mut tried = 0;
    for seed in 0..40 {
        // q = m + 2 = 3 for the complex pair.
        let plant = plant(seed, 12, true, 3, 1);
        let spectrum = Spectrum::compute(backend, &plant).unwrap();
        let pair = (1..12).find(|&i| spectrum.values[i].im > 1e-6);
        let real = (1..12).find(|&i| spectrum.values[i].im == 0.0);
        let (Some(pair), Some(real)) = (pair, real) else {
            continue;
        };
        check_design(backend, &plant, &[pair, real]);
        tried += 1;
    }
    assert!(
        tried >= 5,
        "only {tried} networks had a complex pair and a real mode"
    );
}

#[test]
fn a_complex_pair_with_a_real_mode_of_directed_networks_nalgebra() {
    complex_pair_and_real_mode(&Nalgebra);
}

#[test]
fn a_complex_pair_with_a_real_mode_of_directed_networks_faer() {
    complex_pair_and_real_mode(&Faer);
}

#[test]
fn one_mode_is_the_single_mode_gain() {
    let plant = plant(3, 16, false, 3, 2);
    let blocked = steps(&Faer, &plant, &[2]);
    let several = several_modes_feedback(&Faer, &blocked.spectrum, &mode_steps(&blocked)).unwrap();
    let single = StateFeedback::low_rank(&blocked.spectrum, 2, &blocked.steps[0].1).unwrap();
    assert!(relative(&several.gain.f2, &single.f2) < 1e-12);
    assert_eq!(several.gain.rank(), 1);
}

#[test]
fn a_mode_listed_twice_or_none_is_refused() {
    let plant = plant(1, 14, false, 3, 2);
    let blocked = steps(&Faer, &plant, &[1, 1]);
    let err = several_modes_feedback(&Faer, &blocked.spectrum, &mode_steps(&blocked)).unwrap_err();
    assert!(matches!(err, DesignError::InvalidModes { .. }));
    assert!(err.to_string().contains("mode 2"), "{err}");
    let none = several_modes_feedback(&Faer, &blocked.spectrum, &[]).unwrap_err();
    assert!(none.to_string().contains("no mode to block"), "{none}");
}

/// The whole design of `BlockingDesign`: the first mode by the usual choice, the others by
/// `also_block`, one gain, one verification per mode against the certificate tolerance.
fn whole_design<B: Backend>(backend: &B, directed: bool) {
    use obsblock_assign::{BlockingDesign, DesignParams, ModeChoice};
    let (n, q, m) = (30, 4, 2);
    let plant = plant(if directed { 23 } else { 21 }, n, directed, q, m);
    let spectrum = Spectrum::compute(backend, &plant).unwrap();
    let modes = if directed {
        pair_and_real(&spectrum)
    } else {
        vec![1, 2, 4]
    };
    let params = DesignParams {
        mode: ModeChoice::Index(modes[0]),
        ..DesignParams::default()
    };
    let design = BlockingDesign::new(backend, plant, &params).unwrap();
    let also: Vec<_> = modes[1..]
        .iter()
        .map(|&p| design.also_block(backend, p, &params).unwrap())
        .collect();
    let several = design
        .state_feedback_several(backend, &also, &params)
        .unwrap();
    assert_eq!(several.verifications.len(), modes.len());
    let blocked = several.feedback.blocked.clone();
    for (v, &p) in several.verifications.iter().zip(&modes) {
        let lambda = design.spectrum.values[p];
        assert!(
            v.adversary_residual <= v.tolerance,
            "C_A vhat {:e} at {lambda}",
            v.adversary_residual
        );
        assert!(
            v.blocked_residual <= v.tolerance,
            "{:e}",
            v.blocked_residual
        );
        assert!(
            v.max_kept_residual <= v.tolerance,
            "{:e}",
            v.max_kept_residual
        );
        assert!(v.max_eigenvalue_error.unwrap() < 1e-8);
        assert!(v.pbh_blocked.unwrap() < 1e-10, "{:?}", v.pbh_blocked);
        assert_eq!(v.blocked_multiplicity, Some(1));
        // Every closed-loop mode that is not blocked stays visible: exactly the blocked
        // eigenvalues are hidden.
        let (margin, at) = v.pbh_other_modes.unwrap();
        assert!(margin > 1e-8, "mode {at} hidden too ({margin:e})");
        assert_eq!(v.kept.len(), n - blocked.len());
    }
    // The shared closed-loop spectrum changes nothing: mode by mode, the same verification.
    let kept: Vec<usize> = (0..n)
        .filter(|i| {
            !modes
                .iter()
                .any(|&p| *i == p || design.spectrum.conjugate_of(p) == Some(*i))
        })
        .collect();
    let kept_vectors = design.spectrum.right.select_columns(kept.iter());
    let gain = &several.feedback.gain.f2;
    let one_by_one = std::iter::once(&design.mode)
        .chain(&also)
        .zip(&several.verifications);
    let other = gain * 2.0;
    for (m, shared) in one_by_one {
        let v_p = design.spectrum.right_vector(m.index);
        let with_gain = |gain| obsblock_assign::ClosedLoop {
            gain,
            gain_norm: several.feedback.gain.gain_norm(),
            lambda_p: m.step.lambda,
            vhat: &m.step.vhat,
            v_p: &v_p,
            kept_values: kept.iter().map(|&i| design.spectrum.values[i]).collect(),
            kept_vectors: &kept_vectors,
            also_blocked: modes
                .iter()
                .filter(|&&p| p != m.index)
                .map(|&p| design.spectrum.values[p])
                .collect(),
        };
        let plant = &design.plant;
        let v = Verification::compute(backend, plant, &with_gain(gain), &params.verify).unwrap();
        assert_eq!(v.closed_loop_eigenvalues, shared.closed_loop_eigenvalues);
        assert_eq!(v.pbh_blocked, shared.pbh_blocked);
        assert_eq!(v.max_kept_residual, shared.max_kept_residual);
        // Loops of different gains are refused.
        let mixed = [with_gain(gain), with_gain(&other)];
        assert!(Verification::compute_each(backend, plant, &mixed, &params.verify).is_err());
    }
}

/// A complex mode (positive imaginary part) and a real nonzero simple mode of `spectrum`.
fn pair_and_real(spectrum: &Spectrum) -> Vec<usize> {
    let pair = (0..spectrum.len())
        .find(|&i| spectrum.values[i].im > 1e-6)
        .unwrap();
    let real = (1..spectrum.len())
        .find(|&i| spectrum.values[i].im == 0.0 && spectrum.gap(i) > 1e-6)
        .unwrap();
    vec![pair, real]
}

#[test]
fn the_whole_design_verifies_every_mode_nalgebra() {
    whole_design(&Nalgebra, false);
    whole_design(&Nalgebra, true);
}

#[test]
fn the_whole_design_verifies_every_mode_faer() {
    whole_design(&Faer, false);
    whole_design(&Faer, true);
}
