//! The `obsblock` program end to end: `paper`, `check`, `design` on the paper's scenarios on both
//! backends (one rounded, normalised snapshot shared by both), and bad input (exit code 2, one
//! message, no panic).

#![allow(clippy::unwrap_used)]

use serde_json::Value;

mod common;
use common::{obsblock, obsblock_with, stderr, stdout};

/// Round to 6 significant digits and clamp values below 1e-9 (rounding noise) to zero, so a
/// snapshot is the same on every backend and platform.
fn normalise(v: &Value) -> Value {
    match v {
        Value::Number(n) if n.is_i64() || n.is_u64() => v.clone(),
        Value::Number(n) => {
            let x = n.as_f64().unwrap();
            if x.abs() < 1e-9 {
                return Value::from(0.0);
            }
            let digits = 5 - x.abs().log10().floor() as i32;
            let f = 10f64.powi(digits);
            Value::from((x * f).round() / f)
        }
        Value::Array(items) => Value::Array(items.iter().map(normalise).collect()),
        Value::Object(map) => {
            Value::Object(map.iter().map(|(k, v)| (k.clone(), normalise(v))).collect())
        }
        other => other.clone(),
    }
}

/// The first place where two JSON values differ, for a readable failure.
fn first_difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => x.iter().find_map(|(k, v)| {
            first_difference(v, y.get(k).unwrap_or(&Value::Null), &format!("{path}.{k}"))
        }),
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (p, q))| first_difference(p, q, &format!("{path}[{i}]"))),
        _ if a == b => None,
        _ => Some(format!("{path}: {a} vs {b}")),
    }
}

fn assert_same(a: &Value, b: &Value) {
    if let Some(d) = first_difference(a, b, "") {
        panic!("backends disagree after rounding at {d}");
    }
}

