//! The one pipeline seen from outside: the library call gives exactly what `obsblock design
//! --json` prints; every command's JSON is the documented `DesignReport` type and nothing else;
//! and the regressions the one-pipeline issue found (a repeated `lambda_p` in the output-feedback
//! closed loop, verdicts that did not follow from their numbers, flags ignored or misread on one
//! engine, validation after design) stay fixed.

#![allow(clippy::unwrap_used)]

use std::process::Output;

use obsblock::graph::Scenario;
use obsblock::pipeline::{DesignOptions, DesignReport, design};
use serde_json::Value;

mod common;
use common::{obsblock, stderr, stdout};

fn json(o: &Output) -> Value {
    serde_json::from_str(&stdout(o)).unwrap_or_else(|e| panic!("{e}: {}", stdout(o)))
}

/// A scenario file in a fresh temporary folder.
fn write(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("obsblock-cli-pipeline-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

/// The 6-ring with actuators {1, 2} and the compromised node 4.
fn ring(sensors: &str) -> String {
    write(
        &format!("ring-{}.json", sensors.replace(',', "-")),
        &format!(
            r#"{{"network": {{"nodes": 6, "directed": false, "edges": [[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [6, 1]]}},
               "actuators": [1, 2], "sensors": [{sensors}], "compromised": [4]}}"#
        ),
    )
}

/// The output is one `DesignReport`: it parses into the type (unknown keys refused) and
/// serializes back to the same JSON, so the schema documented by the type is the whole output.
fn assert_is_report(value: &Value) -> DesignReport {
    let report: DesignReport = serde_json::from_value(value.clone()).unwrap();
    assert_eq!(&serde_json::to_value(&report).unwrap(), value);
    report
}

