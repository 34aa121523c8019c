//! The fuzz harness (issue 18): seeded structural mutations of scenario files, edge lists,
//! request options and `place` systems, driven through the library's load, validation, design
//! and placement calls in-process, each checked against the contract:
//!
//! * no panic (caught per case and reported with the input);
//! * an error has a message in the user's terms (no Rust type names, no `Some(`);
//! * a result is certified: every section reported `ok` has a verification that passed, and
//!   every gain, residual and norm in it is finite;
//! * no case takes longer than [`CASE_LIMIT`] (a hang); one that never returns is recorded by a
//!   watchdog after [`HANG_LIMIT`], which ends the run.
//!
//! `fuzz_short` runs 10^5 cases (at most a minute) in `cargo test`; `cargo xtask fuzz --minutes
//! N` runs `fuzz_long` for N minutes (`OBSBLOCK_FUZZ_SECONDS`, `OBSBLOCK_FUZZ_SEED`). A failing
//! case is written to `target/fuzz-failures/` as a corpus file; move it to `tests/fuzz-corpus/`,
//! where `corpus_replays` runs every file on each test run.

#![allow(clippy::unwrap_used)]

mod mutate;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use obsblock::graph::{Rng, Scenario};
use obsblock::pipeline::{
    self, BackendChoice, DesignOptions, DesignReport, Engine, ModeRequest, PipelineError,
    PlaceOptions, Status,
};
use obsblock_linalg::C64;
use serde_json::{Value, json};

/// A case slower than this is a hang.
const CASE_LIMIT: Duration = Duration::from_secs(20);

/// A case still running after this is recorded by the watchdog and ends the run.
const HANG_LIMIT: Duration = Duration::from_secs(60);

/// The seeds: the built-in scenarios and small networks of every kind, as JSON and edge lists.
fn seeds() -> Vec<String> {
    let mut out: Vec<String> = Scenario::builtin_names()
        .into_iter()
        .map(|name| Scenario::builtin(name).unwrap().to_json_string_pretty())
        .collect();
    out.push(Scenario::builtin("paper").unwrap().to_edge_list_string());
    out.push(
        r#"{"network":{"nodes":5,"directed":true,"edges":[[1,2],[2,3],[3,4],[4,5],[5,1],[2,4,0.5]]},"actuators":[1,2],"sensors":[3],"compromised":[4]}"#.into(),
    );
    out.push(
        r#"{"network":{"nodes":6,"edges":[[1,2],[2,3],[3,4],[4,5],[5,6]]},"actuators":[1],"sensors":[2,3],"compromised":[6],"design":{"blocking":"cutset"}}"#.into(),
    );
    out.push(
        r#"{"network":{"nodes":6,"directed":true,"edges":[[1,2],[2,3],[3,4],[4,5],[5,6]]},"actuators":[1,2],"compromised":[6],"design":{"lambda_p":1}}"#.into(),
    );
    // Two components (actuators on one side, the adversary on the other), weights spread over
    // many orders of magnitude, and networks whose eigenvalues repeat (a ring: doubles; the
    // complete graph and the star: one eigenvalue of multiplicity n - 1 or n - 2).
    out.push(
        r#"{"network":{"nodes":5,"edges":[[1,2],[2,3],[4,5,2]]},"actuators":[1,2],"sensors":[3,4],"compromised":[5]}"#.into(),
    );
    out.push(
        r#"{"network":{"nodes":5,"directed":true,"edges":[[1,2,1e-6],[2,3,1e6],[3,4,0.5],[4,5,3],[5,1,1e-3],[3,1,7]]},"actuators":[1,3],"sensors":[2,4],"compromised":[5]}"#.into(),
    );
    out.push(
        r#"{"network":{"nodes":8,"edges":[[1,2],[2,3],[3,4],[4,5],[5,6],[6,7],[7,8],[8,1]]},"actuators":[1,2,3],"sensors":[1,5],"compromised":[6],"design":{"local_sensors":{"1":[1,2,8],"2":[1,2,3],"3":[2,3,4]}}}"#.into(),
    );
    out.push(
        r#"{"network":{"nodes":5,"edges":[[1,2],[1,3],[1,4],[1,5],[2,3],[2,4],[2,5],[3,4],[3,5],[4,5]]},"actuators":[1,2,3],"sensors":[4],"compromised":[5]}"#.into(),
    );
    out.push(
        "nodes 6\nactuators 1 2 3\nsensors 2\ncompromised 6\nedges\n1 2\n1 3\n1 4\n1 5\n1 6 0.25\n"
            .into(),
    );
    out
}

