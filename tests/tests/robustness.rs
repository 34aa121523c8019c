//! `--robustness` through the one pipeline (issue 15): each designed gain's `robustness`
//! section is the library's leak Jacobian of that gain (`obsblock_assign::Leak`), the same on
//! both backends, for state and output feedback, one mode or several, real or complex; the
//! sparse engine reports the same section (Krylov and LU paths); without the option the
//! section is null.

#![allow(clippy::unwrap_used)]

#[path = "several_common.rs"]
mod several_common;
use obsblock::graph::Scenario;
use obsblock::pipeline::{
    self, Approach, BackendChoice, DesignOptions, DesignReport, Engine, LeakJacobian, ModeRequest,
    RobustnessReport, Status,
};
use obsblock_assign::{Leak, Plant};
use obsblock_linalg::{C64, Faer};
use several_common::directed_with_pair_and_real;

fn robust(approach: Approach, backend: BackendChoice) -> DesignOptions {
    DesignOptions {
        approach,
        backend,
        robustness: true,
        ..DesignOptions::default()
    }
}

/// The section recomputed from the report's own gain with the library: worst case, worst node,
/// critical edges and (when given) the Jacobian.
fn agrees_with_the_library(
    scenario: &Scenario,
    report: &DesignReport,
    rb: &RobustnessReport,
    gain: &nalgebra::DMatrix<f64>,
) {
    let roles = scenario.roles();
    let ids = |v: &[usize]| v.iter().map(|k| k - 1).collect::<Vec<_>>();
    let plant = Plant::new(
        scenario.network().laplacian(),
        ids(&report.actuators),
        ids(&report.sensors),
        ids(&report.compromised),
    )
    .unwrap();
    assert_eq!(roles.compromised().len(), report.compromised.len());
    let modes = std::iter::once(rb).chain(&rb.also);
    for (m, blocked) in modes.zip(&report.blocked_modes) {
        assert_eq!(m.mode, blocked.index);
        let vhat = nalgebra::DVector::from_iterator(
            report.nodes,
            blocked
                .v_hat
                .as_ref()
                .unwrap()
                .iter()
                .map(|&z| C64::from(z)),
        );
        let lambda = C64::from(blocked.lambda_p);
        let leak =
            Leak::compute(&Faer, scenario.network(), &plant, gain, (lambda, &vhat), 10).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-8 * b.abs().max(1e-12);
        assert!(
            close(m.worst_case_leak, leak.worst_case_leak),
            "{} vs {}",
            m.worst_case_leak,
            leak.worst_case_leak
        );
        assert_eq!(m.worst_node, report.compromised[leak.worst_row]);
        assert_eq!(m.critical_edges.len(), leak.critical_edges.len().min(10));
        for (c, l) in m.critical_edges.iter().zip(&leak.critical_edges) {
            assert!(close(c.sensitivity, l.sensitivity));
        }
        // Row sums of the reported Jacobian give the worst case.
        let sums: Vec<f64> = match m.leak_jacobian.as_ref().unwrap() {
            LeakJacobian::Real(rows) => rows
                .iter()
                .map(|r| r.iter().map(|x| x.abs()).sum())
                .collect(),
            LeakJacobian::Complex(rows) => {
                assert!(lambda.im != 0.0);
                rows.iter()
                    .map(|r| r.iter().map(|z| z.0.hypot(z.1)).sum())
                    .collect()
            }
        };
        let weights = scenario.network().weights();
        if weights.iter().all(|&w| w == 1.0) {
            let worst = sums.iter().copied().fold(0.0, f64::max);
            assert!(
                close(worst, m.worst_case_leak),
                "{worst} vs {}",
                m.worst_case_leak
            );
        }
    }
}

fn matrix(rows: &[Vec<f64>]) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

