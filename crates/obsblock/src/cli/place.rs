//! `obsblock place SYSTEM.json [--json] [--partial] [--backend ...]`: a gain `K` with
//! `eig(A - B K) = poles` for any real system, with the diagnostics of the placement.
//!
//! SYSTEM is `{"a": [[..], ..], "b": [[..], ..], "poles": [..]}`: rows of numbers, poles as plain
//! numbers (real) or `[re, im]` (complex). Parsing is strict: unknown keys, ragged rows and
//! non-numbers are errors naming the place. With `--partial`, `poles` may be shorter than the
//! state: the `k = len(poles)` slowest modes of `A` (largest real parts) move to them and every
//! other mode is kept.

use std::fmt::Write as _;
use std::path::PathBuf;

use nalgebra::DMatrix;
use obsblock::pipeline::{PlaceOptions, PlaceReport, place};
use obsblock_linalg::C64;
use serde_json::{Map, Value};

use super::common::{fmt_c, print_json};
use super::{BackendChoice, CliError, CliResult};

/// Arguments of `obsblock place`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// System file: {"a": [[..]], "b": [[..]], "poles": [..]} (complex poles as [re, im]).
    pub system: PathBuf,
    /// Print JSON instead of the report.
    #[arg(long)]
    pub json: bool,
    /// Move only the len(poles) slowest modes of A and keep the others (partial placement).
    #[arg(long)]
    pub partial: bool,
    /// Linear-algebra backend.
    #[arg(long, value_enum, default_value_t)]
    pub backend: BackendChoice,
}

/// A parsed system file.
struct System {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    poles: Vec<C64>,
}

/// Run `obsblock place`.
pub fn run(args: Args) -> CliResult {
    let label = args.system.display().to_string();
    let text = std::fs::read_to_string(&args.system)
        .map_err(|e| CliError::new(format!("cannot read {label}: {e}")))?;
    let s = parse_system(&text).map_err(|e| CliError::new(format!("{label}: {e}")))?;
    let options = PlaceOptions {
        partial: args.partial,
        backend: args.backend,
    };
    let report = place(&s.a, &s.b, &s.poles, &options).map_err(|e| CliError::pipeline(&e))?;
    for w in &report.warnings {
        eprintln!("obsblock: warning: {w}");
    }
    if args.json {
        print_json(&report)
    } else {
        print!("{}", report_text(&report));
        Ok(())
    }
}

fn report_text(p: &PlaceReport) -> String {
    let mut s = String::new();
    let c = |z: &obsblock::pipeline::Complex| fmt_c(C64::from(*z));
    let kind = if p.partial.is_some() {
        "partial pole placement"
    } else {
        "pole placement"
    };
    let _ = writeln!(
        s,
        "{kind}: method {}, backend {}, {} KNV sweeps{}",
        p.method,
        p.backend,
        p.iterations,
        if p.converged { "" } else { " (not converged)" }
    );
    let cols = p.gain.first().map_or(0, Vec::len);
    let _ = writeln!(s, "gain K ({} x {cols}), u = -K x:", p.gain.len());
    for row in &p.gain {
        let cells: Vec<String> = row.iter().map(|x| format!("{x:>12.6}")).collect();
        let _ = writeln!(s, "  {}", cells.join(" "));
    }
    if let Some(q) = &p.partial {
        let moved: Vec<String> = q.moved_modes.iter().map(c).collect();
        let _ = writeln!(s, "moved modes of A: {}", moved.join(", "));
        match q.kept_max_error {
            Some(e) => {
                let _ = writeln!(
                    s,
                    "kept modes: unchanged to {e:.2e} (relative, dense check)"
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "kept modes: invariant-subspace residual {:.2e}",
                    q.invariance_residual
                );
            }
        }
    }
    let _ = writeln!(
        s,
        "{:>24} {:>24} {:>10}",
        "requested", "achieved", "rel error"
    );
    for ((r, z), err) in p
        .requested_poles
        .iter()
        .zip(&p.computed_poles)
        .zip(&p.relative_errors)
    {
        let _ = writeln!(s, "{:>24} {:>24} {:>10.1e}", c(r), c(z), err);
    }
    let _ = writeln!(
        s,
        "max relative error {:.2e} (predicted from conditioning: {:.2e}); eigenvector condition {:.2e}; ||K|| = {:.3e}",
        p.max_rel_error, p.predicted_error, p.eigenvector_condition, p.gain_norm
    );
    let _ = writeln!(
        s,
        "{}",
        if p.accurate {
            "placement accurate"
        } else {
            "placement INACCURATE (see warnings)"
        }
    );
    s
}

