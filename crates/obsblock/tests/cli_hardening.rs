//! Hostile inputs from the hardening campaign (issue 18): each answers with exit 2 and one
//! message in the user's terms, quickly, never with a panic, an abort, a NaN or a design its own
//! certificate refutes.

#![allow(clippy::unwrap_used)]

mod common;

use common::{obsblock, stderr, stdout};

fn write(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join("obsblock-hardening-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// Exit 2 with the message on stderr, no panic; returns stderr.
fn refused(args: &[&str]) -> String {
    let out = obsblock(args);
    let err = stderr(&out);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: {err}{}",
        stdout(&out)
    );
    assert!(err.starts_with("obsblock: error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn a_lambda_p_far_outside_the_spectrum_is_refused_on_both_engines() {
    // Once: a panic in the sparse engine's Krylov basis (|lambda_p| >= 1e5), and on a directed
    // path an uncertified "blocked" value 0.887 that is no eigenvalue of L.
    let two = write(
        "two.json",
        r#"{"network":{"nodes":2,"edges":[[1,2]]},"actuators":[1],"compromised":[2],"design":{"lambda_p":1e5}}"#,
    );
    let path = write(
        "directed-path.json",
        r#"{"network":{"nodes":6,"directed":true,"edges":[[1,2],[2,3],[3,4],[4,5],[5,6]]},"actuators":[1,2],"compromised":[6]}"#,
    );
    for engine in ["sparse", "dense"] {
        let err = refused(&["design", &two, "--path", engine]);
        assert!(
            err.contains("lambda_p = 100000 is far from every eigenvalue"),
            "{err}"
        );
        let err = refused(&["design", &path, "--path", engine, "--lambda-p", "1e15"]);
        assert!(err.contains("lambda_p = 1e15"), "{err}");
        assert!(
            err.contains("hint: give a value near an eigenvalue"),
            "{err}"
        );
    }
}

#[test]
fn non_finite_lambda_p_is_refused() {
    for value in ["inf", "1e400", "-inf"] {
        let err = refused(&["design", "paper", &format!("--lambda-p={value}")]);
        assert!(
            err.contains(&format!("'{value}' is not a finite number")),
            "{value}: {err}"
        );
    }
    let err = refused(&["design", "paper", "--lambda-p=nan"]);
    assert!(err.contains("'nan' is not a number"), "{err}");
    // Under --json a flag that does not parse is an error object too.
    let out = obsblock(&["design", "paper", "--lambda-p=1e400", "--json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(json["error"]["kind"], "bad_input");
    assert!(
        json["error"]["message"]
            .as_str()
            .unwrap()
            .contains("--lambda-p"),
        "{json}"
    );
}

#[test]
fn node_counts_far_above_the_edges_are_refused_before_allocating() {
    // 49 bytes declaring 4e9 nodes once aborted asking for 32 GB.
    let huge = write(
        "huge.edges",
        "nodes 4000000000\nactuators 1\ncompromised 2\nedges\n1 2\n2 3\n",
    );
    for command in ["check", "design"] {
        let err = refused(&[command, &huge]);
        assert!(err.contains("4000000000 nodes but only 2 edge(s)"), "{err}");
        assert_eq!(err.matches("huge.edges").count(), 1, "the path once: {err}");
    }
    // An edgeless network: once NaN in check, and a hang at 7999 nodes.
    for n in [2, 7999] {
        let file = write(
            &format!("edgeless-{n}.json"),
            &format!(
                r#"{{"network":{{"nodes":{n},"edges":[]}},"actuators":[1],"compromised":[2]}}"#
            ),
        );
        let err = refused(&["check", &file]);
        assert!(
            err.contains("would be in no edge") && !err.contains("NaN"),
            "{err}"
        );
    }
}

#[test]
fn huge_entries_get_a_short_message_on_both_backends() {
    // nalgebra's SVD once panicked on this system ("Singular value was NaN"), and the message
    // printed the mode 1e200 with 200 digits.
    let system = write(
        "huge-system.json",
        r#"{"a":[[1e200,0],[0,1]],"b":[[1],[1]],"poles":[-1,-2]}"#,
    );
    for backend in ["nalgebra", "faer"] {
        let err = refused(&["place", &system, "--backend", backend]);
        assert!(err.contains("the mode at 1e200 cannot be moved"), "{err}");
        assert!(!err.contains("00000000"), "{err}");
    }
}

#[test]
fn generating_more_than_the_memory_holds_is_refused() {
    if std::fs::read_to_string("/proc/meminfo").is_err() {
        return;
    }
    let err = refused(&["generate", "--family", "ring", "--nodes", "4000000000"]);
    assert!(err.contains("GiB to generate"), "{err}");
}

#[test]
fn ninety_eight_local_observers_design_without_the_hour_long_separation_spectrum() {
    // A 100-node ring with 98 actuators once ran past 90 s: the separation check took the dense
    // spectrum of the 9900-state [x; e_1; ...; e_98]. It is skipped above its limit, and said so.
    let n = 100;
    let edges: Vec<String> = (1..=n).map(|k| format!("[{k},{}]", k % n + 1)).collect();
    let actuators: Vec<String> = (1..=98).map(|k| k.to_string()).collect();
    let file = write(
        "ring-98-actuators.json",
        &format!(
            r#"{{"network":{{"nodes":{n},"edges":[{}]}},"actuators":[{}],"sensors":[1,50],"compromised":[99,100]}}"#,
            edges.join(","),
            actuators.join(",")
        ),
    );
    let out = obsblock(&["design", &file, "--approach", "distributed"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("skipped: 9900 states is above its limit of 1500"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn actuators_and_compromised_nodes_in_different_components_get_a_reason() {
    // Once "linear algebra failed: complex SVD: the matrix is empty" (an empty cutset).
    let file = write(
        "two-components.json",
        r#"{"network":{"nodes":4,"edges":[[1,2],[3,4,2]]},"actuators":[1],"compromised":[4]}"#,
    );
    for engine in ["dense", "sparse"] {
        let err = refused(&["design", &file, "--path", engine]);
        assert!(
            err.contains("no path leads from an actuator to a compromised node"),
            "{err}"
        );
        assert!(!err.contains("matrix is empty"), "{err}");
    }
}

/// A ring of `n` nodes with actuators 1, 2, 3, sensors 1 and `n / 2`, compromised `n / 2 + 1`.
fn ring(name: &str, n: usize) -> String {
    let edges: Vec<String> = (1..=n).map(|k| format!("[{k},{}]", k % n + 1)).collect();
    write(
        name,
        &format!(
            r#"{{"network":{{"nodes":{n},"edges":[{}]}},"actuators":[1,2,3],"sensors":[1,{}],"compromised":[{}]}}"#,
            edges.join(","),
            n / 2,
            n / 2 + 1
        ),
    )
}

#[test]
fn dense_runs_estimated_above_the_budget_are_refused_before_they_start() {
    // A connected 7999-node check once ran for minutes: its eigendecomposition is estimated
    // (9 n^3 = 4.6e12 operations, above the default 2e12) and refused with the flag to raise
    // when the dense engine is asked for (`auto` takes the sparse engine instead).
    let file = ring("ring-7999.json", 7999);
    let start = std::time::Instant::now();
    let err = refused(&["check", &file, "--engine", "dense"]);
    assert!(
        err.contains("the check of 7999 nodes (a dense eigendecomposition) would take about 4.6e12 operations (about 132 s on 2 cores), above the limit of 2e12"),
        "{err}"
    );
    assert!(
        err.contains("hint: a dense operation limit of 5e12 (--dense-flop-limit"),
        "{err}"
    );
    let err = refused(&["design", &file, "--path", "dense", "--approach", "state"]);
    assert!(
        err.contains("the dense design of 7999 nodes would take about"),
        "{err}"
    );
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
    let out = obsblock(&["check", &file, "--engine", "dense", "--json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(json["error"]["kind"], "too_costly");
    for bad in ["0", "-1"] {
        let err = refused(&["check", "paper", &format!("--dense-flop-limit={bad}")]);
        assert!(
            err.contains("the dense operation limit must be a positive number"),
            "{err}"
        );
    }
    for bad in ["nan", "inf"] {
        let err = refused(&["check", "paper", &format!("--dense-flop-limit={bad}")]);
        assert!(err.contains("--dense-flop-limit"), "{err}");
    }
    // The budget is what refuses: a limit of 1e3 refuses even the paper's 11 nodes.
    let err = refused(&["design", "paper", "--dense-flop-limit", "1e3"]);
    assert!(err.contains("the dense design of 11 nodes"), "{err}");
}

#[test]
fn local_observers_test_observability_by_modes_on_large_networks() {
    // Each local observer's PBH test once took one SVD per mode (O(n^4)): a 400-node design with
    // three distributed observers ran 73 s. Above 200 nodes the eigenvectors decide (O(n^3)).
    let file = ring("ring-400.json", 400);
    let start = std::time::Instant::now();
    let out = obsblock(&["design", &file, "--approach", "distributed", "--json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    // One node and its two ring neighbours see every eigenspace of the ring (each at most
    // double), so the local observers exist.
    assert_eq!(json["distributed"]["status"], "ok", "{}", stderr(&out));
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
}

#[test]
fn broken_files_are_named_once_in_the_users_terms() {
    // Messages once printed the path twice ("x.json: x.json: ..."), serde's struct names,
    // Rust escapes and 0-based positions. Every kind of broken file, through every command.
    let files = [
        (
            "syntax.json",
            r#"{"network": {"nodes": 3, "edges": [[1, 2], [2, 3]]"#,
        ),
        (
            "type.json",
            r#"{"network": {"nodes": "three", "edges": []}, "actuators": [1], "compromised": [3]}"#,
        ),
        (
            "range.json",
            r#"{"network": {"nodes": 3, "edges": [[1, 2], [2, 9]]}, "actuators": [1], "compromised": [3]}"#,
        ),
        (
            "twice.json",
            r#"{"network": {"nodes": 3, "edges": [[1, 2], [2, 3]]}, "actuators": [1, 1], "compromised": [3]}"#,
        ),
        (
            "unknown.json",
            r#"{"network": {"nodes": 3, "edges": [[1, 2], [2, 3]]}, "actuators": [1], "compromised": [3], "colour": 1}"#,
        ),
        ("array.json", "[1, 2, 3]"),
        ("empty.json", ""),
        ("bad.edges", "nodes 3\n1 2\n2 x\n"),
        (
            "bom.edges",
            "\u{feff}nodes 3\n1 2\n2 3\nactuators 1\ncompromised 9\n",
        ),
    ];
    let missing = std::env::temp_dir().join("obsblock-hardening-tests/missing.json");
    let mut paths: Vec<String> = files.iter().map(|(name, text)| write(name, text)).collect();
    paths.push(missing.to_str().unwrap().to_string());
    for path in &paths {
        let name = std::path::Path::new(path)
            .file_name()
            .unwrap()
            .to_str()
            .unwrap();
        for command in ["check", "design", "simulate"] {
            let err = refused(&[command, path]);
            assert_eq!(
                err.matches(name).count(),
                1,
                "{command} {name}: the path once: {err}"
            );
            for leak in ["Raw", "Some(", "\\u{", "Ok(", "Err(", "[0]", "struct "] {
                assert!(!err.contains(leak), "{command} {name}: `{leak}` in {err}");
            }
        }
    }
}

#[test]
fn a_repeated_eigenvalue_is_refused_alike_by_both_engines() {
    // Lanczos from one start vector sees each eigenvalue of the ring once; the sparse engine
    // once failed later with "P (L - lambda_p I) P is not positive definite". Both engines now
    // say the dense engine's words: the mode is not simple.
    let file = ring("ring-101.json", 101);
    let words = |engine: &str| {
        let err = refused(&[
            "design",
            &file,
            "--path",
            engine,
            "--approach",
            "state",
            "--mode-index",
            "2",
        ]);
        assert!(
            err.contains("lambda_p = 0.00386881 is not a simple eigenvalue to working precision"),
            "{engine}: {err}"
        );
        assert!(err.contains("tolerance 4.000e-8"), "{engine}: {err}");
    };
    words("dense");
    words("sparse");
}