#[test]
fn the_library_call_reproduces_design_paper_json() {
    let out = obsblock(&["design", "paper", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let scenario = Scenario::builtin("paper").unwrap();
    let options = DesignOptions {
        label: Some("paper".into()),
        ..Default::default()
    };
    let report = design(&scenario, &options).unwrap();
    assert_eq!(serde_json::to_value(&report).unwrap(), json(&out));
}

#[test]
fn every_design_output_is_the_documented_report() {
    let big = write(
        "ws-300.json",
        &stdout(&obsblock(&[
            "generate",
            "--family",
            "ws",
            "--nodes",
            "300",
            "--degree",
            "6",
            "--actuators",
            "4",
            "--sensors",
            "4",
            "--compromised",
            "2",
            "--disjoint",
            "--seed",
            "3",
        ])),
    );
    let cases: [&[&str]; 6] = [
        &["design", "paper", "--json"],
        &["design", "paper-observer", "--json"],
        &[
            "design",
            "paper-distributed",
            "--json",
            "--approach",
            "distributed",
        ],
        &[
            "design",
            "paper",
            "--json",
            "--formula",
            "full",
            "--backend",
            "nalgebra",
        ],
        &["design", &big, "--json", "--path", "sparse"],
        &[
            "design",
            &big,
            "--json",
            "--path",
            "dense",
            "--approach",
            "output",
        ],
    ];
    for args in cases {
        let out = obsblock(args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        let report = assert_is_report(&json(&out));
        assert!(report.error.is_none());
        // No Rust Debug text and no 0-based ids in user-facing strings.
        let text = stdout(&out);
        for debug in ["Some(", "{ sensors", "Cutset {", "Infeasibility"] {
            assert!(!text.contains(debug), "{args:?}: {debug}");
        }
    }
    // Every approach failed: the report still comes, with its error, and the exit code is 2.
    let out = obsblock(&["design", &ring("1,3"), "--json", "--approach", "output"]);
    assert_eq!(out.status.code(), Some(2));
    let report = assert_is_report(&json(&out));
    assert_eq!(report.error.unwrap().kind, "infeasible");
}

#[test]
fn errors_under_json_are_an_object_on_stdout_and_a_line_on_stderr() {
    for (args, kind) in [
        (&["design", "no-such-scenario", "--json"][..], "bad_input"),
        (
            &["design", "paper", "--json", "--sensors", "0"][..],
            "bad_input",
        ),
    ] {
        let out = obsblock(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let v = json(&out);
        assert_eq!(v["error"]["kind"], kind, "{args:?}");
        assert!(v["error"]["message"].as_str().unwrap().len() > 10);
        assert!(stderr(&out).starts_with("obsblock: error:"));
    }
}

/// A moved eigenvalue of the output-feedback loop landing on `lambda_p` leaves a second
/// eigenvector the adversary may see: a failed verification, never a design.
#[test]
fn output_feedback_that_repeats_lambda_p_is_refused() {
    let out = obsblock(&["design", &ring("1,3"), "--json", "--approach", "output"]);
    assert_eq!(out.status.code(), Some(2));
    let v = json(&out);
    assert_eq!(v["output_feedback"]["status"], "error");
    assert_eq!(
        v["verification"]["output_feedback"]["blocked_multiplicity"],
        2
    );
    assert_eq!(v["verification"]["output_feedback"]["passed"], false);
    assert!(v["output_feedback"]["F1"].is_null());
    assert!(stderr(&out).contains("copies of lambda_p"));
    // Sensors {1, 2}: the only admissible Lambda_D keeps lambda_p simple, and it is designed.
    let out = obsblock(&["design", &ring("1,2"), "--json", "--approach", "output"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        json(&out)["verification"]["output_feedback"]["blocked_multiplicity"],
        1
    );
}

/// Every verdict follows from the number beside it and the report's one tolerance.
#[test]
fn verdicts_use_the_reports_tolerance() {
    let file = ring("1,2");
    let v = json(&obsblock(&[
        "design",
        &file,
        "--json",
        "--approach",
        "state",
    ]));
    let check = &v["verification"]["state_feedback"];
    let tol = check["tolerance"].as_f64().unwrap();
    let other = check["pbh_other_modes_min"]["margin"].as_f64().unwrap();
    assert!(
        other <= tol,
        "the ring's double modes are hidden from node 4 too"
    );
    let text = stdout(&obsblock(&["design", &file, "--approach", "state"]));
    assert!(text.contains("that mode is unobservable too"), "{text}");
    assert!(!text.contains("still observable"), "{text}");
    // The consensus mode at 0 makes the loop marginal, not stable.
    assert_eq!(check["stability"], "marginal");
    assert!(text.contains("closed loop marginal"), "{text}");
}

#[test]
fn options_are_validated_before_any_engine_runs() {
    for path in ["dense", "sparse"] {
        let out = obsblock(&["design", "paper", "--sensors", "0", "--path", path]);
        assert_eq!(out.status.code(), Some(2), "{path}");
        assert!(stderr(&out).contains("1-based"), "{path}: {}", stderr(&out));
    }
    let poles = write(
        "poles.json",
        r#"{"network": {"nodes": 3, "directed": false, "edges": [[1, 2], [2, 3]]},
           "actuators": [1, 2], "sensors": [1], "compromised": [3],
           "design": {"observer_poles": [[-1, 2], -3, -4]}}"#,
    );
    let out = obsblock(&["design", &poles]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("observer_poles"), "{}", stderr(&out));
    assert!(
        stdout(&out).is_empty(),
        "no approach runs on a bad scenario"
    );
}

/// The sparse engine no longer ignores `--blocking`: it blocks the paper's example at the
/// cutset {6}, as the dense engine does, and refuses the compromised nodes for lack of actuators.
#[test]
fn both_engines_block_the_paper_at_its_cutset() {
    let run = |path: &str| {
        json(&obsblock(&[
            "design",
            "paper",
            "--json",
            "--approach",
            "state",
            "--path",
            path,
        ]))
    };
    let (dense, sparse) = (run("dense"), run("sparse"));
    assert_eq!(sparse["engine"]["name"], "sparse");
    let (d, p) = (&dense["blocked_mode"], &sparse["blocked_mode"]);
    for key in ["blocking_set", "blocking", "index"] {
        assert_eq!(d[key], p[key], "{key}");
    }
    for key in ["cut", "v1", "v2"] {
        assert_eq!(d["cutset"][key], p["cutset"][key], "{key}");
    }
    let f2 = |v: &Value| -> Vec<f64> {
        let rows = v["state_feedback"]["F2"].as_array().unwrap();
        rows.iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect()
    };
    let (a, b) = (f2(&dense), f2(&sparse));
    let diff = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-10, "F2 differs by {diff:e}");
    let out = obsblock(&[
        "design",
        "paper",
        "--path",
        "sparse",
        "--blocking",
        "compromised",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("actuator"), "{}", stderr(&out));
}

#[test]
fn a_lambda_p_that_is_not_an_eigenvalue_is_snapped_with_a_warning() {
    for path in ["dense", "sparse"] {
        let v = json(&obsblock(&[
            "design",
            &ring("1,2"),
            "--json",
            "--approach",
            "state",
            "--lambda-p",
            "3.9",
            "--path",
            path,
        ]));
        let warning = v["warnings"][0].as_str().unwrap();
        assert!(
            warning.contains("3.9") && warning.contains('4'),
            "{path}: {warning}"
        );
        assert!((v["blocked_mode"]["lambda_p"][0].as_f64().unwrap() - 4.0).abs() < 1e-12);
    }
    // The paper's 0.1983 names 0.198316: no warning.
    let v = json(&obsblock(&["design", "paper", "--json"]));
    assert_eq!(v["warnings"], serde_json::json!([]));
}

#[test]
fn simulate_takes_the_design_flags_and_the_open_loop_needs_no_design() {
    let out = obsblock(&["simulate", "paper-observer", "--mode-index", "3", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = obsblock(&["simulate", "paper", "--sensors", "0"]);
    assert_eq!(out.status.code(), Some(2));
    // No output feedback exists here, but the open loop simulates.
    let out = obsblock(&["simulate", &ring("1,3"), "--approach", "open", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

/// Corollary 2 is diagnosed alike on both engines: sensors {6, 7, 8} miss the blocked eigenvector.
#[test]
fn both_engines_diagnose_corollary_2() {
    for path in ["dense", "sparse"] {
        let out = obsblock(&["design", "paper-observer", "--json", "--path", path]);
        assert!(out.status.success(), "{path}: {}", stderr(&out));
        let v = json(&out);
        assert_eq!(v["output_feedback"]["status"], "infeasible", "{path}");
        assert_eq!(
            v["output_feedback"]["kind"], "sensors_miss_blocked_eigenvector",
            "{path}"
        );
        let reason = v["output_feedback"]["reason"].as_str().unwrap();
        assert!(
            reason.contains("{6, 7, 8}") && reason.contains("Corollary 2"),
            "{reason}"
        );
    }
}

/// `check --json` is the library's `CheckReport`, and nothing else.
#[test]
fn check_output_is_the_documented_report() {
    for name in ["paper", "paper-observer"] {
        let out = obsblock(&["check", name, "--json"]);
        assert!(out.status.success(), "{}", stderr(&out));
        let value = json(&out);
        let report: obsblock::pipeline::CheckReport =
            serde_json::from_value(value.clone()).unwrap();
        assert_eq!(serde_json::to_value(&report).unwrap(), value);
        assert_eq!(report.cutset.cut, Some(vec![6]));
    }
    // A network without edges: no NaN anywhere.
    let empty = write(
        "empty.json",
        r#"{"network": {"nodes": 2, "directed": false, "edges": []}, "actuators": [1], "compromised": [2]}"#,
    );
    let text = stdout(&obsblock(&["check", &empty]));
    assert!(!text.contains("NaN"), "{text}");
}

/// Where several minimum cutsets exist (a path 1-...-9 has {3} through {7} between {1, 2} and
/// {8, 9}), both engines hand the cutset search the same graph and block at the same one.
#[test]
fn both_engines_pick_the_same_cutset_among_several() {
    let path = write(
        "path9.json",
        r#"{"network": {"nodes": 9, "directed": false,
            "edges": [[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [6, 7], [7, 8], [8, 9]]},
           "actuators": [1, 2], "compromised": [8, 9]}"#,
    );
    let run = |engine: &str| {
        let out = obsblock(&[
            "design",
            &path,
            "--json",
            "--approach",
            "state",
            "--path",
            engine,
        ]);
        assert!(out.status.success(), "{engine}: {}", stderr(&out));
        json(&out)["blocked_mode"].clone()
    };
    let (dense, sparse) = (run("dense"), run("sparse"));
    assert_eq!(dense["blocking"], "cutset");
    assert_eq!(dense["blocking_set"], sparse["blocking_set"]);
    assert_eq!(dense["cutset"]["v2"], sparse["cutset"]["v2"]);
}

#[test]
fn robustness_prints_the_monte_carlo_beside_the_design_it_perturbs() {
    let o = obsblock(&[
        "robustness",
        "paper",
        "--relative-error",
        "1e-4",
        "--samples",
        "20",
        "--seed",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let run: obsblock::pipeline::RobustnessRun = serde_json::from_str(&stdout(&o)).unwrap();
    let mc = &run.monte_carlo;
    assert_eq!((mc.samples, mc.seed, mc.observed.len()), (20, 2, 20));
    let rb = run
        .design
        .state_feedback
        .as_ref()
        .unwrap()
        .robustness
        .as_ref()
        .unwrap();
    assert!((mc.first_order_bound - 1e-4 * rb.worst_case_leak).abs() <= 1e-15);
    assert!(mc.max <= mc.first_order_bound && mc.above_bound == 0);
    let text = stdout(&obsblock(&["robustness", "paper", "--samples", "10"]));
    assert!(
        text.contains("worst-case leak") && text.contains("max / bound"),
        "{text}"
    );
    let refused = obsblock(&[
        "robustness",
        "paper",
        "--relative-error",
        "2",
        "--samples",
        "10",
    ]);
    assert!(!refused.status.success());
    assert!(stderr(&refused).contains("(0, 1)"), "{}", stderr(&refused));
}
