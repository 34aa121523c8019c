//! Several modes blocked at once through the one pipeline (issue 14): the scenario's
//! `design.block`, the options' `block`, the report's `blocked_modes` and per-mode verification,
//! on the paper's network (undirected, real modes) and a seeded directed network (a complex
//! pair with a real mode), both backends; the engine rule and the refusals.

#![allow(clippy::unwrap_used)]

#[path = "rows_common.rs"]
mod rows_common;
#[path = "several_common.rs"]
mod several_common;
use obsblock::graph::{DesignSpec, Rng, Scenario};
use obsblock::pipeline::{
    self, Approach, BackendChoice, DesignOptions, Engine, ModeRequest, PipelineError, Status,
};
use obsblock_linalg::C64;
use rows_common::rel;
use several_common::{directed_with_pair_and_real, small_world};

fn options(backend: BackendChoice, block: Vec<ModeRequest>) -> DesignOptions {
    DesignOptions {
        approach: Approach::State,
        backend,
        block: Some(block),
        ..DesignOptions::default()
    }
}

/// Every blocked mode certified, the kept set the complement of the blocked modes among those
/// the engine holds, and exactly the blocked modes hidden; returns the number of blocked eigenvalues (conjugates counted).
fn check(report: &pipeline::DesignReport, modes: usize) -> usize {
    assert_eq!(report.blocked_modes.len(), modes);
    assert_eq!(report.blocked_modes[0], report.blocked_mode);
    let state = report.state_feedback.as_ref().unwrap();
    assert_eq!(state.status, Status::Ok, "{:?}", state.reason);
    let coupling = state.coupling_condition.unwrap();
    assert!((1.0..1e8).contains(&coupling), "{coupling}");
    let per_mode = &report.verification.state_feedback_per_mode;
    assert_eq!(per_mode.len(), modes);
    assert_eq!(
        report.verification.state_feedback.as_ref(),
        Some(&per_mode[0])
    );
    let hidden: usize = report
        .blocked_modes
        .iter()
        .map(|m| if m.lambda_p.1 == 0.0 { 1 } else { 2 })
        .sum();
    for (v, m) in per_mode.iter().zip(&report.blocked_modes) {
        assert!(v.passed, "mode {}", m.index);
        assert!(v.adversary_residual <= v.tolerance);
        assert!(v.pbh_blocked.unwrap() <= v.tolerance);
        assert_eq!(v.blocked_multiplicity, Some(1));
        // The dense engine keeps every other eigenpair, the sparse one those it computed.
        let held = report.engine.accurate_modes.unwrap_or(report.nodes);
        assert_eq!(v.kept.len(), held - hidden);
        // The PBH sweep over every other closed-loop mode runs up to 60 nodes.
        let Some(other) = v.pbh_other_modes_min.as_ref() else {
            assert!(report.nodes > 60);
            continue;
        };
        assert!(
            other.margin > 1e-8,
            "a mode not blocked is hidden: {other:?}"
        );
        // v_hat vanishes on the compromised nodes.
        let vhat = m.v_hat.as_ref().unwrap();
        for &k in &report.compromised {
            let pipeline::Complex(re, im) = vhat[k - 1];
            assert!(re.hypot(im) < 1e-10, "vhat at node {k}");
        }
    }
    assert_eq!(state.rank, Some(hidden));
    hidden
}

