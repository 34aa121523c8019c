//! [`load_scenario`]: a scenario from what a user types: a file path (JSON or edge list) or a
//! built-in name. The CLI's `SCENARIO` argument and the Python bindings' string argument mean
//! the same through this one function.

use obsblock_graph::Scenario;

use super::PipelineError;

/// Load a scenario from a file (JSON or compact edge list) or a built-in by name (`paper`,
/// `builtin:paper`, ...). An existing file wins over a built-in of the same name unless the
/// argument says `builtin:`.
///
/// # Errors
/// [`PipelineError::BadInput`] naming the file and what is wrong in it, or the unknown name with
/// the built-in names as the hint.
pub fn load_scenario(arg: &str) -> Result<Scenario, PipelineError> {
    let name = arg.strip_prefix("builtin:").unwrap_or(arg);
    let path = std::path::Path::new(arg);
    if !arg.starts_with("builtin:") && path.exists() {
        // The error names the file itself.
        let scenario = Scenario::load(path).map_err(|e| PipelineError::bad_input(e.to_string()))?;
        obsblock_graph::progress::report(|| {
            let net = scenario.network();
            format!(
                "read {} nodes and {} edges",
                net.node_count(),
                net.edge_count()
            )
        });
        return Ok(scenario);
    }
    Scenario::builtin(name).ok_or_else(|| {
        PipelineError::bad_input_with_hint(
            format!("no scenario file or built-in scenario named `{arg}`"),
            format!(
                "give a path to a scenario file, or one of: {}",
                Scenario::builtin_names().join(", ")
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_paths_and_unknowns() {
        assert!(load_scenario("paper").is_ok());
        assert!(load_scenario("builtin:paper-observer").is_ok());
        let e = load_scenario("no-such-scenario").unwrap_err();
        assert_eq!(e.kind(), "bad_input");
        assert!(e.hint().is_some_and(|h| h.contains("paper")));
        let dir = std::env::temp_dir().join("obsblock-source-test");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("bad.json");
        std::fs::write(&file, "{\"network\": 3}").unwrap();
        let message = load_scenario(file.to_str().unwrap())
            .unwrap_err()
            .to_string();
        assert_eq!(message.matches("bad.json").count(), 1, "{message}");
    }
}
