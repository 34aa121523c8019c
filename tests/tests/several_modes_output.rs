//! Output feedback blocking several modes at once (issue 14): `Lambda_D` holds every blocked
//! eigenvalue, `V_h` every `vhat_i`, and one `F1` makes each `vhat_i` a closed-loop
//! eigenvector unseen at the compromised nodes. Checked independently of the engines' own
//! verification (the residual of `L + B F1 C_O` recomputed here from the report), on both
//! backends and both engines, undirected and directed; and the refusals.

#![allow(clippy::unwrap_used)]

#[path = "rows_common.rs"]
mod rows_common;
#[path = "several_common.rs"]
mod several_common;
use obsblock::graph::Scenario;
use obsblock::pipeline::{
    self, Approach, BackendChoice, DesignOptions, DesignReport, Engine, ModeRequest, Status,
};
use rows_common::rel;
use several_common::{directed_with_pair_and_real, small_world};

fn output_options(engine: Engine, backend: BackendChoice, block: &[usize]) -> DesignOptions {
    DesignOptions {
        approach: Approach::Output,
        engine,
        backend,
        block: Some(block.iter().map(|&k| ModeRequest::Index(k)).collect()),
        full: true,
        ..DesignOptions::default()
    }
}

/// `||(L + B F1 C_O) v - lambda v|| / (||L||_1 ||v||)`, from the scenario's Laplacian and the
/// report's `F1`, actuators and sensors.
fn closed_loop_residual(
    scenario: &Scenario,
    report: &DesignReport,
    lambda: (f64, f64),
    v: &[pipeline::Complex],
) -> f64 {
    let l = scenario.network().laplacian();
    let n = l.nrows();
    let f1 = report
        .output_feedback
        .as_ref()
        .unwrap()
        .f1
        .as_ref()
        .unwrap();
    let (lr, li) = lambda;
    let mut res = vec![(0.0, 0.0); n];
    for (k, r) in res.iter_mut().enumerate() {
        let (re, im) = (0..n).fold((0.0, 0.0), |(a, b), i| {
            (a + l[(k, i)] * v[i].0, b + l[(k, i)] * v[i].1)
        });
        *r = (
            re - (lr * v[k].0 - li * v[k].1),
            im - (lr * v[k].1 + li * v[k].0),
        );
    }
    for (j, &a) in report.actuators.iter().enumerate() {
        for (c, &s) in report.sensors.iter().enumerate() {
            res[a - 1].0 += f1[j][c] * v[s - 1].0;
            res[a - 1].1 += f1[j][c] * v[s - 1].1;
        }
    }
    let norm = |x: &[(f64, f64)]| x.iter().map(|z| z.0 * z.0 + z.1 * z.1).sum::<f64>().sqrt();
    let vv: Vec<(f64, f64)> = v.iter().map(|z| (z.0, z.1)).collect();
    norm(&res) / (l.abs().row_sum().max() * norm(&vv))
}

/// Every blocked mode certified and independently checked; `Lambda_D` holds every blocked
/// eigenvalue (conjugates too); returns the number of blocked eigenvalues.
fn check(scenario: &Scenario, report: &DesignReport, modes: usize) -> usize {
    let output = report.output_feedback.as_ref().unwrap();
    assert_eq!(output.status, Status::Ok, "{:?}", output.reason);
    let per_mode = &report.verification.output_feedback_per_mode;
    assert_eq!(per_mode.len(), modes);
    assert_eq!(
        report.verification.output_feedback.as_ref(),
        Some(&per_mode[0])
    );
    let lambda_d = output.lambda_d.as_ref().unwrap();
    assert_eq!(lambda_d.len(), report.sensors.len());
    let close = |a: &pipeline::Complex, b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1) < 1e-9;
    let mut hidden = 0;
    for (v, m) in per_mode.iter().zip(&report.blocked_modes) {
        assert!(v.passed, "mode {}", m.index);
        assert!(v.adversary_residual <= v.tolerance);
        let pipeline::Complex(re, im) = m.lambda_p;
        for z in [(re, im), (re, -im)] {
            assert!(
                lambda_d.iter().any(|d| close(d, z)),
                "{z:?} not in Lambda_D"
            );
        }
        hidden += if im == 0.0 { 1 } else { 2 };
        let vhat = m.v_hat.as_ref().unwrap();
        let r = closed_loop_residual(scenario, report, (re, im), vhat);
        assert!(r < 1e-10, "mode {}: residual {r:e}", m.index);
        for &k in &report.compromised {
            assert!(
                vhat[k - 1].0.hypot(vhat[k - 1].1) < 1e-10,
                "vhat at node {k}"
            );
        }
        if let Some(pbh) = v.pbh_blocked {
            assert!(pbh <= v.tolerance);
        }
        if let Some(other) = v.pbh_other_modes_min.as_ref() {
            assert!(
                other.margin > 1e-8,
                "a mode not blocked is hidden: {other:?}"
            );
        }
    }
    hidden
}