#[test]
fn the_paper_blocks_its_two_slowest_modes_from_the_scenario_or_the_options() {
    let paper = Scenario::builtin("paper").unwrap();
    let design = DesignSpec {
        mode: None,
        block: Some(vec![C64::new(0.1983, 0.0), C64::new(0.6616, 0.0)]),
        ..paper.design().clone()
    };
    let from_file = paper.clone().with_design(design).unwrap();
    for backend in [BackendChoice::Faer, BackendChoice::Nalgebra] {
        let by_file = pipeline::design(
            &from_file,
            &DesignOptions {
                approach: Approach::State,
                backend,
                ..DesignOptions::default()
            },
        )
        .unwrap();
        assert_eq!(check(&by_file, 2), 2);
        let by_index = pipeline::design(
            &paper,
            &options(backend, vec![ModeRequest::Index(2), ModeRequest::Index(3)]),
        )
        .unwrap();
        check(&by_index, 2);
        let a = by_file.state_feedback.unwrap().f2.unwrap();
        let b = by_index.state_feedback.unwrap().f2.unwrap();
        for (ra, rb) in a.iter().zip(&b) {
            for (x, y) in ra.iter().zip(rb) {
                assert!((x - y).abs() < 1e-10, "{x} vs {y}");
            }
        }
        // Output feedback cannot: at the cutset {6} every blocked vhat, seen at the sensors
        // {4, ..., 8}, is a multiple of e_4 - e_5 (rows 6 to 11 of vhat vanish, and row 6 of
        // (L - lambda) vhat = 0 gives vhat_4 = -vhat_5), so the two are dependent there.
        let all = pipeline::design(
            &paper,
            &DesignOptions {
                approach: Approach::All,
                full: true,
                ..options(backend, vec![ModeRequest::Index(2), ModeRequest::Index(3)])
            },
        )
        .unwrap();
        let output = all.output_feedback.unwrap();
        assert_eq!(output.status, Status::Infeasible);
        assert_eq!(
            output.kind.as_deref(),
            Some("blocked_eigenvectors_dependent_at_sensors")
        );
        for m in &all.blocked_modes {
            let v = m.v_hat.as_ref().unwrap();
            assert!((v[3].0 + v[4].0).abs() < 1e-12 && v[3].0.abs() > 1e-3);
            assert!(v[5..].iter().all(|z| z.0.abs() < 1e-12));
        }
        // The state feedback and the observer on it still block both.
        assert_eq!(all.state_feedback.unwrap().status, Status::Ok);
    }
}

#[test]
fn a_complex_pair_and_a_real_mode_of_a_directed_network() {
    let found = directed_with_pair_and_real(20, 24);
    for (scenario, [pair, real]) in &found {
        let block = vec![ModeRequest::Index(*pair), ModeRequest::Index(*real)];
        for backend in [BackendChoice::Faer, BackendChoice::Nalgebra] {
            match pipeline::design(scenario, &options(backend, block.clone())) {
                Ok(report) => assert_eq!(check(&report, 2), 3),
                Err(e) => panic!("{e}"),
            }
        }
    }
    assert!(
        found.len() >= 5,
        "only {} networks had a complex pair and a real mode",
        found.len()
    );
}

#[test]
fn several_modes_by_value_need_the_dense_engine_and_auto_keeps_small_networks_dense() {
    let paper = Scenario::builtin("paper").unwrap();
    let block = vec![ModeRequest::Index(2), ModeRequest::Index(3)];
    let report = pipeline::design(&paper, &options(BackendChoice::Faer, block)).unwrap();
    assert_eq!(report.engine.name, "dense");
    let by_value = vec![
        ModeRequest::Value(C64::new(0.1983, 0.0)),
        ModeRequest::Value(C64::new(0.6616, 0.0)),
    ];
    let sparse = DesignOptions {
        engine: Engine::Sparse,
        ..options(BackendChoice::Faer, by_value)
    };
    let err = pipeline::design(&paper, &sparse).unwrap_err();
    assert!(matches!(err, PipelineError::BadInput { .. }));
    assert!(err.to_string().contains("given by value"), "{err}");
}

/// Both engines, one request: every check of [`check`] on each, the same blocked modes and
/// blocking sets, `F2` within 1e-8 relative.
fn engines_agree(scenario: &Scenario, block: &[usize]) -> usize {
    let block: Vec<ModeRequest> = block.iter().map(|&k| ModeRequest::Index(k)).collect();
    let run = |engine| {
        let o = DesignOptions {
            engine,
            full: true,
            ..options(BackendChoice::Faer, block.clone())
        };
        pipeline::design(scenario, &o).unwrap_or_else(|e| panic!("{engine:?}: {e}"))
    };
    let (dense, sparse) = (run(Engine::Dense), run(Engine::Sparse));
    assert_eq!(sparse.engine.name, "sparse");
    let hidden = check(&dense, block.len());
    assert_eq!(check(&sparse, block.len()), hidden);
    for (d, s) in dense.blocked_modes.iter().zip(&sparse.blocked_modes) {
        assert_eq!(d.index, s.index);
        assert_eq!(d.blocking_set, s.blocking_set);
        assert!((d.lambda_p.0 - s.lambda_p.0).abs() < 1e-10 * (1.0 + d.lambda_p.0.abs()));
    }
    let (d, s) = (
        dense.state_feedback.unwrap(),
        sparse.state_feedback.unwrap(),
    );
    let e = rel(s.f2.as_ref().unwrap(), d.f2.as_ref().unwrap());
    assert!(e < 1e-8, "F2 differs by {e:e} relative");
    let (cd, cs) = (d.coupling_condition.unwrap(), s.coupling_condition.unwrap());
    assert!((cd - cs).abs() < 1e-6 * cd, "{cd} vs {cs}");
    hidden
}

