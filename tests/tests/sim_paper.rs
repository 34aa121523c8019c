//! Simulation of the paper's Section IV example: every approach propagated exactly agrees with an
//! independent evaluation, the estimation errors decay (Figures 2 and 3), the adversary cannot
//! tell apart two states that differ along the blocked eigenvector, on both backends.

// Fixtures outside #[test] functions unwrap too: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use nalgebra::{DMatrix, DVector};
use obsblock_assign::{BlockingDesign, DesignParams, ModeChoice, OutputFeedbackOutcome, Plant};
use obsblock_linalg::{Backend, C64, Faer, Nalgebra};
use obsblock_sim::{
    AdaptiveOptions, ClosedLoop, Controller, Gain, InitialState, LocalObserver, Network, TimeGrid,
    adversary_check, expm, figures, simulate_adaptive, simulate_exact,
};

const ACTUATORS: [usize; 2] = [0, 1];
const COMPROMISED: [usize; 4] = [6, 8, 9, 10];

fn laplacian() -> DMatrix<f64> {
    obsblock_graph::Scenario::builtin("paper")
        .expect("the paper scenario is built in")
        .network()
        .laplacian()
}

/// The distributed observers of Section IV: `C_O1 = [e1 e4]^T`, `C_O2 = [e2 e3]^T`.
fn local_observers<B: Backend>(b: &B, f2: &DMatrix<f64>, poles: &[C64]) -> Vec<LocalObserver> {
    let local = [vec![0, 3], vec![1, 2]];
    let dist = obsblock_observer::distributed_observers(
        b,
        &laplacian(),
        &ACTUATORS,
        f2,
        Some(&local),
        Some(poles),
        &Default::default(),
    )
    .unwrap();
    dist.observers
        .iter()
        .map(|o| LocalObserver {
            c_o: o.c_o.clone(),
            k: o.design.k.clone(),
        })
        .collect()
}

fn poles() -> Vec<C64> {
    (1..=11).map(|k| C64::new(-(k as f64), 0.0)).collect()
}

/// Every closed loop of Section IV, designed by the assign and observer crates.
struct Loops {
    output: ClosedLoop<DMatrix<f64>>,
    observer: ClosedLoop<DMatrix<f64>>,
    distributed: ClosedLoop<DMatrix<f64>>,
    vhat: DVector<f64>,
    lambda_p: f64,
}

fn loops<B: Backend>(b: &B) -> Loops {
    let l = laplacian();
    let mut params = DesignParams {
        mode: ModeChoice::Nearest(C64::new(0.1983, 0.0)),
        ..Default::default()
    };
    // Output feedback, sensors {4, 5, 6, 7, 8}, with the paper's Lambda_D (the automatic choice,
    // best conditioned C_O V_h, gives a loop with an unstable mode near +0.08).
    params.output_feedback.lambda_d = Some(
        [0.0, 0.1983, 0.6616, 0.8536, 1.2169]
            .map(|x| C64::new(x, 0.0))
            .to_vec(),
    );
    let plant = Plant::new(
        l.clone(),
        ACTUATORS.to_vec(),
        vec![3, 4, 5, 6, 7],
        COMPROMISED.to_vec(),
    )
    .unwrap();
    let design = BlockingDesign::new(b, plant, &params).unwrap();
    let f1 = match design.output_feedback(b, &params).unwrap() {
        OutputFeedbackOutcome::Designed(of, _) => of.f1.clone(),
        OutputFeedbackOutcome::Infeasible(why) => panic!("output feedback infeasible: {why:?}"),
    };
    let net = Network::with_nodes(l.clone(), &ACTUATORS, &[3, 4, 5, 6, 7], &COMPROMISED).unwrap();
    let output = ClosedLoop::new(net, Controller::OutputFeedback { f1 }).unwrap();
    // Observer-based, sensors {6, 7, 8}.
    let sensors = [5, 6, 7];
    let plant = Plant::new(
        l.clone(),
        ACTUATORS.to_vec(),
        sensors.to_vec(),
        COMPROMISED.to_vec(),
    )
    .unwrap();
    let design = BlockingDesign::new(b, plant, &params).unwrap();
    let sf = design.state_feedback(b, &params).unwrap().gain;
    let f2 = Gain::LowRank {
        g: sf.left.clone(),
        w: sf.right.transpose(),
    };
    let net = Network::with_nodes(l.clone(), &ACTUATORS, &sensors, &COMPROMISED).unwrap();
    let obs =
        obsblock_observer::observer_gain(b, &l, net.c_o(), Some(&poles()), &Default::default())
            .unwrap();
    let observer = ClosedLoop::new(
        net,
        Controller::ObserverBased {
            f2: f2.clone(),
            k: obs.k,
        },
    )
    .unwrap();
    // Distributed, poles -1..-11 at both nodes.
    let observers = local_observers(b, &sf.f2, &poles());
    let net = Network::with_nodes(l.clone(), &ACTUATORS, &[0, 1, 2, 3], &COMPROMISED).unwrap();
    let distributed = ClosedLoop::new(net, Controller::Distributed { f2, observers }).unwrap();
    let vhat = design.mode.step.vhat.map(|z| z.re);
    Loops {
        output,
        observer,
        distributed,
        vhat,
        lambda_p: design.mode.lambda.re,
    }
}