/// Dense on both backends and sparse: every check of [`check`], the same `Lambda_D` and `F1`
/// within 1e-8 relative.
fn engines_agree(scenario: &Scenario, block: &[usize], sensors: Option<Vec<usize>>) -> usize {
    let run = |engine, backend| {
        let options = DesignOptions {
            sensors: sensors.clone(),
            ..output_options(engine, backend, block)
        };
        let report = pipeline::design(scenario, &options);
        report.unwrap_or_else(|e| panic!("{engine:?} {backend:?}: {e}"))
    };
    let dense = run(Engine::Dense, BackendChoice::Faer);
    let hidden = check(scenario, &dense, block.len());
    for other in [
        run(Engine::Dense, BackendChoice::Nalgebra),
        run(Engine::Sparse, BackendChoice::Faer),
    ] {
        assert_eq!(check(scenario, &other, block.len()), hidden);
        let (d, o) = (
            dense.output_feedback.as_ref().unwrap(),
            other.output_feedback.as_ref().unwrap(),
        );
        assert_eq!(
            d.lambda_d.as_ref().unwrap().len(),
            o.lambda_d.as_ref().unwrap().len()
        );
        let e = rel(o.f1.as_ref().unwrap(), d.f1.as_ref().unwrap());
        assert!(
            e < 1e-8,
            "{}: F1 differs by {e:e} relative",
            other.engine.name
        );
    }
    hidden
}

#[test]
fn one_output_feedback_blocks_several_modes_of_small_world_networks() {
    assert_eq!(
        engines_agree(&small_world(60, &[5, 7, 14, 18, 25, 57]), &[2, 3, 4], None),
        3
    );
    let sensors: Vec<usize> = (0..8).map(|k| 25 * k + 11).collect();
    assert_eq!(
        engines_agree(&small_world(200, &sensors), &[2, 3, 4, 5, 6], None),
        5
    );
}

#[test]
fn one_output_feedback_blocks_a_complex_pair_and_a_real_mode() {
    let found = directed_with_pair_and_real(10, 6);
    let mut designed = 0;
    for (scenario, modes) in &found {
        let sensors = Some(vec![6, 9, 12, 15, 18]);
        let with_sensors = DesignOptions {
            sensors: sensors.clone(),
            ..output_options(Engine::Dense, BackendChoice::Faer, modes)
        };
        let report = pipeline::design(scenario, &with_sensors).unwrap();
        if report.output_feedback.as_ref().unwrap().status == Status::Ok {
            assert_eq!(engines_agree(scenario, modes, sensors), 3);
            designed += 1;
        }
    }
    // 8 of the 8 draws with both kinds of mode today.
    assert!(designed >= 5, "only {designed} of {} designed", found.len());
}

#[test]
fn too_few_sensors_for_every_blocked_eigenvalue_is_infeasible_in_words() {
    // Three blocked modes, two sensors: Lambda_D cannot hold them all.
    let ws = small_world(60, &[5, 7]);
    for engine in [Engine::Dense, Engine::Sparse] {
        let options = output_options(engine, BackendChoice::Faer, &[2, 3, 4]);
        let output = match pipeline::design(&ws, &options) {
            Ok(report) => report.output_feedback.unwrap(),
            Err(pipeline::PipelineError::NothingDesigned { report, .. }) => {
                report.output_feedback.unwrap()
            }
            Err(e) => panic!("{e}"),
        };
        assert_eq!(output.status, Status::Infeasible);
        assert_eq!(output.kind.as_deref(), Some("too_few_sensors"));
        let reason = output.reason.unwrap();
        assert!(reason.contains("at least 3 sensors, 2 given"), "{reason}");
    }
}
