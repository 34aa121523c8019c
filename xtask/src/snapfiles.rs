//! The snapshot files on disk: accepted `.snap` files, pending `.snap.new` files (file
//! snapshots) and `.<source>.pending-snap` files (inline snapshots), and what each pending one
//! changes.

use std::path::{Path, PathBuf};

use crate::snapdiff::{diff_lines, split_snapshot};
use crate::{Error, Result};

/// The snapshot files found in the workspace.
#[derive(Debug, Default)]
pub struct Scan {
    /// Accepted file snapshots (`*.snap`).
    pub accepted: Vec<PathBuf>,
    /// Pending file snapshots (`*.snap.new`).
    pub new_files: Vec<PathBuf>,
    /// Pending inline snapshot batches (`.*.pending-snap`).
    pub inline_files: Vec<PathBuf>,
}

/// Finds every snapshot file under `root`, skipping build and output folders.
pub fn scan(root: &Path, skip: &[PathBuf]) -> Scan {
    let files = crate::workspace::find_files(root, skip, &|name| {
        name.ends_with(".snap") || name.ends_with(".snap.new") || name.ends_with(".pending-snap")
    });
    let mut scan = Scan::default();
    for f in files {
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.ends_with(".snap.new") {
            scan.new_files.push(f);
        } else if name.ends_with(".pending-snap") {
            scan.inline_files.push(f);
        } else {
            scan.accepted.push(f);
        }
    }
    scan
}

/// The accepted snapshot a `.snap.new` file would replace.
pub fn accepted_path(new_file: &Path) -> PathBuf {
    let s = new_file.to_string_lossy();
    PathBuf::from(s.strip_suffix(".new").unwrap_or(&s))
}

/// The source file an inline `.name.rs.pending-snap` file belongs to.
pub fn inline_source(pending: &Path) -> PathBuf {
    let name = pending
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let source = name
        .strip_prefix('.')
        .and_then(|n| n.strip_suffix(".pending-snap"))
        .unwrap_or(&name);
    pending.with_file_name(source)
}

/// One pending inline snapshot of the latest test run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InlineChange {
    /// Line of the assertion in the source file.
    pub line: u64,
    /// The current inline literal (`None` if the assertion had none).
    pub old: Option<String>,
    /// The value the test produced.
    pub new: String,
}

/// Parses an insta `.pending-snap` file (JSON lines, one per assertion, appended per run):
/// the entries of the latest run that carry a new value. Entries with a null `new` only mark
/// assertions that passed.
pub fn parse_inline(text: &str, path: &Path) -> Result<Vec<InlineChange>> {
    let mut entries = Vec::new();
    for (i, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let value: serde_json::Value = serde_json::from_str(line).map_err(|e| {
            Error::new(format!(
                "{}:{}: not an insta pending-snapshot entry: {e}",
                crate::workspace::relative(path),
                i + 1
            ))
            .hint("delete the file with `cargo xtask snapshots --reject` and rerun the tests")
        })?;
        entries.push(value);
    }
    let last_run = entries
        .last()
        .and_then(|e| e.get("run_id"))
        .and_then(|r| r.as_str())
        .map(str::to_owned);
    let contents = |v: &serde_json::Value, key: &str| {
        v.get(key)
            .and_then(|s| s.get("snapshot"))
            .and_then(|s| s.as_str())
            .map(str::to_owned)
    };
    Ok(entries
        .iter()
        .filter(|e| e.get("run_id").and_then(|r| r.as_str()) == last_run.as_deref())
        .filter_map(|e| {
            Some(InlineChange {
                line: e.get("line").and_then(|l| l.as_u64()).unwrap_or(0),
                old: contents(e, "old"),
                new: contents(e, "new")?,
            })
        })
        .collect())
}

/// A review paragraph for one pending file snapshot: new or changed, with a diff summary.
pub fn describe_file(new_text: &str, old_text: Option<&str>) -> Vec<String> {
    let (_, new_body) = split_snapshot(new_text);
    match old_text {
        None => {
            let count = new_body.lines().count();
            let mut out = vec![format!("new snapshot, {count} lines")];
            out.extend(new_body.lines().take(3).map(|l| format!("    + {l}")));
            if count > 3 {
                out.push("    ...".to_owned());
            }
            out
        }
        Some(old_text) => describe_change(split_snapshot(old_text).1, new_body),
    }
}

/// A review paragraph for changed contents: the counts and the first differing lines.
pub fn describe_change(old_body: &str, new_body: &str) -> Vec<String> {
    let diff = diff_lines(old_body, new_body);
    let mut out = vec![format!("changed: {}", diff.headline())];
    if let Some(first) = &diff.first {
        out.push(format!(
            "    - {}",
            first.old.as_deref().unwrap_or("(end of old snapshot)")
        ));
        out.push(format!(
            "    + {}",
            first.new.as_deref().unwrap_or("(end of new snapshot)")
        ));
    }
    out
}

/// Accepted snapshots that no assertion touched: `accepted` minus the paths in `references`
/// (insta's `INSTA_SNAPSHOT_REFERENCES_FILE`, one absolute path per line). Paths are compared
/// after canonicalisation.
pub fn unreferenced(accepted: &[PathBuf], references: &str) -> Vec<PathBuf> {
    let canon = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    let referenced: std::collections::HashSet<PathBuf> = references
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| canon(Path::new(l.trim())))
        .collect();
    accepted
        .iter()
        .filter(|p| !referenced.contains(&canon(p)))
        .cloned()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pending_paths_map_to_their_targets() {
        assert_eq!(
            accepted_path(Path::new("a/snapshots/m__t.snap.new")),
            PathBuf::from("a/snapshots/m__t.snap")
        );
        assert_eq!(
            inline_source(Path::new("crates/x/src/.lib.rs.pending-snap")),
            PathBuf::from("crates/x/src/lib.rs")
        );
    }

    #[test]
    fn inline_batches_keep_only_the_latest_run_with_values() {
        let text = concat!(
            r#"{"run_id":"r1","line":10,"new":{"module_name":"m","snapshot":"old run"},"old":null}"#,
            "\n",
            r#"{"run_id":"r2","line":10,"new":{"module_name":"m","snapshot":"42"},"old":{"module_name":"m","snapshot":"41"}}"#,
            "\n",
            r#"{"run_id":"r2","line":20,"new":null,"old":null}"#,
            "\n"
        );
        let changes = parse_inline(text, Path::new("x")).unwrap();
        assert_eq!(
            changes,
            vec![InlineChange {
                line: 10,
                old: Some("41".into()),
                new: "42".into()
            }]
        );
        assert!(parse_inline("{not json", Path::new("x")).is_err());
    }

    #[test]
    fn describes_new_and_changed_file_snapshots() {
        let new = "---\nsource: a.rs\n---\nx\ny\n";
        assert_eq!(describe_file(new, None)[0], "new snapshot, 2 lines");
        let old = "---\nsource: a.rs\n---\nx\nz\n";
        let lines = describe_file(new, Some(old));
        assert_eq!(lines[0], "changed: +1 -1 lines, first difference at line 2");
        assert_eq!(lines[1], "    - z");
        assert_eq!(lines[2], "    + y");
    }

    #[test]
    fn unreferenced_is_the_set_difference() {
        let dir = std::env::temp_dir().join(format!("xtask-unref-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.snap");
        let b = dir.join("b.snap");
        std::fs::write(&a, "").unwrap();
        std::fs::write(&b, "").unwrap();
        let refs = format!("{}\n{}\n", a.display(), a.display());
        let left = unreferenced(&[a.clone(), b.clone()], &refs);
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(left, vec![b]);
    }
}