fn x0() -> InitialState {
    InitialState::new(DVector::from_fn(11, |i, _| (i + 1) as f64))
}

/// Largest relative difference between each sample of the trace and `exp(A t_k) z(0)`,
/// computed afresh for every sample (its own scaling and squaring, no step accumulation).
fn worst_against_direct_expm<B: Backend>(
    b: &B,
    cl: &ClosedLoop<DMatrix<f64>>,
    grid: &TimeGrid,
) -> f64 {
    let trace = simulate_exact(b, cl, &x0(), grid).unwrap();
    let a = cl.dense_matrix();
    let z0 = cl.initial_vector(&x0()).unwrap();
    let n = cl.nodes();
    let mut worst: f64 = 0.0;
    for (k, &t) in grid.times().iter().enumerate() {
        let z = expm(b, &(&a * t)).unwrap() * &z0;
        let mut got = trace.states.column(k).into_owned();
        let mut want = z.rows(0, n).into_owned();
        for i in 0..cl.observers() {
            got = got.push(0.0).rows(0, got.len()).into_owned();
            got.extend(trace.errors[i].column(k).iter().copied());
            want.extend(z.rows(n * (1 + i), n).iter().copied());
        }
        worst = worst.max((got - &want).norm() / want.norm().max(f64::MIN_POSITIVE));
    }
    worst
}

fn exact_matches_direct_evaluation<B: Backend>(b: &B) {
    let ls = loops(b);
    let grid = TimeGrid::uniform(0.0, 10.0, 0.05).unwrap();
    let open = ls.output.with_controller(Controller::Open).unwrap();
    for (name, cl) in [
        ("open", &open),
        ("output", &ls.output),
        ("observer", &ls.observer),
        ("distributed", &ls.distributed),
    ] {
        let worst = worst_against_direct_expm(b, cl, &grid);
        eprintln!("{} {name}: worst relative difference {worst:.2e}", B::NAME);
        assert!(worst < 1e-8, "{} {name}: {worst:e}", B::NAME);
    }
}

#[test]
fn exact_propagation_matches_direct_expm_nalgebra() {
    exact_matches_direct_evaluation(&Nalgebra);
}

#[test]
fn exact_propagation_matches_direct_expm_faer() {
    exact_matches_direct_evaluation(&Faer);
}

#[test]
fn exact_propagation_matches_adaptive_integration() {
    // A third, unrelated method: Dormand-Prince at tight tolerance, on the non-stiff loops.
    let ls = loops(&Nalgebra);
    let grid = TimeGrid::uniform(0.0, 10.0, 0.1).unwrap();
    let opts = AdaptiveOptions {
        rtol: 1e-11,
        atol: 1e-13,
        ..AdaptiveOptions::default()
    };
    for (name, cl) in [("output", &ls.output), ("observer", &ls.observer)] {
        let exact = simulate_exact(&Nalgebra, cl, &x0(), &grid).unwrap();
        let (rk, _) = simulate_adaptive(cl, &x0(), &grid, &opts).unwrap();
        let scale = exact.states.amax();
        let diff = (&exact.states - &rk.states).amax() / scale;
        assert!(diff < 1e-8, "{name}: {diff:e}");
        for (e1, e2) in exact.errors.iter().zip(&rk.errors) {
            assert!((e1 - e2).amax() / e1.amax() < 1e-8, "{name}");
        }
    }
}