#[test]
fn the_paper_state_and_output_feedback_report_their_leak_on_both_backends() {
    let paper = Scenario::builtin("paper").unwrap();
    let mut worst = Vec::new();
    for backend in [BackendChoice::Faer, BackendChoice::Nalgebra] {
        let report = pipeline::design(&paper, &robust(Approach::All, backend)).unwrap();
        let state = report.state_feedback.as_ref().unwrap();
        let rb = state.robustness.as_ref().unwrap();
        agrees_with_the_library(&paper, &report, rb, &matrix(state.f2.as_ref().unwrap()));
        let output = report.output_feedback.as_ref().unwrap();
        assert_eq!(output.status, Status::Ok);
        let orb = output.robustness.as_ref().unwrap();
        let f1 = matrix(output.f1.as_ref().unwrap());
        let sensors: Vec<usize> = report.sensors.iter().map(|k| k - 1).collect();
        let c_o = nalgebra::DMatrix::from_fn(sensors.len(), report.nodes, |r, c| {
            f64::from(u8::from(sensors[r] == c))
        });
        agrees_with_the_library(&paper, &report, orb, &(f1 * c_o));
        // Edges among the nodes where vhat vanishes (the cutset {6} and V_2) do not leak.
        let edges = orb.edges.as_ref().unwrap();
        let LeakJacobian::Real(rows) = rb.leak_jacobian.as_ref().unwrap() else {
            panic!("a real mode")
        };
        for (e, &[i, k]) in edges.iter().enumerate() {
            if i >= 6 && k >= 6 {
                assert!(rows.iter().all(|r| r[e].abs() < 1e-12), "edge {i}-{k}");
            }
        }
        worst.push(rb.worst_case_leak);
    }
    assert!((worst[0] - worst[1]).abs() <= 1e-10 * worst[0]);
}

#[test]
fn several_modes_and_a_complex_pair_of_a_directed_network() {
    let paper = Scenario::builtin("paper").unwrap();
    let several = DesignOptions {
        block: Some(vec![ModeRequest::Index(2), ModeRequest::Index(3)]),
        ..robust(Approach::State, BackendChoice::Faer)
    };
    let report = pipeline::design(&paper, &several).unwrap();
    let state = report.state_feedback.as_ref().unwrap();
    let rb = state.robustness.as_ref().unwrap();
    assert_eq!(rb.also.len(), 1);
    agrees_with_the_library(&paper, &report, rb, &matrix(state.f2.as_ref().unwrap()));
    let found = directed_with_pair_and_real(10, 6);
    assert!(!found.is_empty());
    for (scenario, [pair, _]) in &found {
        let options = DesignOptions {
            mode: Some(ModeRequest::Index(*pair)),
            ..robust(Approach::State, BackendChoice::Faer)
        };
        let report = pipeline::design(scenario, &options).unwrap();
        let state = report.state_feedback.as_ref().unwrap();
        let rb = state.robustness.as_ref().unwrap();
        assert!(matches!(rb.leak_jacobian, Some(LeakJacobian::Complex(_))));
        agrees_with_the_library(scenario, &report, rb, &matrix(state.f2.as_ref().unwrap()));
    }
}

/// The entries of a reported Jacobian as complex numbers, row by row.
fn entries(j: &LeakJacobian) -> Vec<Vec<C64>> {
    match j {
        LeakJacobian::Real(rows) => rows
            .iter()
            .map(|r| r.iter().map(|&x| C64::new(x, 0.0)).collect())
            .collect(),
        LeakJacobian::Complex(rows) => rows
            .iter()
            .map(|r| r.iter().map(|&z| C64::from(z)).collect())
            .collect(),
    }
}

/// The sparse engine's section equals the dense engine's: worst case, worst node, the critical
/// edges and every Jacobian entry (relative to the largest), for every blocked mode.
fn engines_agree(dense: &RobustnessReport, sparse: &RobustnessReport) {
    assert_eq!(dense.also.len(), sparse.also.len());
    for (d, s) in std::iter::once(dense)
        .chain(&dense.also)
        .zip(std::iter::once(sparse).chain(&sparse.also))
    {
        assert_eq!(d.mode, s.mode);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-8 * a.abs().max(b.abs());
        assert!(
            close(d.worst_case_leak, s.worst_case_leak),
            "mode {}: {} vs {}",
            d.mode,
            d.worst_case_leak,
            s.worst_case_leak
        );
        assert_eq!(d.worst_node, s.worst_node);
        assert!(s.solve_residual < 1e-12, "{:e}", s.solve_residual);
        let (jd, js) = (
            entries(d.leak_jacobian.as_ref().unwrap()),
            entries(s.leak_jacobian.as_ref().unwrap()),
        );
        let biggest = jd.iter().flatten().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(biggest > 0.0);
        for (rd, rs) in jd.iter().zip(&js) {
            for (a, b) in rd.iter().zip(rs) {
                assert!(
                    (a - b).norm() <= 1e-8 * biggest,
                    "mode {}: {a} vs {b}",
                    d.mode
                );
            }
        }
        for (a, b) in d.critical_edges.iter().zip(&s.critical_edges) {
            assert!(close(a.sensitivity, b.sensitivity));
        }
    }
}