#[test]
fn the_engines_agree_on_several_modes_undirected_and_directed() {
    let paper = Scenario::builtin("paper").unwrap();
    assert_eq!(engines_agree(&paper, &[2, 3]), 2);
    // The five slowest nonzero modes of a small-world network at two compromised nodes.
    for n in [60, 400] {
        assert_eq!(engines_agree(&small_world(n, &[]), &[2, 3, 4, 5, 6]), 5);
    }
    // A complex pair and a real mode of a directed network (the LU path).
    let found = directed_with_pair_and_real(10, 6);
    for (scenario, modes) in &found {
        assert_eq!(engines_agree(scenario, modes), 3);
    }
    assert!(
        found.len() >= 3,
        "only {} networks had both kinds of slow mode",
        found.len()
    );
}

#[test]
fn too_many_modes_for_the_blocking_set_and_an_empty_list_are_refused() {
    let paper = Scenario::builtin("paper").unwrap();
    // At the cutset {6} every vhat also vanishes on V_2 = {7, ..., 11}: at most 11 - 6 = 5.
    let six: Vec<ModeRequest> = (2..=7).map(ModeRequest::Index).collect();
    let err = pipeline::design(&paper, &options(BackendChoice::Faer, six)).unwrap_err();
    assert!(err.to_string().contains("cannot all be blocked"), "{err}");
    assert!(err.to_string().contains("at most n - 6 = 5"), "{err}");
    let err = pipeline::design(&paper, &options(BackendChoice::Faer, Vec::new())).unwrap_err();
    assert!(err.to_string().contains("no mode to block"), "{err}");
    let twice = vec![ModeRequest::Index(2), ModeRequest::Index(2)];
    let report = pipeline::design(&paper, &options(BackendChoice::Faer, twice));
    let err = report.unwrap_err();
    assert!(err.to_string().contains("listed twice"), "{err}");
}

#[test]
fn the_observer_loop_hides_a_combination_of_every_blocked_eigenvector() {
    use obsblock::pipeline::{Loop, SimulateOptions, Start, simulate};
    let paper = Scenario::builtin("paper-observer").unwrap();
    let run = |block: Vec<ModeRequest>| {
        let options = SimulateOptions {
            approach: Loop::Observer,
            design: DesignOptions {
                block: Some(block),
                ..DesignOptions::default()
            },
            t_end: Some(20.0),
            dt: Some(0.05),
            start: Start::Ramp,
            nodes: None,
        };
        simulate(&paper, &options).unwrap()
    };
    let both = run(vec![ModeRequest::Index(2), ModeRequest::Index(3)]);
    assert_eq!(both.report.blocked_modes.len(), 2);
    let check = &both.check;
    assert!(
        check.adversary_difference < 1e-9,
        "{:e}",
        check.adversary_difference
    );
    assert!(
        check.state_difference > 1e-3,
        "{:e}",
        check.state_difference
    );
    assert!(
        check.open_loop_difference > 1e-3,
        "{:e}",
        check.open_loop_difference
    );
}