#[test]
fn estimation_errors_decay_like_figures_2_and_3() {
    let ls = loops(&Nalgebra);
    let grid = TimeGrid::uniform(0.0, 10.0, 0.01).unwrap();
    for cl in [&ls.observer, &ls.distributed] {
        let trace = simulate_exact(&Nalgebra, cl, &x0(), &grid).unwrap();
        for norms in &trace.error_norms {
            // e(0) = x(0); the slowest observer pole is -1.
            assert!((norms[0] - x0().x.norm()).abs() < 1e-12);
            let last = norms[norms.len() - 1];
            assert!(
                last < 1e-3 * norms[0],
                "{}: final error norm {last:e}",
                trace.kind
            );
        }
    }
}

#[test]
fn the_adversary_cannot_tell_shifted_states_apart() {
    let ls = loops(&Nalgebra);
    let grid = TimeGrid::uniform(0.0, 20.0, 0.05).unwrap();
    for cl in [&ls.output, &ls.observer, &ls.distributed] {
        let check = adversary_check(&Nalgebra, cl, &x0(), &ls.vhat, &grid).unwrap();
        eprintln!(
            "{}: adversary {:.2e}, operator {:.2e}, state {:.2e}, open loop {:.2e}",
            cl.controller().kind(),
            check.adversary_difference,
            check.operator_difference,
            check.state_difference,
            check.open_loop_difference
        );
        assert!(
            check.adversary_difference < 1e-10,
            "{}",
            cl.controller().kind()
        );
        assert!(check.open_loop_difference > 1e-2);
        assert!(check.state_difference > 1e-6);
        assert!(check.is_blocked(1e-10));
        // The difference of the runs is alpha e^(-lambda_p t) vhat.
        let k = grid.len() - 1;
        let dx = check.closed[1].states.column(k) - check.closed[0].states.column(k);
        let want = &ls.vhat * (check.shift * (-ls.lambda_p * grid.end()).exp());
        assert!((dx - &want).norm() < 1e-9 * want.norm().max(1e-3));
    }
    // With sensors {4..8} the operator sees the shift; with {6, 7, 8} (where vhat vanishes) not.
    let out = adversary_check(&Nalgebra, &ls.output, &x0(), &ls.vhat, &grid).unwrap();
    assert!(out.operator_difference > 1e-2);
}

#[test]
fn figures_are_written() {
    let ls = loops(&Nalgebra);
    let dir = std::env::var_os("OBSBLOCK_SIM_FIGURES")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("obsblock-sim-paper-figures"));
    std::fs::create_dir_all(&dir).unwrap();
    let grid = TimeGrid::uniform(0.0, 10.0, 0.01).unwrap();
    let observer = simulate_exact(&Nalgebra, &ls.observer, &x0(), &grid).unwrap();
    let distributed = simulate_exact(&Nalgebra, &ls.distributed, &x0(), &grid).unwrap();
    figures::estimation_error_figure(&observer)
        .unwrap()
        .write(&dir, "figure2-errors-observer")
        .unwrap();
    figures::estimation_error_figure(&distributed)
        .unwrap()
        .write(&dir, "figure3-errors-distributed")
        .unwrap();
    figures::error_norm_figure(&distributed)
        .unwrap()
        .write(&dir, "error-norms-distributed")
        .unwrap();
    figures::state_figure(&observer)
        .unwrap()
        .write(&dir, "states-observer")
        .unwrap();
    let check = adversary_check(
        &Nalgebra,
        &ls.observer,
        &x0(),
        &ls.vhat,
        &TimeGrid::uniform(0.0, 20.0, 0.05).unwrap(),
    )
    .unwrap();
    figures::adversary_figure(&check)
        .write(&dir, "adversary-observer")
        .unwrap();
    let (open, closed) = figures::loop_eigenvalues(&Nalgebra, &ls.output).unwrap();
    figures::eigenvalue_figure(&open, &closed, Some(C64::new(-ls.lambda_p, 0.0)))
        .write(&dir, "eigenvalues-output")
        .unwrap();
    observer.write_csv(&dir.join("observer.csv")).unwrap();
    for stem in [
        "figure2-errors-observer",
        "figure3-errors-distributed",
        "adversary-observer",
        "eigenvalues-output",
    ] {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }
    let csv = std::fs::read_to_string(dir.join("observer.csv")).unwrap();
    assert!(csv.starts_with("t,x1,x2,"));
    assert_eq!(csv.lines().count(), grid.len() + 1);
}