/// Both engines' reports of `scenario` with `--robustness`.
fn on_both_engines(scenario: &Scenario, options: &DesignOptions) -> [DesignReport; 2] {
    [Engine::Dense, Engine::Sparse].map(|engine| {
        let options = DesignOptions {
            engine,
            ..options.clone()
        };
        pipeline::design(scenario, &options).unwrap()
    })
}

#[test]
fn the_sparse_engine_reports_the_dense_engines_leak() {
    use several_common::small_world;
    // Krylov path (deflated conjugate gradients): one mode and three, state and output feedback.
    let scenario = small_world(60, &[5, 14, 25, 33, 41, 52]);
    for block in [vec![2], vec![2, 3, 4]] {
        let options = DesignOptions {
            block: Some(block.into_iter().map(ModeRequest::Index).collect()),
            ..robust(Approach::All, BackendChoice::Faer)
        };
        let [dense, sparse] = on_both_engines(&scenario, &options);
        assert_eq!(sparse.engine.name, "sparse");
        let state = |r: &DesignReport| r.state_feedback.as_ref().unwrap().robustness.clone();
        let output = |r: &DesignReport| r.output_feedback.as_ref().unwrap().robustness.clone();
        engines_agree(&state(&dense).unwrap(), &state(&sparse).unwrap());
        engines_agree(&output(&dense).unwrap(), &output(&sparse).unwrap());
    }
    // LU path: a complex pair and a real mode of directed networks, several modes at once.
    let found = directed_with_pair_and_real(10, 6);
    assert!(!found.is_empty());
    for (scenario, [pair, real]) in &found {
        for block in [vec![*pair], vec![*pair, *real]] {
            let options = DesignOptions {
                block: Some(block.into_iter().map(ModeRequest::Index).collect()),
                ..robust(Approach::State, BackendChoice::Nalgebra)
            };
            let [dense, sparse] = on_both_engines(scenario, &options);
            let rb = |r: &DesignReport| r.state_feedback.as_ref().unwrap().robustness.clone();
            engines_agree(&rb(&dense).unwrap(), &rb(&sparse).unwrap());
        }
    }
}

#[test]
fn the_section_is_null_unless_asked() {
    let paper = Scenario::builtin("paper").unwrap();
    let plain = DesignOptions {
        robustness: false,
        ..robust(Approach::All, BackendChoice::Faer)
    };
    for engine in [Engine::Dense, Engine::Sparse] {
        let report = pipeline::design(
            &paper,
            &DesignOptions {
                engine,
                ..plain.clone()
            },
        )
        .unwrap();
        assert!(report.state_feedback.unwrap().robustness.is_none());
        assert!(report.output_feedback.unwrap().robustness.is_none());
    }
}

#[test]
fn the_monte_carlo_holds_the_designed_gain_and_respects_the_budget() {
    use obsblock::pipeline::{RobustnessOptions, robustness};
    use obsblock_assign::MonteCarloParams;
    let paper = Scenario::builtin("paper").unwrap();
    for approach in [Approach::State, Approach::Output] {
        let options = RobustnessOptions {
            design: DesignOptions {
                approach,
                ..DesignOptions::default()
            },
            monte_carlo: MonteCarloParams {
                relative_error: 1e-6,
                samples: 30,
                seed: 4,
            },
        };
        let done = std::sync::atomic::AtomicUsize::new(0);
        let run = robustness(&paper, &options, &|_| {
            done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })
        .unwrap();
        assert_eq!(done.into_inner(), 30);
        let mc = &run.monte_carlo;
        assert_eq!(mc.approach, approach);
        assert!(
            mc.max <= mc.first_order_bound * (1.0 + 1e-3),
            "{approach:?}"
        );
        assert!(mc.median > 0.0);
        let view = mc.worst_sample_view.as_ref().unwrap();
        assert_eq!(view.times.len(), view.closed_loop.len());
        assert!(view.peak > 0.0 && view.peak < 1e-3 * view.open_loop_peak);
        assert!(view.energy > 0.0 && view.energy < 1e-3 * view.open_loop_energy);
    }
    // The simulated leak is first order in the error: the same draws 100 times larger leak
    // 100 times more (to 1%), on the same worst sample.
    let views: Vec<_> = [1e-6, 1e-4]
        .map(|relative_error| {
            let options = RobustnessOptions {
                monte_carlo: MonteCarloParams {
                    relative_error,
                    samples: 30,
                    seed: 4,
                },
                ..RobustnessOptions::default()
            };
            robustness(&paper, &options, &|_| {}).unwrap().monte_carlo
        })
        .into_iter()
        .collect();
    assert_eq!(views[0].worst_sample, views[1].worst_sample);
    let peak = |k: usize| views[k].worst_sample_view.as_ref().unwrap().peak;
    let ratio = peak(1) / peak(0);
    assert!((ratio / 100.0 - 1.0).abs() < 1e-2, "{ratio}");
    let all = RobustnessOptions {
        design: DesignOptions::default(),
        ..RobustnessOptions::default()
    };
    let err = robustness(&paper, &all, &|_| {}).unwrap_err().to_string();
    assert!(err.contains("state or output"), "{err}");
    let costly = RobustnessOptions {
        monte_carlo: MonteCarloParams {
            samples: 1_000_000_000,
            ..MonteCarloParams::default()
        },
        ..RobustnessOptions::default()
    };
    let err = robustness(&paper, &costly, &|_| {}).unwrap_err();
    assert!(
        matches!(err, pipeline::PipelineError::TooCostly { .. }),
        "{err}"
    );
}