#[test]
fn the_feasibility_map_agrees_with_the_designs_it_predicts() {
    use obsblock::graph::Blocking;
    use obsblock::pipeline::{CheckOptions, check_with};
    let paper = Scenario::builtin("paper").unwrap();
    for backend in [BackendChoice::Faer, BackendChoice::Nalgebra] {
        let options = CheckOptions {
            backend,
            ..CheckOptions::default()
        };
        let map = check_with(&paper, &options, "paper").unwrap().feasibility;
        assert_eq!(map.len(), 11);
        for row in &map {
            // Two actuators never block at the four compromised nodes (Theorem 1).
            assert!(row.gain_at_compromised.is_none());
            assert!(
                row.compromised_reason
                    .as_ref()
                    .unwrap()
                    .contains("q >= m + 1 = 5")
            );
            let design = pipeline::design(
                &paper,
                &DesignOptions {
                    approach: Approach::State,
                    backend,
                    mode: Some(ModeRequest::Index(row.index)),
                    blocking: Some(Blocking::Cutset),
                    ..DesignOptions::default()
                },
            );
            match (row.gain_at_cutset, design) {
                (Some(gain), Ok(report)) => {
                    let norm = report.state_feedback.unwrap().gain_norm.unwrap();
                    assert!(
                        (gain - norm).abs() <= 1e-9 * norm,
                        "mode {}: {gain} vs {norm}",
                        row.index
                    );
                }
                (None, Err(_)) => {}
                (gain, design) => panic!("mode {}: map {gain:?}, design {design:?}", row.index),
            }
        }
        let three = CheckOptions {
            modes: Some(3),
            ..options.clone()
        };
        assert_eq!(
            check_with(&paper, &three, "paper")
                .unwrap()
                .feasibility
                .len(),
            3
        );
    }
}

fn selection_options(count: usize, among: usize) -> DesignOptions {
    DesignOptions {
        approach: Approach::State,
        block_count: Some(count),
        block_among: Some(among),
        ..DesignOptions::default()
    }
}

/// The designed set is the ranked first, its gain is the design's, and (exact search) no other
/// pair of the candidates, designed one by one, costs less.
#[test]
fn the_least_gain_set_of_the_paper_beats_every_other_pair() {
    let paper = Scenario::builtin("paper").unwrap();
    let report = pipeline::design(&paper, &selection_options(2, 5)).unwrap();
    let sel = report.mode_selection.as_ref().unwrap();
    assert_eq!((sel.method.as_str(), sel.sets_evaluated), ("exact", 10));
    assert_eq!(sel.candidates, vec![2, 3, 4, 5, 6]);
    let best = &sel.ranked[0];
    let designed: Vec<usize> = report.blocked_modes.iter().map(|m| m.index).collect();
    assert_eq!(designed, best.modes);
    check(&report, 2);
    let norm = report.state_feedback.as_ref().unwrap().gain_norm.unwrap();
    assert!(
        (norm - best.gain).abs() <= 1e-10 * norm,
        "{norm} vs {}",
        best.gain
    );
    for w in sel.ranked.windows(2) {
        assert!(w[0].gain <= w[1].gain);
    }
    for a in 2..=6 {
        for b in a + 1..=6 {
            let o = options(
                BackendChoice::Faer,
                vec![ModeRequest::Index(a), ModeRequest::Index(b)],
            );
            let gain = pipeline::design(&paper, &o)
                .unwrap()
                .state_feedback
                .unwrap()
                .gain_norm;
            assert!(gain.unwrap() >= best.gain * (1.0 - 1e-12), "modes {a}, {b}");
        }
    }
}

#[test]
fn a_large_candidate_list_is_searched_greedily_and_bad_requests_are_refused() {
    let mut rng = Rng::seed_from_u64(8);
    let net = obsblock::graph::generate::watts_strogatz(&mut rng, 60, 6, 0.2).unwrap();
    let roles = obsblock::graph::Roles::new(&net, &[0, 20, 40], &[], &[10, 50]).unwrap();
    let ws = Scenario::new(net, roles).unwrap();
    // C(40, 4) = 91390 sets: above the exact limit.
    let report = pipeline::design(&ws, &selection_options(4, 40)).unwrap();
    let sel = report.mode_selection.as_ref().unwrap();
    assert_eq!(sel.method, "greedy");
    assert!(sel.sets_evaluated <= 4 * 40);
    check(&report, 4);
    let norm = report.state_feedback.as_ref().unwrap().gain_norm.unwrap();
    assert!((norm - sel.ranked[0].gain).abs() <= 1e-10 * norm);
    let paper = Scenario::builtin("paper").unwrap();
    let refused = |o: DesignOptions| pipeline::design(&paper, &o).unwrap_err().to_string();
    let with_mode = DesignOptions {
        mode: Some(ModeRequest::Index(2)),
        ..selection_options(2, 5)
    };
    assert!(refused(with_mode).contains("not both"));
    assert!(refused(selection_options(3, 2)).contains("count <= among"));
    let sparse = DesignOptions {
        engine: Engine::Sparse,
        ..selection_options(2, 5)
    };
    assert!(refused(sparse).contains("dense engine"));
}