/// The design report without what legitimately differs between runs (backend name, residual
/// sizes that are pure rounding) and rounded.
fn design_json(scenario: &str, backend: &str) -> Value {
    let out = obsblock(&["design", scenario, "--json", "--backend", backend]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut v: Value = serde_json::from_str(&stdout(&out)).unwrap();
    v.as_object_mut().unwrap().remove("backend");
    // An observer gain is not unique (multi-output placement has freedom beyond the poles) and
    // robust placement is iterative, so K differs between backends in the 5th digit on this
    // ill-conditioned example; the poles it achieves are what is compared.
    if let Some(obs) = v["observer"].as_object_mut() {
        for key in [
            "K",
            "gain_norm",
            "eigenvector_condition",
            "max_rel_error",
            "separation_max_rel_error",
        ] {
            obs.remove(key);
        }
    }
    normalise(&v)
}

#[test]
fn paper_reproduces_every_published_number() {
    for backend in ["nalgebra", "faer"] {
        let out = obsblock(&["paper", "--backend", backend]);
        assert!(out.status.success(), "{}", stderr(&out));
        let text = stdout(&out);
        assert!(
            text.contains("5 of 5 published quantities reproduced"),
            "{text}"
        );
        assert!(text.contains("Corollary 2 case reproduced"), "{text}");
        // Each published quantity is printed with its computed value and the difference.
        assert!(
            text.contains("    published   0.1983\n    computed    0.1983\n    difference  1.6e-5"),
            "{text}"
        );
    }
    let json: Value = serde_json::from_str(&stdout(&obsblock(&["paper", "--json"]))).unwrap();
    let rows = json["comparisons"].as_array().unwrap();
    assert!(
        rows.iter()
            .all(|r| r["difference"].as_array().unwrap().len()
                == r["published"].as_array().unwrap().len())
    );
}

#[test]
fn design_paper_output_feedback_snapshot() {
    let faer = design_json("paper", "faer");
    assert_same(&faer, &design_json("paper", "nalgebra"));
    assert_eq!(faer["output_feedback"]["status"], "ok");
    assert_eq!(faer["blocked_mode"]["blocking_set"], serde_json::json!([6]));
    insta::assert_json_snapshot!("design_paper", faer);
}

#[test]
fn design_paper_observer_snapshot() {
    let faer = design_json("paper-observer", "faer");
    assert_same(&faer, &design_json("paper-observer", "nalgebra"));
    assert_eq!(faer["output_feedback"]["status"], "infeasible");
    assert!(
        faer["output_feedback"]["reason"]
            .as_str()
            .unwrap()
            .contains("Corollary 2")
    );
    assert_eq!(faer["state_feedback"]["status"], "ok");
    insta::assert_json_snapshot!("design_paper_observer", faer);
}

#[test]
fn check_paper_finds_cutset_and_margins() {
    let out = obsblock(&["check", "paper"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("V_cut = {6}"), "{text}");
    assert!(text.contains("V_2 = {7, 8, 9, 10, 11}"), "{text}");
    assert!(
        !text.contains("NOT"),
        "everything is controllable and observable: {text}"
    );
    let json: Value =
        serde_json::from_str(&stdout(&obsblock(&["check", "paper", "--json"]))).unwrap();
    assert_eq!(json["cutset"]["cut"], serde_json::json!([6]));
    assert_eq!(json["controllability_actuators"]["passed"], true);
    assert_eq!(json["observability_compromised"]["passed"], true);
}

/// Bad input: exit code 2, one `obsblock: error:` message, no panic or backtrace.
fn assert_clean_failure(args: &[&str], needle: &str) {
    let out = obsblock(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    let err = stderr(&out);
    assert!(err.starts_with("obsblock: error:"), "{args:?}: {err}");
    assert!(
        err.contains(needle),
        "{args:?}: expected `{needle}` in {err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
}

/// `obsblock generate ARGS --out DIR/FILE` (ARGS separated by spaces), which must succeed; the
/// file's path.
fn generate_into(dir: &std::path::Path, file: &str, args: &str) -> String {
    let path = dir.join(file).to_string_lossy().into_owned();
    let mut words = vec!["generate"];
    words.extend(args.split_whitespace());
    words.extend_from_slice(&["--out", &path]);
    let out = obsblock(&words);
    assert!(out.status.success(), "{}", stderr(&out));
    path
}

#[test]
fn bad_input_gives_one_clear_message() {
    let dir = std::env::temp_dir().join(format!("obsblock-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    assert_clean_failure(
        &["design", "no-such-scenario"],
        "no scenario file or built-in",
    );
    let malformed = write("malformed.json", "{\"network\": {\"nodes\": 3, ");
    assert_clean_failure(&["design", &malformed], "malformed.json");
    let unknown = write(
        "unknown.json",
        r#"{"network": {"nodes": 3, "directed": false, "edges": [[1, 2], [2, 3]]}, "actuators": [1], "compromised": [3], "colour": "red"}"#,
    );
    assert_clean_failure(&["design", &unknown], "colour");
    let out_of_range = write(
        "range.json",
        r#"{"network": {"nodes": 3, "directed": false, "edges": [[1, 2], [2, 3]]}, "actuators": [1], "compromised": [4]}"#,
    );
    assert_clean_failure(&["check", &out_of_range], "4");
    assert_clean_failure(&["design", "paper", "--mode-index", "0"], "1-based");
    assert_clean_failure(&["design", "paper", "--mode-index", "12"], "out of range");
    assert_clean_failure(&["design", "paper", "--sensors", "4,99"], "out of range");
    // Too few actuators to block at the compromised nodes, and no cutset asked for.
    assert_clean_failure(
        &["design", "paper", "--blocking", "compromised"],
        "actuator",
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A generated network above the sparse threshold: `design` takes the sparse path by default and
/// certifies its gain; `check` takes the sparse engine above the dense limit; the dense-only
/// commands refuse such a network with one message (they used to abort on a 300 GB allocation).
#[test]
fn large_networks_default_to_the_sparse_path_and_dense_commands_refuse_them() {
    let dir = std::env::temp_dir().join(format!("obsblock-cli-large-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let generate = |nodes: &str, file: &str| {
        let args = format!(
            "--family ws --nodes {nodes} --degree 6 --actuators 3 --sensors 0 --compromised 2 --disjoint --seed 7"
        );
        generate_into(&dir, file, &args)
    };
    let medium = generate("5000", "ws5000.edges");
    let out = obsblock(&["design", &medium, "--approach", "state", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(json["engine"]["name"], "sparse");
    assert_eq!(json["blocked_mode"]["index"], 2);
    let engine = &json["engine"];
    assert_eq!(engine["accurate_modes"], 2);
    let residuals = engine["mode_residuals"].as_array().unwrap();
    assert_eq!(
        residuals.len(),
        json["eigenvalues"].as_array().unwrap().len()
    );
    assert!(residuals[..2].iter().all(|r| r.as_f64().unwrap() < 1e-12));
    let certificate = &json["verification"]["state_feedback"];
    assert_eq!(certificate["passed"], true);
    for key in [
        "blocked_residual",
        "adversary_residual",
        "pbh_certificate",
        "max_kept_residual",
    ] {
        let value = certificate[key].as_f64().unwrap();
        assert!(value < 1e-10, "{key} = {value:e}");
    }
    let state = &json["state_feedback"];
    assert_eq!(
        state["F2"].as_array().unwrap().len(),
        3,
        "F2 up to 10^4 nodes"
    );
    assert_eq!(state["factors"]["right"][0].as_array().unwrap().len(), 5000);

    let large = generate("9000", "ws9000.edges");
    assert_clean_failure(
        &["simulate", &large, "--engine", "dense"],
        "above the dense path's limit",
    );
    // Progress lines go to stderr (forced on here: stderr is not a terminal), never to stdout.
    let out = obsblock_with(
        &["simulate", &large, "--t-end", "2", "--json"],
        &[("OBSBLOCK_PROGRESS", "1")],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).starts_with("obsblock:") && stderr(&out).contains("read 9000 nodes"),
        "{}",
        stderr(&out)
    );
    let json: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(json["engine"]["name"], "sparse");
    assert!(json["adversary"]["max_output_difference"].as_f64().unwrap() < 1e-10);
    assert!(
        json["adversary"]["open_loop_output_difference"]
            .as_f64()
            .unwrap()
            > 1e-5
    );
    assert!(json["state_nodes"].as_array().unwrap().len() >= 8);
    assert_clean_failure(
        &["check", &large, "--engine", "dense"],
        "above the dense check's limit",
    );
    let out = obsblock(&["check", &large, "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(json["engine"]["name"], "sparse");
    assert_eq!(
        json["engine"]["chosen_because"],
        "auto: 9000 nodes > 8000, the dense limit"
    );
    assert_eq!(json["eigenvalues"].as_array().unwrap().len(), 10);
    assert_eq!(json["observability_compromised"]["passed"], true);
    assert_clean_failure(&["design", &large, "--path", "dense"], "--path sparse");
    std::fs::remove_dir_all(&dir).ok();
}

/// The sparse LU path refuses a directed network whose factors would cost more than
/// `--lu-flop-limit`, before factoring, and the hint names the flag; within the limit it designs.
#[test]
fn lu_flop_limit_chooses_products_and_refuses_a_mode_by_value_beyond_it() {
    let dir = std::env::temp_dir().join(format!("obsblock-cli-lu-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = generate_into(
        &dir,
        "er300.json",
        "--family er --nodes 300 --degree 6 --directed --connected --actuators 4 --sensors 0 \
         --compromised 2 --disjoint --seed 7",
    );
    let design = |extra: &[&str]| {
        let mut args = vec!["design", &path, "--approach", "state", "--path", "sparse"];
        args.extend_from_slice(extra);
        obsblock(&args)
    };
    // A mode by value needs shift-invert: beyond the limit it is refused before factoring.
    let refuse = [
        "design",
        &path,
        "--approach",
        "state",
        "--path",
        "sparse",
        "--lambda-p",
        "1.5",
        "--lu-flop-limit",
        "1",
    ];
    assert_clean_failure(&refuse, "operations per factorization");
    assert!(stderr(&obsblock(&refuse)).contains("(--lu-flop-limit;"));
    // A mode by index: factored within the limit, by products alone at limit 0, same design.
    let report = |out: std::process::Output| -> Value {
        assert!(out.status.success(), "{}", stderr(&out));
        serde_json::from_str(&stdout(&out)).unwrap()
    };
    let lu = report(design(&["--json"]));
    let products = report(design(&["--lu-flop-limit", "0", "--json"]));
    let solver = |r: &Value| r["engine"]["solver"].as_str().unwrap().to_string();
    assert!(solver(&lu).contains("sparse LU"), "{}", solver(&lu));
    assert!(solver(&products).contains("GMRES"), "{}", solver(&products));
    assert!(
        products["engine"]["work"]["cg_iterations"]
            .as_u64()
            .unwrap()
            > 0
    );
    for r in [&lu, &products] {
        assert_eq!(r["verification"]["state_feedback"]["passed"], true);
    }
    assert_eq!(
        lu["blocked_mode"]["index"],
        products["blocked_mode"]["index"]
    );
    let g = |r: &Value| -> Vec<f64> {
        let g = r["blocked_mode"]["g"].as_array().unwrap();
        g.iter().map(|z| z[0].as_f64().unwrap()).collect()
    };
    let (a, b) = (g(&lu), g(&products));
    let diff = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let size = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(diff <= 1e-9 * size, "g differs by {diff:e} of {size:e}");
    // --solver names the same two paths.
    assert_eq!(
        report(design(&["--solver", "products", "--json"])),
        products
    );
    let forced = report(design(&["--solver", "lu", "--json"]));
    assert_eq!(forced["engine"]["solver"], lu["engine"]["solver"]);
    assert_clean_failure(
        &[
            "design",
            &path,
            "--path",
            "sparse",
            "--solver",
            "products",
            "--lambda-p",
            "1.5",
        ],
        "a mode by value needs the LU path",
    );
    let check = |solver: &str| {
        report(obsblock(&[
            "check", &path, "--engine", "sparse", "--solver", solver, "--json",
        ]))
    };
    let (by_lu, by_products) = (check("lu"), check("products"));
    assert!(
        by_products["engine"]["solver"]
            .as_str()
            .unwrap()
            .contains("by products")
    );
    let values = |r: &Value| -> Vec<f64> {
        let values = r["eigenvalues"].as_array().unwrap();
        values
            .iter()
            .take(3)
            .map(|z| z[0].as_f64().unwrap())
            .collect()
    };
    for (x, y) in values(&by_lu).iter().zip(values(&by_products)) {
        assert!((x - y).abs() <= 1e-10, "{x} vs {y}");
    }
    // A negative limit is bad input.
    assert_clean_failure(
        &["design", &path, "--path", "sparse", "--lu-flop-limit=-1"],
        "at least 0",
    );
    std::fs::remove_dir_all(&dir).ok();
}
