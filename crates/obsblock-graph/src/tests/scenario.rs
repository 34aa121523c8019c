//! Scenario files: the required shape, built-ins, round trips, and the error text of malformed files.

use std::collections::BTreeMap;

use super::{PAPER_EDGES, paper_network, random_network};
use crate::generate::{RoleOverlap, random_roles};
use crate::{
    Blocking, C64, DesignSpec, ModeChoice, Rng, Roles, Scenario, ScenarioError, SimulationSpec,
};

const MINIMAL: &str = r#"{"network": {"nodes": 3, "directed": false, "edges": [[1, 2], [2, 3, 0.5]]},
  "actuators": [1], "sensors": [2], "compromised": [3],
  "design": {"lambda_p": 0.5, "lambda_d": [0, [1, 2], [1, -2]], "observer_poles": [-1, -2, [-3, 0]]}}"#;

fn error_text(json: &str) -> String {
    Scenario::from_json_str(json).unwrap_err().to_string()
}

#[test]
fn required_shape_is_accepted() {
    let s = Scenario::from_json_str(MINIMAL).unwrap();
    assert_eq!(s.network().node_count(), 3);
    assert_eq!(s.network().arc_weight(2, 1), Some(0.5));
    assert_eq!(s.network().arc_weight(0, 1), Some(1.0));
    assert_eq!(s.roles().actuators(), &[0]);
    assert_eq!(
        s.design().mode,
        Some(ModeChoice::Eigenvalue(C64::new(0.5, 0.0)))
    );
    assert_eq!(
        s.design().lambda_d.as_deref(),
        Some(&[C64::new(0.0, 0.0), C64::new(1.0, 2.0), C64::new(1.0, -2.0)][..])
    );
    assert_eq!(s.design().observer_poles.as_ref().map(Vec::len), Some(3));
    assert_eq!(s.design().blocking, Blocking::Auto);
    assert!(s.simulation().is_none() && s.name().is_none());
}

#[test]
fn builtins_match_the_paper() {
    assert_eq!(
        Scenario::builtin_names(),
        vec!["paper", "paper-observer", "paper-distributed"]
    );
    let paper = Scenario::builtin("paper").unwrap();
    assert_eq!(paper.network(), &paper_network());
    assert_eq!(paper.roles().actuators(), &[0, 1]);
    assert_eq!(paper.roles().sensors(), &[3, 4, 5, 6, 7]);
    assert_eq!(paper.roles().compromised(), &[6, 8, 9, 10]);
    assert_eq!(
        paper.design().mode,
        Some(ModeChoice::Eigenvalue(C64::new(0.1983, 0.0)))
    );
    let ld: Vec<f64> = paper
        .design()
        .lambda_d
        .as_ref()
        .unwrap()
        .iter()
        .map(|z| z.re)
        .collect();
    assert_eq!(ld, vec![0.0, 0.1983, 0.6616, 0.8536, 1.2169]);
    let observer = Scenario::builtin("paper-observer").unwrap();
    assert_eq!(observer.roles().sensors(), &[5, 6, 7]);
    let poles: Vec<f64> = observer
        .design()
        .observer_poles
        .as_ref()
        .unwrap()
        .iter()
        .map(|z| z.re)
        .collect();
    assert_eq!(poles, (1..=11).map(|k| -f64::from(k)).collect::<Vec<_>>());
    let distributed = Scenario::builtin("paper-distributed").unwrap();
    let local = distributed.design().local_sensors.as_ref().unwrap();
    assert_eq!(local, &BTreeMap::from([(0, vec![0, 3]), (1, vec![1, 2])]));
    assert!(Scenario::builtin("nope").is_none());
}

#[test]
fn shipped_paper_network_has_the_published_edges() {
    let paper = Scenario::builtin("paper").unwrap();
    let pairs: Vec<(usize, usize)> = paper
        .network()
        .edges()
        .iter()
        .map(|e| (e.from + 1, e.to + 1))
        .collect();
    assert_eq!(pairs, PAPER_EDGES);
    assert!(paper.network().edges().iter().all(|e| e.weight == 1.0));
}

