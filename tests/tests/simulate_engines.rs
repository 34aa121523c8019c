//! `obsblock simulate` on the sparse engine answers what the dense engine answers: on a seeded
//! Watts–Strogatz network both can run, the state- and output-feedback loops and the open loop
//! give the same adversary check (the closed-loop difference at rounding level on both, the
//! open-loop and operator differences to 1e-7 relative) and the same trace to the integrator's
//! tolerance; the automatic rule and the refusals say why in words.

// Fixtures outside #[test] functions unwrap too: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use nalgebra::DMatrix;
use obsblock::pipeline::{
    DesignOptions, Engine, Loop, SimulateOptions, Simulation, Start, simulate,
};
use obsblock_graph::generate::{RoleOverlap, erdos_renyi, random_roles, watts_strogatz};
use obsblock_graph::{Rng, Scenario};

/// 600 nodes, 3 actuators, 6 sensors (enough for Algorithm 1), 2 compromised nodes.
fn scenario(seed: u64) -> Scenario {
    let mut rng = Rng::seed_from_u64(seed);
    let network = watts_strogatz(&mut rng, 600, 6, 0.1).unwrap();
    let roles = random_roles(&mut rng, &network, 3, 6, 2, RoleOverlap::Disjoint).unwrap();
    Scenario::new(network, roles).unwrap()
}

fn run(s: &Scenario, approach: Loop, engine: Engine, nodes: Option<Vec<usize>>) -> Simulation {
    let options = SimulateOptions {
        approach,
        design: DesignOptions {
            engine,
            ..DesignOptions::default()
        },
        t_end: Some(8.0),
        dt: Some(0.05),
        nodes,
        ..SimulateOptions::default()
    };
    simulate(s, &options).unwrap_or_else(|e| panic!("{approach:?} on {engine:?}: {e}"))
}

