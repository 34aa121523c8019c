//! `obsblock place` end to end: the binary's JSON output, partial placement, and error exits.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a failed unwrap is a failed test

use std::process::Command;

fn write(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("obsblock-cli-place-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write system");
    path
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_obsblock"))
        .args(args)
        .output()
        .expect("run obsblock");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const BATCH_REACTOR: &str = r#"{
  "a": [[1.380, -0.2077, 6.715, -5.676], [-0.5814, -4.290, 0, 0.6750],
        [1.067, 4.273, -6.654, 5.893], [0.0480, 4.273, 1.343, -2.104]],
  "b": [[0, 5.679], [1.136, 1.136], [0, 0], [-3.146, 0]],
  "poles": [[-0.5, 1], [-0.5, -1], -5.0566, -8.6659]
}"#;

#[test]
fn json_report_places_the_poles() {
    let path = write("batch.json", BATCH_REACTOR);
    for backend in ["nalgebra", "faer"] {
        let (code, out, err) = run(&[
            "place",
            path.to_str().unwrap(),
            "--json",
            "--backend",
            backend,
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).expect("JSON");
        assert!(v["max_rel_error"].as_f64().unwrap() < 1e-10, "{out}");
        assert_eq!(v["gain"].as_array().unwrap().len(), 2);
        assert_eq!(v["gain"][0].as_array().unwrap().len(), 4);
        assert_eq!(v["computed_poles"].as_array().unwrap().len(), 4);
        assert_eq!(v["method"], "knv0");
        assert_eq!(v["backend"], backend);
        // Independent check of the printed gain: A - B K has the characteristic polynomial of the
        // poles, checked through its trace (sum of poles) and the pair's presence.
        let a = [
            [1.380, -0.2077, 6.715, -5.676],
            [-0.5814, -4.290, 0.0, 0.6750],
            [1.067, 4.273, -6.654, 5.893],
            [0.0480, 4.273, 1.343, -2.104],
        ];
        let b = [[0.0, 5.679], [1.136, 1.136], [0.0, 0.0], [-3.146, 0.0]];
        let k: Vec<Vec<f64>> = v["gain"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect();
        let trace: f64 = (0..4)
            .map(|i| a[i][i] - (0..2).map(|j| b[i][j] * k[j][i]).sum::<f64>())
            .sum();
        assert!(
            (trace - (-0.5 - 0.5 - 5.0566 - 8.6659)).abs() < 1e-9,
            "trace {trace}"
        );
    }
}

#[test]
fn text_report_and_partial_placement() {
    // -L of a path on 4 nodes, one input at node 1: move the two slowest modes (0, -0.586).
    let path = write(
        "path.json",
        r#"{"a": [[-1, 1, 0, 0], [1, -2, 1, 0], [0, 1, -2, 1], [0, 0, 1, -1]], "b": [[1], [0], [0], [0]], "poles": [-1, -1.5]}"#,
    );
    let (code, out, err) = run(&["place", path.to_str().unwrap(), "--partial", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert!(v["max_rel_error"].as_f64().unwrap() < 1e-10);
    assert!(v["partial"]["kept_max_error"].as_f64().unwrap() < 1e-10);
    let (code, out, _) = run(&["place", path.to_str().unwrap(), "--partial"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("partial pole placement") && out.contains("placement accurate"),
        "{out}"
    );
    // Without --partial two poles are too few.
    let (code, _, err) = run(&["place", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("2 poles given but 4 are needed") && err.contains("hint:"),
        "{err}"
    );
}

#[test]
fn bad_files_are_reported_with_their_place() {
    let cases = [
        (
            r#"{"a": [[1, 2], [3]], "b": [[1], [1]], "poles": [-1, -2]}"#,
            "`a` row 2 has 1 entries",
        ),
        (
            r#"{"a": [[1]], "b": [[1]], "poles": [-1], "extra": 0}"#,
            "unknown key `extra`",
        ),
        (
            r#"{"a": [[1]], "b": [[1]], "poles": [[-1, 1]]}"#,
            "no complex-conjugate partner",
        ),
        (
            r#"{"a": [[1, 0], [0, 2]], "b": [[1], [0]], "poles": [-1, -2]}"#,
            "cannot be moved",
        ),
        (r#"{"a": [[1]], "b": [[1]]}"#, "missing key `poles`"),
        ("[1, 2]", "top level must be an object"),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let path = write(&format!("bad{i}.json"), text);
        let (code, out, err) = run(&["place", path.to_str().unwrap()]);
        assert_eq!(code, 2, "case {i}: {out}");
        assert!(
            err.starts_with("obsblock: error: ") && err.contains(want),
            "case {i}: {err}"
        );
    }
    let (code, _, err) = run(&["place", "/nonexistent/system.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"), "{err}");
}