fn full_scenario() -> Scenario {
    let s = Scenario::builtin("paper")
        .unwrap()
        .with_name("full \"quoted\" name")
        .with_description("line\nbreak");
    let design = DesignSpec {
        mode: Some(ModeChoice::Index(1)),
        block: None,
        lambda_d: Some(vec![
            C64::new(0.0, 0.0),
            C64::new(0.25, 1e-7),
            C64::new(0.25, -1e-7),
        ]),
        observer_poles: Some(
            (1..=11)
                .map(|k| C64::new(-0.1 * f64::from(k), 0.0))
                .collect(),
        ),
        local_sensors: Some(BTreeMap::from([(0, vec![0, 3]), (1, vec![2])])),
        blocking: Blocking::Cutset,
    };
    let sim = SimulationSpec {
        t_end: Some(12.5),
        dt: Some(1e-3),
        x0: Some((0..11).map(|k| f64::from(k) / 3.0).collect()),
    };
    s.with_design(design).unwrap().with_simulation(sim).unwrap()
}

/// The paper's network asked to block two real modes and a complex value (a pair).
fn several_modes() -> Scenario {
    let design = DesignSpec {
        block: Some(vec![
            C64::new(0.1983, 0.0),
            C64::new(0.5, 0.25),
            C64::new(3.0, 0.0),
        ]),
        ..DesignSpec::default()
    };
    Scenario::builtin("paper")
        .unwrap()
        .with_design(design)
        .unwrap()
}

#[test]
fn several_modes_are_one_list_exclusive_with_one_mode() {
    let paper = Scenario::builtin("paper")
        .unwrap()
        .with_design(DesignSpec::default())
        .unwrap()
        .to_json_string_pretty();
    let body = paper.trim_end().strip_suffix('}').unwrap().trim_end();
    let with = |design: &str| format!("{body},\n  \"design\": {{{design}}}\n}}");
    let s = Scenario::from_json_str(&with("\"block\": [0.2, [0.5, 1]]")).unwrap();
    let block = s.design().block.clone().unwrap();
    assert_eq!(block, vec![C64::new(0.2, 0.0), C64::new(0.5, 1.0)]);
    for (design, want) in [
        ("\"block\": []", "design.block: empty"),
        ("\"block\": [0.2], \"mode_index\": 2", "not both"),
        (
            "\"block\": [0.2, [1e300, 1e300]], \"lambda_d\": []",
            "design.lambda_d: empty",
        ),
    ] {
        let e = Scenario::from_json_str(&with(design))
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{design}: {e}");
    }
}

#[test]
fn json_round_trip_is_exact() {
    for s in [
        full_scenario(),
        several_modes(),
        Scenario::builtin("paper-distributed").unwrap(),
        Scenario::from_json_str(MINIMAL).unwrap(),
    ] {
        let text = s.to_json_string_pretty();
        let back = Scenario::from_json_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(back, s);
        assert_eq!(back.to_json_string_pretty(), text);
    }
}

#[test]
fn json_errors_speak_of_the_file_not_of_rust_types() {
    for (text, want) in [
        (
            "\"x\"",
            "invalid type: string \"x\", expected a scenario object",
        ),
        (
            r#"{"network": [], "actuators": [1], "compromised": [1]}"#,
            "expected a network object",
        ),
        ("[1, 2, 3]", "the top level: a scenario is a JSON object"),
        (
            r#"{"network": {"nodes": -3, "edges": []}, "actuators": [1], "compromised": [1]}"#,
            "expected a whole number >= 0",
        ),
    ] {
        let e = Scenario::from_json_str(text).unwrap_err().to_string();
        assert!(e.contains(want), "{text}: {e}");
        assert!(
            !e.contains("Raw") && !e.contains("u64") && !e.contains("elements"),
            "{e}"
        );
    }
}