fn relative(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

/// The two engines' answers to one question: the closed-loop difference at rounding level on
/// both (not for the open loop), the open-loop and operator differences to 1e-7 relative, the
/// same shift (to rounding), and the recorded states, inputs and outputs to the integration's
/// tolerance.
fn assert_agree(dense: &Simulation, sparse: &Simulation, approach: Loop, what: &str) {
    let (d, p) = (&dense.check, &sparse.check);
    if approach != Loop::Open {
        for (engine, c) in [("dense", d), ("sparse", p)] {
            let diff = c.adversary_difference;
            assert!(diff < 1e-10, "{what}: {engine} {diff:e}");
        }
    }
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-7 * b.abs().max(1e-300);
    assert!(
        close(p.open_loop_difference, d.open_loop_difference),
        "{what}: {} {}",
        p.open_loop_difference,
        d.open_loop_difference
    );
    assert!(
        close(p.operator_difference, d.operator_difference),
        "{what}"
    );
    // `||x(0)|| / ||vhat||`, each engine's own unit `vhat`: equal to rounding.
    assert!(
        (p.shift - d.shift).abs() <= 4.0 * f64::EPSILON * d.shift.abs(),
        "{what}: {} {}",
        p.shift,
        d.shift
    );
    let (dt, pt) = (&dense.trace, &sparse.trace);
    assert_eq!(pt.state_nodes, dt.state_nodes, "{what}");
    let mut traces = vec![
        (&pt.states, &dt.states),
        (&pt.adversary_outputs, &dt.adversary_outputs),
        (&pt.operator_outputs, &dt.operator_outputs),
    ];
    if approach != Loop::Open {
        traces.push((&pt.inputs, &dt.inputs));
    }
    for (a, b) in traces {
        assert!(relative(a, b) < 1e-6, "{what}: {:e}", relative(a, b));
    }
}

#[test]
fn both_engines_give_the_same_simulation() {
    let s = scenario(3);
    let nodes = vec![1, 250, 600];
    for approach in [Loop::State, Loop::Output, Loop::Open] {
        let dense = run(&s, approach, Engine::Dense, Some(nodes.clone()));
        let sparse = run(&s, approach, Engine::Sparse, Some(nodes.clone()));
        let what = format!("{approach:?}");
        assert_eq!(dense.approach, sparse.approach, "{what}");
        assert_eq!((dense.engine.name, sparse.engine.name), ("dense", "sparse"));
        assert_eq!(sparse.engine.propagation, "adaptive");
        assert!(sparse.eigenvalues.is_none() && dense.eigenvalues.is_some());
        assert_agree(&dense, &sparse, approach, &what);
        let p = &sparse.check;
        assert!(
            p.open_loop_difference > 1e-3,
            "{what}: the open loop shows the shift"
        );
        assert_eq!(dense.trace.state_nodes, vec![0, 249, 599]);
    }
}

#[test]
fn both_engines_agree_on_a_directed_network() {
    // The sparse design's LU path, a non-normal L: the step bound's Gershgorin disc still holds
    // (each row's centre L_ii is its radius), and state feedback keeps the spectrum of L.
    let mut rng = Rng::seed_from_u64(11);
    let network = erdos_renyi(&mut rng, 300, 1800, true, true).unwrap();
    let roles = random_roles(&mut rng, &network, 4, 0, 2, RoleOverlap::Disjoint).unwrap();
    let s = Scenario::new(network, roles).unwrap();
    let dense = run(&s, Loop::State, Engine::Dense, Some(vec![1, 300]));
    let sparse = run(&s, Loop::State, Engine::Sparse, Some(vec![1, 300]));
    assert_agree(&dense, &sparse, Loop::State, "directed");
}

#[test]
fn the_automatic_rule_and_the_refusals_say_why() {
    let s = scenario(5);
    let auto = run(&s, Loop::State, Engine::Auto, None);
    assert_eq!(auto.engine.name, "dense");
    assert!(
        auto.engine.chosen_because.contains("within the budget"),
        "{}",
        auto.engine.chosen_because
    );
    assert!(auto.trace.has_all_states());
    // The sparse engine keeps the roles' nodes and a spread of others by default.
    let sparse = run(&s, Loop::Auto, Engine::Sparse, None);
    assert_eq!(sparse.approach, "output");
    let roles = s.roles();
    for k in roles.compromised().iter().chain(roles.actuators()) {
        assert!(sparse.trace.state_nodes.contains(k));
    }
    assert!(sparse.trace.state_nodes.contains(&0) && sparse.trace.state_nodes.contains(&599));
    let e = sparse.engine;
    assert!(e.steps.unwrap() > 0 && e.products.unwrap() >= 12 * e.steps.unwrap());
    assert!(e.max_step.unwrap() > 0.0);
    let refuse = |approach: Loop, engine: Engine, nodes: Option<Vec<usize>>| {
        let options = SimulateOptions {
            approach,
            design: DesignOptions {
                engine,
                ..DesignOptions::default()
            },
            t_end: Some(1.0),
            nodes,
            ..SimulateOptions::default()
        };
        simulate(&s, &options).unwrap_err()
    };
    let e = refuse(Loop::Observer, Engine::Sparse, None);
    assert_eq!(e.kind(), "bad_input");
    assert!(e.to_string().contains("observer-based loops"), "{e}");
    for nodes in [vec![], vec![0], vec![601]] {
        let e = refuse(Loop::State, Engine::Sparse, Some(nodes));
        assert_eq!(e.kind(), "bad_input", "{e}");
    }
    // A start at rest: the first run stays at 0 (no tolerance to scale by), the second is the
    // shift alone; both engines run it.
    for engine in [Engine::Dense, Engine::Sparse] {
        let options = SimulateOptions {
            approach: Loop::State,
            design: DesignOptions {
                engine,
                ..DesignOptions::default()
            },
            t_end: Some(1.0),
            start: Start::Given(vec![0.0; 600]),
            ..SimulateOptions::default()
        };
        let at_rest = simulate(&s, &options).unwrap_or_else(|e| panic!("{engine:?}: {e}"));
        assert!(at_rest.check.open_loop_difference.is_finite());
        assert!(at_rest.trace.adversary_outputs.iter().all(|v| *v == 0.0));
    }
    // A horizon the adaptive integration would take too long for is refused before starting.
    let options = SimulateOptions {
        approach: Loop::State,
        design: DesignOptions {
            engine: Engine::Sparse,
            dense_flop_limit: 1e8,
            ..DesignOptions::default()
        },
        t_end: Some(1e4),
        dt: Some(10.0),
        ..SimulateOptions::default()
    };
    let e = simulate(&s, &options).unwrap_err();
    assert_eq!(e.kind(), "too_costly", "{e}");
    assert!(e.to_string().contains("adaptive integration"), "{e}");
}

#[test]
fn long_runs_report_their_progress_to_a_listener() {
    use std::cell::RefCell;
    use std::rc::Rc;
    let s = scenario(7);
    let seen = Rc::new(RefCell::new(Vec::<String>::new()));
    let sink = Rc::clone(&seen);
    obsblock_graph::progress::listen(
        move |m: &str| sink.borrow_mut().push(m.to_string()),
        || run(&s, Loop::State, Engine::Sparse, None),
    );
    let seen = seen.borrow();
    for want in [
        "Lanczos:",
        "slowest modes computed",
        "closed loop: the adversary check's two runs",
        "open loop: the adversary check's two runs",
        "integrating: t = ",
    ] {
        assert!(
            seen.iter().any(|m| m.contains(want)),
            "{want} not in {seen:#?}"
        );
    }
    // Nobody listens outside: the same run reports nothing and prints nothing.
    assert!(!obsblock_graph::progress::is_listening());
}