/// One case, as a corpus file stores it.
#[derive(Debug, Clone)]
enum Case {
    Design {
        scenario: String,
        options: DesignOptions,
    },
    Place {
        a: nalgebra::DMatrix<f64>,
        b: nalgebra::DMatrix<f64>,
        poles: Vec<C64>,
        partial: bool,
        backend: BackendChoice,
    },
}

fn word<T: clap::ValueEnum>(value: T) -> String {
    value.to_possible_value().unwrap().get_name().to_string()
}

fn parse_word<T: clap::ValueEnum>(v: &Value, default: T) -> T {
    v.as_str()
        .and_then(|s| T::from_str(s, false).ok())
        .unwrap_or(default)
}

/// One entry of `block` in a corpus file: `{"index": k}` or `{"value": [re, im]}`.
fn mode_json(m: &ModeRequest) -> Value {
    match m {
        ModeRequest::Index(k) => json!({ "index": k }),
        ModeRequest::Value(z) => json!({ "value": [z.re, z.im] }),
    }
}

fn mode_from_json(v: &Value) -> ModeRequest {
    match v["index"].as_u64() {
        Some(k) => ModeRequest::Index(k as usize),
        None => ModeRequest::Value(C64::new(
            v["value"][0].as_f64().unwrap(),
            v["value"][1].as_f64().unwrap(),
        )),
    }
}

impl Case {
    fn to_json(&self) -> Value {
        match self {
            Case::Design { scenario, options } => json!({
                "kind": "design",
                "scenario": scenario,
                "approach": word(options.approach),
                "engine": word(options.engine),
                "backend": word(options.backend),
                "mode_index": match options.mode { Some(ModeRequest::Index(k)) => Some(k), _ => None },
                "lambda_p": match options.mode { Some(ModeRequest::Value(z)) => Some([z.re, z.im]), _ => None },
                "sensors": options.sensors,
                "block": options.block.as_ref().map(|list| list.iter().map(mode_json).collect::<Vec<_>>()),
            }),
            Case::Place {
                a,
                b,
                poles,
                partial,
                backend,
            } => json!({
                "kind": "place",
                "a": a.row_iter().map(|r| r.iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(),
                "b": b.row_iter().map(|r| r.iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(),
                "poles": poles.iter().map(|z| [z.re, z.im]).collect::<Vec<_>>(),
                "partial": partial,
                "backend": word(*backend),
            }),
        }
    }

    fn from_json(v: &Value) -> Case {
        let matrix = |key: &str| {
            let rows: Vec<Vec<f64>> = serde_json::from_value(v[key].clone()).unwrap();
            nalgebra::DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
        };
        match v["kind"].as_str() {
            Some("place") => Case::Place {
                a: matrix("a"),
                b: matrix("b"),
                poles: serde_json::from_value::<Vec<[f64; 2]>>(v["poles"].clone())
                    .unwrap()
                    .into_iter()
                    .map(|[re, im]| C64::new(re, im))
                    .collect(),
                partial: v["partial"].as_bool().unwrap_or(false),
                backend: parse_word(&v["backend"], BackendChoice::Faer),
            },
            _ => Case::Design {
                scenario: v["scenario"].as_str().unwrap().to_string(),
                options: DesignOptions {
                    approach: parse_word(&v["approach"], pipeline::Approach::All),
                    engine: parse_word(&v["engine"], Engine::Auto),
                    backend: parse_word(&v["backend"], BackendChoice::Faer),
                    mode: match (v["mode_index"].as_u64(), v["lambda_p"].as_array()) {
                        (Some(k), _) => Some(ModeRequest::Index(k as usize)),
                        (None, Some(z)) => Some(ModeRequest::Value(C64::new(
                            z[0].as_f64().unwrap(),
                            z[1].as_f64().unwrap(),
                        ))),
                        _ => None,
                    },
                    sensors: serde_json::from_value(v["sensors"].clone()).unwrap_or(None),
                    block: v["block"]
                        .as_array()
                        .map(|list| list.iter().map(mode_from_json).collect()),
                    ..Default::default()
                },
            },
        }
    }
}

/// A message in the user's terms.
fn check_message(message: &str) -> Result<(), String> {
    if message.trim().is_empty() {
        return Err("empty error message".into());
    }
    for leak in ["Raw", "Some(", "None)", "\\u{", "Box<", "Ok(", "Err("] {
        if message.contains(leak) {
            return Err(format!("the message leaks `{leak}`: {message}"));
        }
    }
    Ok(())
}

fn finite(what: &str, x: f64) -> Result<(), String> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(format!("{what} is {x}"))
    }
}