/// Strict parser of the system file.
fn parse_system(text: &str) -> Result<System, String> {
    let value: Value = serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
    let Value::Object(map) = value else {
        return Err("the top level must be an object {\"a\", \"b\", \"poles\"}".into());
    };
    for key in map.keys() {
        if !matches!(key.as_str(), "a" | "b" | "poles") {
            return Err(format!("unknown key `{key}` (allowed: a, b, poles)"));
        }
    }
    let a = matrix(&map, "a")?;
    let b = matrix(&map, "b")?;
    let poles = match map.get("poles") {
        None => return Err("missing key `poles`".into()),
        Some(Value::Array(items)) => items
            .iter()
            .enumerate()
            .map(|(i, v)| pole(i, v))
            .collect::<Result<Vec<_>, _>>()?,
        Some(_) => return Err("`poles` must be an array of numbers or [re, im] pairs".into()),
    };
    // Shapes are the library's to check (the same message from the CLI and from Python).
    Ok(System { a, b, poles })
}

fn matrix(map: &Map<String, Value>, key: &str) -> Result<DMatrix<f64>, String> {
    let rows = match map.get(key) {
        None => return Err(format!("missing key `{key}`")),
        Some(Value::Array(rows)) if !rows.is_empty() => rows,
        Some(_) => return Err(format!("`{key}` must be a non-empty array of rows")),
    };
    let mut data: Vec<Vec<f64>> = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        let Value::Array(cells) = row else {
            return Err(format!("`{key}` row {} is not an array", i + 1));
        };
        let vals = cells
            .iter()
            .enumerate()
            .map(|(j, x)| {
                x.as_f64().ok_or_else(|| {
                    format!("`{key}` row {}, column {} is not a number", i + 1, j + 1)
                })
            })
            .collect::<Result<Vec<f64>, String>>()?;
        if let Some(first) = data.first().filter(|f| f.len() != vals.len()) {
            return Err(format!(
                "`{key}` row {} has {} entries but row 1 has {}",
                i + 1,
                vals.len(),
                first.len()
            ));
        }
        data.push(vals);
    }
    let cols = data[0].len();
    if cols == 0 {
        return Err(format!("`{key}` has empty rows"));
    }
    Ok(DMatrix::from_fn(data.len(), cols, |i, j| data[i][j]))
}

fn pole(i: usize, v: &Value) -> Result<C64, String> {
    if let Some(x) = v.as_f64() {
        return Ok(C64::new(x, 0.0));
    }
    let pair = v.as_array().and_then(|p| match p.as_slice() {
        [re, im] => re.as_f64().zip(im.as_f64()),
        _ => None,
    });
    if let Some((re, im)) = pair {
        return Ok(C64::new(re, im));
    }
    Err(format!(
        "pole {} must be a number or a pair [re, im]",
        i + 1
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_real_and_complex_poles() {
        let s = parse_system(
            r#"{"a": [[0, 1], [-2, -3]], "b": [[0], [1]], "poles": [[-1, 2], [-1, -2]]}"#,
        )
        .unwrap();
        assert_eq!(s.a.shape(), (2, 2));
        assert_eq!(s.poles, vec![C64::new(-1.0, 2.0), C64::new(-1.0, -2.0)]);
    }

    #[test]
    fn rejects_unknown_keys_and_ragged_rows() {
        let e = parse_system(r#"{"a": [[1]], "b": [[1]], "poles": [1], "c": 1}"#)
            .err()
            .unwrap();
        assert!(e.contains("unknown key `c`"), "{e}");
        let e = parse_system(r#"{"a": [[1, 2], [3]], "b": [[1], [1]], "poles": [1, 2]}"#)
            .err()
            .unwrap();
        assert!(e.contains("`a` row 2 has 1 entries but row 1 has 2"), "{e}");
        let e = parse_system(r#"{"a": [[1]], "b": [[1]], "poles": ["x"]}"#)
            .err()
            .unwrap();
        assert!(e.contains("pole 1"), "{e}");
    }
}