#[test]
fn the_least_leak_direction_leaks_least_and_says_what_each_rule_leaks() {
    use obsblock::pipeline::DirectionChoice;
    let mut rng = obsblock::graph::Rng::seed_from_u64(9);
    let net = obsblock::graph::generate::watts_strogatz(&mut rng, 40, 6, 0.1).unwrap();
    let roles = obsblock::graph::Roles::new(&net, &[0, 8, 16, 24, 32], &[], &[5, 30]).unwrap();
    let scenario = Scenario::new(net, roles).unwrap();
    let options = |direction| DesignOptions {
        direction,
        mode: Some(ModeRequest::Index(2)),
        ..robust(Approach::State, BackendChoice::Faer)
    };
    let report = pipeline::design(&scenario, &options(DirectionChoice::LeastLeak)).unwrap();
    let mode = &report.blocked_mode;
    assert_eq!(mode.direction, "least_leak");
    assert_eq!(mode.freedom, 3);
    let leaks = mode.leak_by_direction.unwrap();
    let state = report.state_feedback.as_ref().unwrap();
    let rb = state.robustness.as_ref().unwrap();
    // The reported section is the chosen gain's own leak, no worse than either rule's.
    assert!((rb.worst_case_leak - leaks.least_leak).abs() <= 1e-9 * leaks.least_leak);
    assert!(leaks.least_leak <= leaks.closest_to_v_p.min(leaks.least_gain));
    assert!((state.gain_norm.unwrap() - leaks.gain).abs() <= 1e-9 * leaks.gain);
    assert!(mode.blocking_residual < 1e-12);
    // Each rule's leak is what that rule's own design reports.
    for (direction, leak) in [
        (DirectionChoice::Closest, leaks.closest_to_v_p),
        (DirectionChoice::LeastGain, leaks.least_gain),
    ] {
        let other = pipeline::design(&scenario, &options(direction)).unwrap();
        let own = other
            .state_feedback
            .unwrap()
            .robustness
            .unwrap()
            .worst_case_leak;
        assert!((own - leak).abs() <= 1e-9 * leak, "{own} vs {leak}");
        assert!(other.blocked_mode.leak_by_direction.is_none());
    }
    // What it cannot do, in words.
    let sparse = DesignOptions {
        engine: Engine::Sparse,
        ..options(DirectionChoice::LeastLeak)
    };
    let err = pipeline::design(&scenario, &sparse)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("least-leak") && err.contains("dense engine"),
        "{err}"
    );
    let several = DesignOptions {
        mode: None,
        block: Some(vec![ModeRequest::Index(2), ModeRequest::Index(3)]),
        ..options(DirectionChoice::LeastLeak)
    };
    let err = pipeline::design(&scenario, &several)
        .unwrap_err()
        .to_string();
    assert!(err.contains("one blocked mode"), "{err}");
    let paper = Scenario::builtin("paper").unwrap();
    let err = pipeline::design(&paper, &options(DirectionChoice::LeastLeak))
        .unwrap_err()
        .to_string();
    assert!(err.contains("no choice of h"), "{err}");
}