/// The distributed loop in the coordinates `[x; xhat_1; xhat_2]` (what the error coordinates avoid).
fn naive_distributed_matrix(cl: &ClosedLoop<DMatrix<f64>>) -> DMatrix<f64> {
    let n = cl.nodes();
    let Controller::Distributed { f2, observers } = cl.controller() else {
        panic!("not distributed")
    };
    let (l, b, f) = (cl.network().laplacian(), cl.network().b(), f2.to_dense());
    let q = observers.len();
    let mut a = DMatrix::zeros(n * (1 + q), n * (1 + q));
    a.view_mut((0, 0), (n, n)).copy_from(&-l);
    for (i, o) in observers.iter().enumerate() {
        let bf = b.column(i) * f.row(i);
        let kc = &o.k * &o.c_o;
        for r in 0..=q {
            // Every block row gets B u = -sum_j b_j f_j^T xhat_j.
            let mut blk = a.view_mut((n * r, n * (1 + i)), (n, n));
            blk -= &bf;
        }
        a.view_mut((n * (1 + i), 0), (n, n)).copy_from(&kc);
        let mut d = a.view_mut((n * (1 + i), n * (1 + i)), (n, n));
        d -= l + &kc;
    }
    a
}

/// Largest relative error of observer 1's estimation error when the distributed loop is
/// propagated exactly in `[x; xhat]` coordinates, against the error-coordinate simulation.
fn estimate_coordinate_error(cl: &ClosedLoop<DMatrix<f64>>, grid: &TimeGrid) -> f64 {
    let n = cl.nodes();
    let exact = simulate_exact(&Nalgebra, cl, &x0(), grid).unwrap();
    let phi = expm(&Nalgebra, &(naive_distributed_matrix(cl) * grid.times()[1])).unwrap();
    let mut w = DVector::zeros(cl.state_dim());
    w.rows_mut(0, n).copy_from(&x0().x);
    let mut worst: f64 = 0.0;
    for k in 1..grid.len() {
        w = &phi * &w;
        let e1 = w.rows(0, n) - w.rows(n, n);
        let rel = (e1 - exact.errors[0].column(k)).amax() / exact.errors[0].amax();
        worst = worst.max(if rel.is_finite() { rel } else { f64::INFINITY });
    }
    worst
}

fn max_gain(cl: &ClosedLoop<DMatrix<f64>>) -> f64 {
    match cl.controller() {
        Controller::Distributed { observers, .. } => {
            observers.iter().map(|o| o.k.amax()).fold(0.0, f64::max)
        }
        _ => 0.0,
    }
}

#[test]
fn estimate_coordinates_lose_the_distributed_loop() {
    let ls = loops(&Nalgebra);
    let grid = TimeGrid::uniform(0.0, 10.0, 0.01).unwrap();
    let worst = estimate_coordinate_error(&ls.distributed, &grid);
    eprintln!(
        "poles x1: |K| {:.2e}, [x; xhat] coordinates off by {worst:.2e}",
        max_gain(&ls.distributed)
    );
    // Error coordinates agree with a direct evaluation to 5e-12 (see above); these do not.
    assert!(
        worst > 1e-9,
        "the naive coordinates were expected to lose accuracy, got {worst:e}"
    );
    let f = match ls.distributed.controller() {
        Controller::Distributed { f2, .. } => f2.to_dense(),
        _ => unreachable!(),
    };
    // Faster poles need far larger gains; the naive form then overflows.
    let fast: Vec<C64> = poles().iter().map(|p| p * 2.0).collect();
    let observers = local_observers(&Nalgebra, &f, &fast);
    let cl = ls
        .distributed
        .with_controller(Controller::Distributed {
            f2: Gain::Dense(f),
            observers,
        })
        .unwrap();
    let naive = estimate_coordinate_error(&cl, &grid);
    let trace = simulate_exact(&Nalgebra, &cl, &x0(), &grid).unwrap();
    let final_error = trace
        .error_norms
        .iter()
        .map(|e| e[e.len() - 1])
        .fold(0.0, f64::max);
    eprintln!(
        "poles x2: |K| {:.2e}, [x; xhat] off by {naive:.2e}, error coordinates final ||e|| {final_error:.2e}",
        max_gain(&cl)
    );
    assert!(naive > 1e-3, "{naive:e}");
    assert!(final_error.is_finite() && final_error < 1e-3 * x0().x.norm());
}

