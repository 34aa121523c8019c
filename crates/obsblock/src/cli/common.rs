//! Helpers shared by the subcommands: loading scenarios, and formatting numbers, node sets and
//! matrices for people (JSON comes from the library's serde report types).

use nalgebra::DMatrix;
use obsblock_graph::Scenario;
use obsblock_linalg::C64;

use super::CliError;

/// Load a scenario from a file or a built-in by name ([`obsblock::pipeline::load_scenario`]).
pub fn load_scenario(arg: &str) -> Result<Scenario, CliError> {
    obsblock::pipeline::load_scenario(arg).map_err(|e| CliError::pipeline(&e))
}

/// The value parser of every float flag: a finite number (`1e400` overflows to infinity and
/// `nan` is no number; neither means anything to a design).
pub fn finite(text: &str) -> Result<f64, String> {
    let x: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("'{text}' is not a number"))?;
    if x.is_nan() {
        Err(format!("'{text}' is not a number"))
    } else if x.is_finite() {
        Ok(x)
    } else {
        Err(format!(
            "'{text}' is not a finite number (double precision ends near 1.8e308)"
        ))
    }
}

/// A complex number for people: `0.198062` or `0.5+1.2i`.
pub fn fmt_c(z: C64) -> String {
    // Rounding noise such as -1e-17 prints as 0, not -0.000000.
    let clean = |x: f64| if x.abs() < 1e-12 { 0.0 } else { x };
    let (re, im) = (clean(z.re), clean(z.im));
    if im.abs() <= 1e-14 * re.abs().max(1.0) {
        format!("{re:.6}")
    } else {
        format!("{re:.6}{im:+.6}i")
    }
}

/// 1-based node ids as a set: `{1, 2}`.
pub fn fmt_ids(ids: &[usize]) -> String {
    let list = |ids: &[usize]| -> String {
        let items: Vec<String> = ids.iter().map(usize::to_string).collect();
        items.join(", ")
    };
    if ids.len() <= SHOWN_IDS {
        return format!("{{{}}}", list(ids));
    }
    // Long sets (the far side of a cutset in a large network) as their ends and a count;
    // `--json` gives them whole.
    format!(
        "{{{}, ..., {}}} ({} nodes)",
        list(&ids[..SHOWN_IDS - 4]),
        list(&ids[ids.len() - 4..]),
        ids.len()
    )
}

/// Text reports list node sets of up to this many ids in full.
const SHOWN_IDS: usize = 24;

/// A gain matrix as a text table with row and column labels; at most `max_cols` columns.
pub fn gain_table(m: &DMatrix<f64>, rows: &[String], cols: &[String], max_cols: usize) -> String {
    let shown = m.ncols().min(max_cols);
    let width = 11;
    let label_w = rows.iter().map(String::len).max().unwrap_or(0).max(4);
    let mut out = format!("{:label_w$}", "");
    for c in cols.iter().take(shown) {
        out.push_str(&format!(" {c:>width$}"));
    }
    if shown < m.ncols() {
        out.push_str(&format!(
            "  ... ({} more columns; --full shows all)",
            m.ncols() - shown
        ));
    }
    out.push('\n');
    for (i, r) in rows.iter().enumerate() {
        out.push_str(&format!("{r:label_w$}"));
        for j in 0..shown {
            out.push_str(&format!(" {:>width$.4}", m[(i, j)]));
        }
        out.push('\n');
    }
    out
}

/// Write a JSON value to stdout, pretty-printed.
pub fn print_json(value: &impl serde::Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| CliError::new(format!("cannot write JSON: {e}")))?;
    println!("{text}");
    Ok(())
}
