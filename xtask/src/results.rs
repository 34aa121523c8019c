//! Criterion's result files: `<criterion>/**/new/benchmark.json` (the id) and
//! `new/estimates.json` (the statistics; we take the median's point estimate, in ns).

use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// One measured benchmark.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Criterion group (the operation).
    pub group: String,
    /// Function id (backend), if any.
    pub function: Option<String>,
    /// Parameter string (`<family>-<n>` or `<n>`), if any.
    pub parameter: Option<String>,
    /// Criterion's full id `group/function/parameter`.
    pub full_id: String,
    /// Median time per iteration in nanoseconds.
    pub median_ns: f64,
}

/// Reads every benchmark result below `criterion_dir`.
pub fn read_all(criterion_dir: &Path) -> Result<Vec<Measurement>> {
    let files = crate::workspace::find_files(criterion_dir, &[], &|name| name == "benchmark.json");
    let mut out = Vec::new();
    for file in files.iter().filter(|f| is_in_new(f)) {
        let estimates = file.with_file_name("estimates.json");
        if !estimates.exists() {
            continue;
        }
        out.push(parse(&read(file)?, &read(&estimates)?, file)?);
    }
    Ok(out)
}

fn is_in_new(file: &Path) -> bool {
    file.parent()
        .and_then(|p| p.file_name())
        .is_some_and(|n| n == "new")
}

fn read(path: &PathBuf) -> Result<String> {
    std::fs::read_to_string(path)
        .map_err(|e| Error::new(format!("could not read {}: {e}", path.display())))
}

/// Parses one benchmark's `benchmark.json` and `estimates.json` texts.
pub fn parse(benchmark: &str, estimates: &str, path: &Path) -> Result<Measurement> {
    let bad = |what: &str| {
        Error::new(format!("{}: {what}", path.display()))
            .hint("delete the criterion folder entry and rerun the benchmark")
    };
    let id: serde_json::Value =
        serde_json::from_str(benchmark).map_err(|e| bad(&format!("not JSON: {e}")))?;
    let est: serde_json::Value = serde_json::from_str(estimates)
        .map_err(|e| bad(&format!("estimates.json not JSON: {e}")))?;
    let text = |key: &str| id.get(key).and_then(|v| v.as_str()).map(str::to_owned);
    let group = text("group_id").ok_or_else(|| bad("no group_id"))?;
    let median_ns = est
        .get("median")
        .and_then(|m| m.get("point_estimate"))
        .and_then(|p| p.as_f64())
        .filter(|t| t.is_finite() && *t >= 0.0)
        .ok_or_else(|| bad("estimates.json has no finite median.point_estimate"))?;
    Ok(Measurement {
        full_id: text("full_id").unwrap_or_else(|| group.clone()),
        group,
        function: text("function_id"),
        parameter: text("value_str"),
        median_ns,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const BENCH: &str = r#"{"group_id":"symmetric_eigen","function_id":"faer","value_str":"er-500",
        "throughput":null,"full_id":"symmetric_eigen/faer/er-500",
        "directory_name":"symmetric_eigen/faer/er-500","title":"symmetric_eigen/faer/er-500"}"#;
    const EST: &str = r#"{"mean":{"confidence_interval":{"confidence_level":0.95,"lower_bound":1.0,
        "upper_bound":3.0},"point_estimate":2.0,"standard_error":0.1},
        "median":{"confidence_interval":{"confidence_level":0.95,"lower_bound":1.0,"upper_bound":2.0},
        "point_estimate":1500.5,"standard_error":0.1}}"#;

    #[test]
    fn parses_median_and_id() {
        let m = parse(BENCH, EST, Path::new("x")).unwrap();
        assert_eq!(m.group, "symmetric_eigen");
        assert_eq!(m.function.as_deref(), Some("faer"));
        assert_eq!(m.parameter.as_deref(), Some("er-500"));
        assert_eq!(m.full_id, "symmetric_eigen/faer/er-500");
        assert_eq!(m.median_ns, 1500.5);
    }

    #[test]
    fn missing_median_is_an_error() {
        let e = parse(
            BENCH,
            r#"{"mean":{"point_estimate":2.0}}"#,
            Path::new("est"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("median"));
        assert!(parse("{", EST, Path::new("b")).is_err());
    }

    #[test]
    fn reads_a_criterion_tree_and_ignores_base() {
        let dir = std::env::temp_dir().join(format!("xtask-results-{}", std::process::id()));
        for sub in ["new", "base"] {
            let d = dir.join("symmetric_eigen/faer/er-500").join(sub);
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join("benchmark.json"), BENCH).unwrap();
            std::fs::write(d.join("estimates.json"), EST).unwrap();
        }
        let all = read_all(&dir).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(all.len(), 1);
    }
}