/// A number rounded to 4 significant digits, or a bound when it is at rounding level.
fn rounded(x: f64) -> String {
    if x.abs() < 1e-12 {
        "< 1e-12".to_string()
    } else {
        format!("{x:.3e}")
    }
}

#[test]
fn summary_snapshot() {
    // Only gains that the paper's data determine uniquely (F1 for the published Lambda_D, F2 for
    // the blocked vhat) and a fixed output-injection observer K = 3 C_O^T (L + K C_O is then
    // symmetric positive definite): multi-output pole placement has many solutions, and the
    // snapshot should not change when the placement method does.
    let ls = loops(&Nalgebra);
    let f2 = match ls.observer.controller() {
        Controller::ObserverBased { f2, .. } => f2.clone(),
        _ => unreachable!(),
    };
    let k = ls.observer.network().c_o().transpose() * 3.0;
    let injection = ls
        .observer
        .with_controller(Controller::ObserverBased { f2: f2.clone(), k })
        .unwrap();
    let ideal = ls
        .observer
        .with_controller(Controller::StateFeedback { f2 })
        .unwrap();
    let grid = TimeGrid::uniform(0.0, 10.0, 0.01).unwrap();
    let picks = [0.0, 0.5, 1.0, 2.0, 5.0, 10.0];
    let at = |v: &dyn Fn(usize) -> f64| {
        let cells: Vec<String> = picks
            .iter()
            .map(|&t| format!("t={t}: {}", rounded(v((t / 0.01_f64).round() as usize))))
            .collect();
        cells.join(", ")
    };
    let mut out = String::new();
    for cl in [&ls.output, &ideal, &injection] {
        let trace = simulate_exact(&Nalgebra, cl, &x0(), &grid).unwrap();
        out.push_str(&format!(
            "{}: ||x|| {}\n",
            trace.kind,
            at(&|k| trace.states.column(k).norm())
        ));
        for norms in &trace.error_norms {
            out.push_str(&format!("{}: ||e|| {}\n", trace.kind, at(&|k| norms[k])));
        }
    }
    let adv_grid = TimeGrid::uniform(0.0, 20.0, 0.05).unwrap();
    for cl in [&ls.output, &ideal, &injection] {
        let c = adversary_check(&Nalgebra, cl, &x0(), &ls.vhat, &adv_grid).unwrap();
        out.push_str(&format!(
            "{}: adversary {}, operator {}, open loop {}\n",
            cl.controller().kind(),
            rounded(c.adversary_difference),
            rounded(c.operator_difference),
            rounded(c.open_loop_difference)
        ));
    }
    insta::assert_snapshot!("paper_summary", out);
}

#[test]
fn a_model_identified_from_y_a_misses_the_blocked_mode() {
    let ls = loops(&Nalgebra);
    let dt = 0.25;
    let grid = TimeGrid::uniform(0.0, 40.0, dt).unwrap();
    let blocked = C64::new(-ls.lambda_p, 0.0);
    let open = ls.output.with_controller(Controller::Open).unwrap();
    let y_open = simulate_exact(&Nalgebra, &open, &x0(), &grid)
        .unwrap()
        .adversary_outputs;
    let model = obsblock_sim::identify_modes(&Nalgebra, &y_open, dt, 11, 1e-9).unwrap();
    assert!(
        model.distance_to(blocked) < 1e-3,
        "open loop: {:?}",
        model.modes
    );
    for cl in [&ls.output, &ls.observer] {
        let y = simulate_exact(&Nalgebra, cl, &x0(), &grid)
            .unwrap()
            .adversary_outputs;
        let model = obsblock_sim::identify_modes(&Nalgebra, &y, dt, 22, 1e-9).unwrap();
        eprintln!(
            "{}: order {}, nearest mode to -lambda_p at {:.3e}",
            cl.controller().kind(),
            model.order,
            model.distance_to(blocked)
        );
        assert!(model.order >= 3);
        assert!(
            model.distance_to(blocked) > 0.05,
            "{}: {:?}",
            cl.controller().kind(),
            model.modes
        );
    }
}