/// Every section reported `ok` is certified and finite.
fn check_report(r: &DesignReport) -> Result<(), String> {
    let v = &r.verification;
    if let Some(s) = &r.state_feedback
        && s.status == Status::Ok
    {
        let check = v
            .state_feedback
            .as_ref()
            .ok_or("state feedback ok without verification")?;
        if !check.passed || check.failure().is_some() {
            return Err(format!(
                "state feedback ok but its verification failed: {:?}",
                check.failure()
            ));
        }
        for row in s.factors.as_ref().ok_or("no factors")?.left.iter() {
            for &x in row {
                finite("an F2 factor entry", x)?;
            }
        }
        finite("||F2||", s.gain_norm.unwrap_or(f64::NAN))?;
        if let Some(bad) = v.state_feedback_per_mode.iter().find(|c| !c.passed) {
            return Err(format!(
                "state feedback ok but a blocked mode's verification failed: {:?}",
                bad.failure()
            ));
        }
    }
    if let Some(o) = &r.output_feedback
        && o.status == Status::Ok
    {
        let check = v
            .output_feedback
            .as_ref()
            .ok_or("output feedback ok without verification")?;
        if !check.passed || check.failure().is_some() {
            return Err(format!(
                "output feedback ok but its verification failed: {:?}",
                check.failure()
            ));
        }
        for row in o.f1.as_ref().ok_or("no F1")? {
            for &x in row {
                finite("an F1 entry", x)?;
            }
        }
    }
    for check in [&v.state_feedback, &v.output_feedback]
        .into_iter()
        .flatten()
    {
        finite("a verification tolerance", check.tolerance)?;
        finite("the adversary residual", check.adversary_residual)?;
    }
    let z = r.blocked_mode.lambda_p;
    finite("lambda_p", z.0)?;
    finite("lambda_p", z.1)?;
    Ok(())
}

/// How a case ended, for the campaign's summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    /// The input was refused (load, validation or request): a typed error.
    Refused,
    /// Something was designed or placed, and certified.
    Designed,
}

/// Run one case against the contract.
fn run(case: &Case) -> Result<Outcome, String> {
    let start = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| -> Result<Outcome, String> {
        match case {
            Case::Design { scenario, options } => {
                let scenario = match Scenario::from_str_any(scenario) {
                    Ok(s) => s,
                    Err(e) => return check_message(&e.to_string()).map(|()| Outcome::Refused),
                };
                match pipeline::design(&scenario, options) {
                    Ok(report) => check_report(&report).map(|()| Outcome::Designed),
                    Err(e @ PipelineError::NothingDesigned { .. }) => {
                        if let PipelineError::NothingDesigned { report, .. } = &e {
                            check_report(report)?;
                        }
                        check_message(&e.to_string()).map(|()| Outcome::Refused)
                    }
                    Err(e) => check_message(&e.to_string()).map(|()| Outcome::Refused),
                }
            }
            Case::Place {
                a,
                b,
                poles,
                partial,
                backend,
            } => {
                let options = PlaceOptions {
                    partial: *partial,
                    backend: *backend,
                };
                match pipeline::place(a, b, poles, &options) {
                    Ok(r) => {
                        for row in &r.gain {
                            for &x in row {
                                finite("a gain entry", x)?;
                            }
                        }
                        finite("max_rel_error", r.max_rel_error).map(|()| Outcome::Designed)
                    }
                    Err(e) => check_message(&e.to_string()).map(|()| Outcome::Refused),
                }
            }
        }
    }));
    let elapsed = start.elapsed();
    match outcome {
        Err(payload) => Err(format!(
            "panic: {}",
            payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        )),
        Ok(Err(e)) => Err(e),
        Ok(Ok(_)) if elapsed > CASE_LIMIT => Err(format!("took {elapsed:?} (a hang)")),
        Ok(Ok(outcome)) => Ok(outcome),
    }
}