#[test]
fn a_byte_order_mark_is_not_content() {
    // Inside a line it is named, not escaped.
    let e =
        Scenario::from_edge_list_str("nodes 2\n\u{feff}actuators 1\ncompromised 2\nedges\n1 2\n")
            .unwrap_err()
            .to_string();
    assert!(e.contains("unknown header line `<U+FEFF>actuators`"), "{e}");
    let json = "\u{feff}{\"network\": {\"nodes\": 2, \"edges\": [[1, 2]]}, \"actuators\": [1], \"compromised\": [2]}";
    let list = "\u{feff}nodes 2\nactuators 1\ncompromised 2\nedges\n1 2\n";
    let a = Scenario::from_json_str(json).unwrap();
    assert_eq!(Scenario::from_str_any(json).unwrap(), a);
    assert_eq!(Scenario::from_edge_list_str(list).unwrap(), a);
    assert_eq!(Scenario::from_str_any(list).unwrap(), a);
}

#[test]
fn a_node_count_far_above_the_edges_is_refused_before_allocating() {
    // 4e9 nodes and two edges: no 32 GB of per-node arrays, a message instead.
    let json = r#"{"network": {"nodes": 4000000000, "edges": [[1, 2], [2, 3]]}, "actuators": [1], "compromised": [3]}"#;
    let e = Scenario::from_json_str(json).unwrap_err().to_string();
    assert!(
        e.starts_with("network.nodes: 4000000000 nodes but only 2 edge(s)"),
        "{e}"
    );
    let list = "nodes 150000000\nactuators 1\ncompromised 2\nedges\n1 2\n";
    let e = Scenario::from_edge_list_str(list).unwrap_err().to_string();
    assert!(e.contains("150000000 nodes but only 1 edge(s)"), "{e}");
    let e = Scenario::from_json_str(
        r#"{"network": {"nodes": 2, "edges": []}, "actuators": [1], "compromised": [2]}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("at least 2 nodes would be in no edge"), "{e}");
    // One node without edges, and a few isolated nodes, are fine.
    assert!(
        Scenario::from_json_str(
            r#"{"network": {"nodes": 1, "edges": []}, "actuators": [1], "compromised": [1]}"#
        )
        .is_ok()
    );
}

#[test]
fn random_scenarios_round_trip_in_both_formats() {
    for seed in 0..40 {
        let n = 4 + seed as usize % 20;
        // A scenario needs at most 2 * edges + 1 nodes: redraw the sparsest networks.
        let net = (0..)
            .map(|k| random_network(100 * seed + k, n, 0.3, seed % 2 == 0))
            .find(|net| net.node_count() <= 2 * net.edge_count() + 1)
            .unwrap();
        let mut rng = Rng::seed_from_u64(seed);
        let roles = random_roles(&mut rng, &net, 2, 2, 2, RoleOverlap::SensorsAnywhere).unwrap();
        let s = Scenario::new(net, roles)
            .unwrap()
            .with_name(format!("random {seed}"));
        let json = Scenario::from_json_str(&s.to_json_string_pretty()).unwrap();
        assert_eq!(json, s, "seed {seed} (json)");
        let edges = Scenario::from_edge_list_str(&s.to_edge_list_string()).unwrap();
        assert_eq!(edges, s, "seed {seed} (edge list)");
        assert_eq!(Scenario::from_str_any(&s.to_edge_list_string()).unwrap(), s);
    }
}

#[test]
fn save_and_load_use_the_file_system() {
    let dir = std::env::temp_dir().join(format!("obsblock-graph-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = full_scenario();
    let json = dir.join("s.json");
    s.save(&json).unwrap();
    assert_eq!(Scenario::load(&json).unwrap(), s);
    let edges = dir.join("s.edges");
    s.save_edge_list(&edges).unwrap();
    let back = Scenario::load(&edges).unwrap();
    assert_eq!(back.network(), s.network());
    assert_eq!(back.roles(), s.roles());
    let missing = dir.join("missing.json");
    let err = Scenario::load(&missing).unwrap_err();
    assert!(matches!(err, ScenarioError::Io { .. }));
    assert!(err.to_string().starts_with(&missing.display().to_string()));
    std::fs::write(&json, "").unwrap();
    let err = Scenario::load(&json).unwrap_err().to_string();
    assert!(
        err.starts_with(&format!("{}: EOF while parsing a value", json.display())),
        "{err}"
    );
    let other = dir.join("s.txt");
    std::fs::write(&other, s.to_edge_list_string()).unwrap();
    assert_eq!(Scenario::load(&other).unwrap().network(), s.network());
    std::fs::write(&json, "{\"network\": 3}").unwrap();
    let err = Scenario::load(&json).unwrap_err().to_string();
    assert!(
        err.starts_with(&format!("{}: invalid type", json.display())),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn syntax_and_shape_errors_name_line_and_column() {
    let err = error_text(
        "{\"network\": {\"nodes\": 3,\n \"edges\": [[1, 2]], \"colour\": 1}, \"actuators\": [1], \"compromised\": [3]}",
    );
    assert!(
        err.starts_with(
            "unknown field `colour`, expected one of `nodes`, `directed`, `edges` at line 2"
        ),
        "{err}"
    );
    let err = error_text(
        "{\"network\": {\"nodes\": 3, \"edges\": [[1]]}, \"actuators\": [1], \"compromised\": [3]}",
    );
    assert!(
        err.starts_with("invalid length 1, expected an edge [from, to] or [from, to, weight]"),
        "{err}"
    );
    let err = error_text(
        "{\"network\": {\"nodes\": 3, \"edges\": [[1, 2, 1, 4]]}, \"actuators\": [1], \"compromised\": [3]}",
    );
    assert!(
        err.starts_with("invalid length 4, expected an edge"),
        "{err}"
    );
    let err = error_text(
        "{\"network\": {\"nodes\": 3, \"edges\": [[1, -2]]}, \"actuators\": [1], \"compromised\": [3]}",
    );
    assert!(
        err.starts_with("invalid value: integer `-2`, expected a whole number >= 0 at line 1"),
        "{err}"
    );
    let err = error_text("{\"network\": {\"nodes\": 3, \"edges\": []}, \"actuators\": [1]}");
    assert!(err.starts_with("missing field `compromised`"), "{err}");
    let err = error_text(&MINIMAL.replace("\"lambda_p\"", "\"lambda_q\""));
    assert!(err.starts_with("unknown field `lambda_q`"), "{err}");
    let err = error_text(&MINIMAL.replace("[1, -2]", "[1, -2, 3]"));
    assert!(
        err.starts_with("invalid length 3, expected a number or a complex number [re, im]"),
        "{err}"
    );
    let err = error_text(&MINIMAL.replace("\"actuators\"", "\"sensors\": [1], \"actuators\""));
    assert!(err.starts_with("duplicate field `sensors`"), "{err}");
    let err = error_text(&MINIMAL.replace("}}", "}"));
    assert!(
        err.contains("EOF while parsing an object at line 3"),
        "{err}"
    );
}

#[test]
fn semantic_errors_name_the_field() {
    let cases: [(&str, &str, &str); 18] = [
        (
            "\"nodes\": 3",
            "\"nodes\": 0",
            "network.nodes: a network needs at least one node",
        ),
        (
            "[2, 3, 0.5]",
            "[2, 4, 0.5]",
            "network.edges, edge 2: node 4 is out of range 1..=3",
        ),
        (
            "[2, 3, 0.5]",
            "[2, 3, 0]",
            "network.edges, edge 2 (2 -> 3): weight 0 is not a finite number > 0",
        ),
        (
            "[2, 3, 0.5]",
            "[2, 3, -1e300]",
            "network.edges, edge 2 (2 -> 3): weight -1e300 is not a finite number > 0",
        ),
        (
            // Finite, but ||L|| would overflow in the decompositions ("did not converge").
            "[2, 3, 0.5]",
            "[2, 3, 1e308]",
            "network.edges, edge 2 (2 -> 3): weight 1e308 is outside [1e-150, 1e150]",
        ),
        (
            "[2, 3, 0.5]",
            "[3, 3]",
            "network.edges, edge 2: self-loop at node 3",
        ),
        (
            "[2, 3, 0.5]",
            "[2, 1]",
            "network.edges, edge 2 repeats edge 1 (between nodes 2 and 1); give each edge once",
        ),
        (
            "\"actuators\": [1]",
            "\"actuators\": [1, 0]",
            "actuators, entry 2: node 0 is out of range 1..=3",
        ),
        (
            "\"actuators\": [1]",
            "\"actuators\": []",
            "actuators: the set is empty",
        ),
        (
            "\"sensors\": [2]",
            "\"sensors\": [2, 2]",
            "sensors, entry 2: node 2 is already listed as entry 1",
        ),
        (
            "\"compromised\": [3]",
            "\"compromised\": [4]",
            "compromised, entry 1: node 4 is out of range 1..=3",
        ),
        (
            "\"lambda_p\": 0.5",
            "\"lambda_p\": 0.5, \"mode_index\": 2",
            "design: give lambda_p or mode_index, not both",
        ),
        (
            "\"lambda_p\": 0.5",
            "\"mode_index\": 4",
            "design.mode_index: 4 is out of range 1..=3",
        ),
        (
            "[-1, -2, [-3, 0]]",
            "[-1, -2]",
            "design.observer_poles: 2 poles given for 3 nodes; give one pole per node",
        ),
        (
            "\"lambda_p\": 0.5",
            "\"local_sensors\": {\"2\": [1]}",
            "design.local_sensors.\"2\": node 2 is not an actuation node",
        ),
        (
            "\"lambda_p\": 0.5",
            "\"local_sensors\": {\"x\": [1]}",
            "design.local_sensors.\"x\": the key must be a 1-based",
        ),
        (
            "\"lambda_p\": 0.5",
            "\"local_sensors\": {\"1\": [1, 5]}",
            "design.local_sensors.\"1\", entry 2: node 5 is out of range 1..=3",
        ),
        (
            "\"lambda_p\": 0.5",
            "\"local_sensors\": {\"1\": [1], \"01\": [2]}",
            "design.local_sensors.\"01\": node 1 is already given as \"1\"",
        ),
    ];
    for (from, to, expected) in cases {
        let json = MINIMAL.replacen(from, to, 1);
        assert_ne!(json, MINIMAL, "case {to} did not apply");
        let err = error_text(&json);
        assert!(
            err.starts_with(expected),
            "{to}: got {err:?}, expected {expected:?}"
        );
    }
    let sim =
        |body: &str| error_text(&MINIMAL.replace("}}", &format!("}}, \"simulation\": {body}}}")));
    assert!(sim("{\"t_end\": -1}").starts_with("simulation.t_end: -1 is not a finite number > 0"));
    assert!(
        sim("{\"t_end\": 1, \"dt\": 2}").starts_with("simulation.dt: step 2 exceeds t_end = 1")
    );
    assert!(sim("{\"x0\": [1, 2]}").starts_with("simulation.x0: 2 entries for 3 nodes"));
    assert!(sim("{\"t_end\": 1, \"steps\": 2}").starts_with("unknown field `steps`"));
    assert!(
        Scenario::from_json_str(&MINIMAL.replace(
            "}}",
            "}, \"simulation\": {\"t_end\": 2, \"dt\": 0.5, \"x0\": [1, 0, 0]}}"
        ))
        .is_ok()
    );
}

#[test]
fn edge_list_errors_name_the_line() {
    let good = "nodes 3\nactuators 1\ncompromised 3\nedges\n1 2\n2 3 0.5\n";
    // A network error names the line of its edge, with blank and comment lines counted.
    let spaced = "nodes 3\nactuators 1\ncompromised 3\nedges\n1 2\n\n# c\n2 3\n  # d\n2 1\n";
    let e = Scenario::from_edge_list_str(spaced)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("line 10: edge 3 repeats edge 1"), "{e}");
    let s = Scenario::from_edge_list_str(good).unwrap();
    assert_eq!(s.network().arc_weight(1, 2), Some(0.5));
    assert!(!s.network().is_directed());
    assert!(s.roles().sensors().is_empty());
    let cases = [
        ("2 3 0.5", "2 4", "line 6: node 4 is out of range 1..=3"),
        ("2 3 0.5", "2 x", "line 6: `x` is not a node id"),
        (
            "2 3 0.5",
            "2 3 0.5 9",
            "line 6: an edge line is `from to [weight]`; extra words found",
        ),
        (
            "2 3 0.5",
            "2 3 -1",
            "line 6: edge 2 (2 -> 3): weight -1 is not a finite number > 0",
        ),
        ("2 3 0.5", "2 1", "line 6: edge 2 repeats edge 1"),
        (
            "nodes 3",
            "nodes three",
            "line 1: nodes `three`: expected a count",
        ),
        (
            "actuators 1",
            "actuators 1 7",
            "line 2: actuators: node 7 is out of range 1..=3",
        ),
        (
            "actuators 1",
            "actuators 1 1",
            "line 2: actuators, entry 2: node 1 is already listed as entry 1",
        ),
        (
            "actuators 1",
            "actors 1",
            "line 2: unknown header line `actors`",
        ),
        (
            "compromised 3\n",
            "",
            "line 1: missing header line `compromised ...`",
        ),
        (
            "edges\n",
            "",
            "line 4: expected the line `edges` before the first edge line",
        ),
        (
            "edges\n1 2\n2 3 0.5\n",
            "",
            "line 3: missing the line `edges`",
        ),
    ];
    for (from, to, expected) in cases {
        let text = good.replacen(from, to, 1);
        let err = Scenario::from_edge_list_str(&text).unwrap_err().to_string();
        assert!(
            err.starts_with(expected),
            "{to:?}: got {err:?}, expected {expected:?}"
        );
    }
    // Comments, blank lines and free text with '#'.
    let s = Scenario::from_edge_list_str("# c\nname net #1\n\nnodes 2 # two\ndirected true\nactuators 1\ncompromised 2\nedges\n\n1 2 # arc\n").unwrap();
    assert_eq!(s.name(), Some("net #1"));
    assert!(s.network().is_directed());
}

#[test]
fn built_scenarios_are_checked() {
    let net = paper_network();
    let small = Roles::for_node_count(3, &[0], &[], &[2]).unwrap();
    assert!(
        Scenario::new(net.clone(), small)
            .unwrap_err()
            .to_string()
            .contains("roles are for 3 nodes")
    );
    let roles = Roles::new(&net, &[0], &[], &[6]).unwrap();
    let s = Scenario::new(net.clone(), roles).unwrap();
    let bad = DesignSpec {
        local_sensors: Some(BTreeMap::from([(0, vec![])])),
        ..DesignSpec::default()
    };
    assert!(
        s.clone()
            .with_design(bad)
            .unwrap_err()
            .to_string()
            .starts_with("design.local_sensors.\"1\": empty")
    );
    let bad = DesignSpec {
        mode: Some(ModeChoice::Eigenvalue(C64::new(f64::NAN, 0.0))),
        ..DesignSpec::default()
    };
    assert!(s.clone().with_design(bad).is_err());
    let bad = SimulationSpec {
        x0: Some(vec![f64::INFINITY; 11]),
        ..SimulationSpec::default()
    };
    assert!(
        s.clone()
            .with_simulation(bad)
            .unwrap_err()
            .to_string()
            .starts_with("simulation.x0, entry 1: not a finite")
    );
    let moved = Scenario::builtin("paper-distributed").unwrap();
    let other = Roles::new(&net, &[0], &[], &[6]).unwrap();
    assert!(
        moved
            .with_roles(other)
            .unwrap_err()
            .to_string()
            .contains("node 2 is not an actuation node")
    );
}