/// The `k`-th case of a run seeded with `seed`.
fn case(seed: u64, k: u64, seeds: &[String]) -> Case {
    let mut rng = Rng::seed_from_u64(seed.wrapping_mul(1_000_003).wrapping_add(k));
    if rng.chance(0.2) {
        let (a, b, poles, partial) = mutate::system(&mut rng);
        let backend = if rng.chance(0.5) {
            BackendChoice::Faer
        } else {
            BackendChoice::Nalgebra
        };
        return Case::Place {
            a,
            b,
            poles,
            partial,
            backend,
        };
    }
    let base = &seeds[rng.index(seeds.len())];
    // Options alone on an intact scenario, or a damaged scenario: both must hold the contract.
    let scenario = if rng.chance(0.4) {
        base.clone()
    } else {
        mutate::scenario_text(&mut rng, base)
    };
    let n = Scenario::from_str_any(&scenario).map_or(11, |s| s.network().node_count().min(40));
    Case::Design {
        scenario,
        options: mutate::options(&mut rng, n),
    }
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Write a failing case to `target/fuzz-failures/`; returns the file.
fn record_failure(seed: u64, k: u64, case: &Case, why: &str) -> PathBuf {
    let dir = workspace_root().join("target").join("fuzz-failures");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("seed{seed}-case{k}.json"));
    let mut record = case.to_json();
    record["why"] = Value::from(why);
    std::fs::write(&file, serde_json::to_string_pretty(&record).unwrap()).unwrap();
    file
}

/// The case being run, for the watchdog: its number, the case and when it started.
type Running = Arc<Mutex<Option<(u64, Case, Instant)>>>;

/// A case that never returns would stall the campaign without a word: a watchdog records it
/// after [`HANG_LIMIT`] and ends the process, naming the file.
fn watchdog(seed: u64, running: Running) {
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_millis(500));
            let guard = running.lock().unwrap();
            if let Some((k, case, started)) = guard.as_ref()
                && started.elapsed() > HANG_LIMIT
            {
                let why = format!("still running after {HANG_LIMIT:?} (a hang)");
                let file = record_failure(seed, *k, case, &why);
                eprintln!("fuzz: case {k} {why}; written to {}", file.display());
                std::process::exit(101);
            }
        }
    });
}

/// Run cases until `count` or `budget` is reached; panics listing the failures (each written to
/// `target/fuzz-failures/`).
fn campaign(seed: u64, count: u64, budget: Duration) {
    let seeds = seeds();
    let start = Instant::now();
    let running: Running = Arc::default();
    watchdog(seed, Arc::clone(&running));
    let mut failures = Vec::new();
    let (mut k, mut designed) = (0, 0);
    while k < count && start.elapsed() < budget {
        let c = case(seed, k, &seeds);
        *running.lock().unwrap() = Some((k, c.clone(), Instant::now()));
        let outcome = run(&c);
        designed += u64::from(outcome == Ok(Outcome::Designed));
        if let Err(why) = outcome {
            let file = record_failure(seed, k, &c, &why);
            failures.push(format!("case {k}: {why} ({})", file.display()));
        }
        k += 1;
    }
    *running.lock().unwrap() = None;
    println!(
        "fuzz: {k} cases in {:.1} s ({designed} designed or placed and certified, the rest \
         refused), {} failures",
        start.elapsed().as_secs_f64(),
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {k} cases broke the contract:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn fuzz_short() {
    // About 35 s in release on 2 cores (some 3000 cases a second).
    campaign(1, 100_000, Duration::from_secs(60));
}

/// `cargo xtask fuzz --minutes N`.
#[test]
#[ignore = "long run: cargo xtask fuzz --minutes N"]
fn fuzz_long() {
    let seconds: u64 = std::env::var("OBSBLOCK_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600);
    let seed: u64 = std::env::var("OBSBLOCK_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    campaign(seed, u64::MAX, Duration::from_secs(seconds));
}

#[test]
fn corpus_replays() {
    let dir = workspace_root().join("tests").join("fuzz-corpus");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no corpus files in {}", dir.display());
    for file in files {
        let case = Case::from_json(
            &serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap(),
        );
        if let Err(why) = run(&case) {
            panic!("{}: {why}", file.display());
        }
    }
}
