//! The benchmark summary: one row per operation, family and size with the median per backend
//! and the faer/nalgebra ratio, and the growth exponent `k` (time ~ n^k) per operation and
//! backend; rendered as markdown and CSV.

use std::collections::{BTreeMap, BTreeSet};

use crate::fit::{PowerLaw, growth_exponent};
use crate::results::Measurement;

/// A benchmark parameter of the naming convention: `<family>-<n>` or `<n>`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Parameter {
    /// Network family tag (`er`, `ws`, `ba`, `grid`, ...), if given.
    pub family: Option<String>,
    /// Number of nodes.
    pub n: usize,
}

/// Parses `er-500`, `grid-400` or `500`; anything else is `None`.
pub fn parse_parameter(s: &str) -> Option<Parameter> {
    let s = s.trim();
    let (family, n) = match s.rsplit_once('-') {
        Some((family, n)) => (Some(family), n),
        None => (None, s),
    };
    let valid_family = family.is_none_or(|f| {
        !f.is_empty()
            && f.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    });
    if !valid_family || n.is_empty() || !n.chars().all(|c| c.is_ascii_digit()) {
        return None;
    }
    Some(Parameter {
        family: family.map(str::to_owned),
        n: n.parse().ok()?,
    })
}

/// Row key: operation, family, size.
type RowKey = (String, Option<String>, usize);
/// Series key: operation, family, function id.
type SeriesKey = (String, Option<String>, String);

/// The summary of one benchmark run.
#[derive(Debug, Default)]
pub struct Summary {
    /// Function ids in column order: `nalgebra`, `faer`, then the rest alphabetically.
    pub columns: Vec<String>,
    /// Median ns per row and column.
    pub rows: BTreeMap<RowKey, BTreeMap<String, f64>>,
    /// Growth fits per (operation, family, function), for series with at least two sizes.
    pub growth: BTreeMap<SeriesKey, PowerLaw>,
    /// Results whose id does not follow the naming convention (full id, median ns).
    pub unparsed: Vec<(String, f64)>,
}

const NO_FUNCTION: &str = "time";

/// Builds the summary from measurements.
pub fn summarise(measurements: &[Measurement]) -> Summary {
    let mut summary = Summary::default();
    let mut functions = BTreeSet::new();
    for m in measurements {
        let Some(p) = m.parameter.as_deref().and_then(parse_parameter) else {
            summary.unparsed.push((m.full_id.clone(), m.median_ns));
            continue;
        };
        let function = m.function.clone().unwrap_or_else(|| NO_FUNCTION.to_owned());
        functions.insert(function.clone());
        summary
            .rows
            .entry((m.group.clone(), p.family, p.n))
            .or_default()
            .insert(function, m.median_ns);
    }
    summary.unparsed.sort_by(|a, b| a.0.cmp(&b.0));
    let rank = |f: &str| match f {
        "nalgebra" => 0,
        "faer" => 1,
        _ => 2,
    };
    summary.columns = functions.into_iter().collect();
    summary
        .columns
        .sort_by(|a, b| rank(a).cmp(&rank(b)).then(a.cmp(b)));

    let mut series: BTreeMap<SeriesKey, Vec<(f64, f64)>> = BTreeMap::new();
    for ((op, family, n), cells) in &summary.rows {
        for (function, &t) in cells {
            series
                .entry((op.clone(), family.clone(), function.clone()))
                .or_default()
                .push((*n as f64, t));
        }
    }
    for (key, points) in series {
        if let Some(fit) = growth_exponent(&points) {
            summary.growth.insert(key, fit);
        }
    }
    summary
}

/// `faer / nalgebra` for a row, when both were measured.
fn ratio(cells: &BTreeMap<String, f64>) -> Option<f64> {
    match (cells.get("faer"), cells.get("nalgebra")) {
        (Some(f), Some(n)) if *n > 0.0 => Some(f / n),
        _ => None,
    }
}

/// A time in ns with three significant digits and a fitting unit (`812 ns`, `1.23 ms`).
pub fn format_time(ns: f64) -> String {
    let (value, unit) = if ns < 1e3 {
        (ns, "ns")
    } else if ns < 1e6 {
        (ns / 1e3, "µs")
    } else if ns < 1e9 {
        (ns / 1e6, "ms")
    } else {
        (ns / 1e9, "s")
    };
    let decimals = if value >= 100.0 {
        0
    } else if value >= 10.0 {
        1
    } else {
        2
    };
    format!("{value:.decimals$} {unit}")
}

fn family_cell(family: &Option<String>) -> &str {
    family.as_deref().unwrap_or("-")
}

impl Summary {
    fn has_ratio(&self) -> bool {
        self.columns.iter().any(|c| c == "faer") && self.columns.iter().any(|c| c == "nalgebra")
    }

    /// The markdown report: medians table, growth-exponent table, unparsed results.
    pub fn markdown(&self) -> String {
        let mut out = String::from("## Median time per operation and size\n\n");
        let mut header = vec!["operation", "family", "n"];
        header.extend(self.columns.iter().map(String::as_str));
        if self.has_ratio() {
            header.push("faer/nalgebra");
        }
        push_row(&mut out, &header);
        let mut align = vec!["---", "---", "---:"];
        align.extend(self.columns.iter().map(|_| "---:"));
        if self.has_ratio() {
            align.push("---:");
        }
        push_row(&mut out, &align);
        for ((op, family, n), cells) in &self.rows {
            let mut row = vec![op.clone(), family_cell(family).to_owned(), n.to_string()];
            row.extend(
                self.columns
                    .iter()
                    .map(|c| cells.get(c).map_or("-".to_owned(), |t| format_time(*t))),
            );
            if self.has_ratio() {
                row.push(ratio(cells).map_or("-".to_owned(), |r| format!("{r:.2}")));
            }
            push_row(&mut out, &row);
        }
        out.push_str("\n## Growth exponent k (time ~ n^k, least squares on log t vs log n)\n\n");
        out.push_str("R² is shown from three sizes on (two points always fit exactly).\n\n");
        if self.growth.is_empty() {
            out.push_str("(needs at least two sizes per operation)\n");
        } else {
            push_row(
                &mut out,
                &["operation", "family", "backend", "k", "R²", "sizes"],
            );
            push_row(&mut out, &["---", "---", "---", "---:", "---:", "---"]);
            for ((op, family, function), fit) in &self.growth {
                let sizes = self.sizes_of(op, family, function);
                push_row(
                    &mut out,
                    &[
                        op.clone(),
                        family_cell(family).to_owned(),
                        function.clone(),
                        format!("{:.2}", fit.exponent),
                        r_squared_cell(fit, 3),
                        sizes,
                    ],
                );
            }
        }
        if !self.unparsed.is_empty() {
            out.push_str("\n## Other results (id not `<family>-<n>` or `<n>`)\n\n");
            push_row(&mut out, &["benchmark", "median"]);
            push_row(&mut out, &["---", "---:"]);
            for (id, t) in &self.unparsed {
                push_row(&mut out, &[id.clone(), format_time(*t)]);
            }
        }
        out
    }

    fn sizes_of(&self, op: &str, family: &Option<String>, function: &str) -> String {
        let sizes: Vec<String> = self
            .rows
            .iter()
            .filter(|((o, f, _), cells)| o == op && f == family && cells.contains_key(function))
            .map(|((_, _, n), _)| n.to_string())
            .collect();
        sizes.join(", ")
    }

    /// The medians as CSV (times in ns), one row per operation, family and size.
    pub fn medians_csv(&self) -> String {
        let mut header = vec!["operation".to_owned(), "family".to_owned(), "n".to_owned()];
        header.extend(self.columns.iter().map(|c| format!("{c}_median_ns")));
        header.push("faer_over_nalgebra".to_owned());
        let mut out = csv_line(&header);
        for ((op, family, n), cells) in &self.rows {
            let mut row = vec![
                op.clone(),
                family.clone().unwrap_or_default(),
                n.to_string(),
            ];
            row.extend(
                self.columns
                    .iter()
                    .map(|c| cells.get(c).map_or(String::new(), |t| format!("{t:.1}"))),
            );
            row.push(ratio(cells).map_or(String::new(), |r| format!("{r:.4}")));
            out.push_str(&csv_line(&row));
        }
        out
    }

    /// The growth exponents as CSV.
    pub fn growth_csv(&self) -> String {
        let mut out = csv_line(&["operation", "family", "backend", "k", "r_squared", "points"]);
        for ((op, family, function), fit) in &self.growth {
            out.push_str(&csv_line(&[
                op.clone(),
                family.clone().unwrap_or_default(),
                function.clone(),
                format!("{:.4}", fit.exponent),
                r_squared_cell(fit, 4).replace('-', ""),
                fit.points.to_string(),
            ]));
        }
        out
    }
}

/// R² of a fit, or `-` for two points (a line through two points always has R² = 1).
fn r_squared_cell(fit: &PowerLaw, decimals: usize) -> String {
    if fit.points < 3 {
        "-".to_owned()
    } else {
        format!("{:.decimals$}", fit.r_squared)
    }
}

fn push_row<S: AsRef<str>>(out: &mut String, cells: &[S]) {
    out.push('|');
    for c in cells {
        out.push(' ');
        out.push_str(&c.as_ref().replace('|', "\\|"));
        out.push_str(" |");
    }
    out.push('\n');
}

fn csv_line<S: AsRef<str>>(cells: &[S]) -> String {
    let quoted: Vec<String> = cells
        .iter()
        .map(|c| {
            let c = c.as_ref();
            if c.contains([',', '"', '\n']) {
                format!("\"{}\"", c.replace('"', "\"\""))
            } else {
                c.to_owned()
            }
        })
        .collect();
    quoted.join(",") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(group: &str, function: &str, parameter: &str, ns: f64) -> Measurement {
        Measurement {
            group: group.into(),
            function: Some(function.into()),
            parameter: Some(parameter.into()),
            full_id: format!("{group}/{function}/{parameter}"),
            median_ns: ns,
        }
    }

    #[test]
    fn parameters_with_and_without_family() {
        let p = |f: Option<&str>, n| {
            Some(Parameter {
                family: f.map(str::to_owned),
                n,
            })
        };
        assert_eq!(parse_parameter("er-500"), p(Some("er"), 500));
        assert_eq!(parse_parameter("grid-40000"), p(Some("grid"), 40000));
        assert_eq!(parse_parameter("2000"), p(None, 2000));
        assert_eq!(parse_parameter("er-dir-100"), p(Some("er-dir"), 100));
        for bad in ["", "er-", "-5", "er500", "n=5", "er-5x", "a b-3"] {
            assert_eq!(parse_parameter(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn times_use_three_significant_digits() {
        assert_eq!(format_time(812.0), "812 ns");
        assert_eq!(format_time(1234.0), "1.23 µs");
        assert_eq!(format_time(45_600_000.0), "45.6 ms");
        assert_eq!(format_time(2.5e9), "2.50 s");
    }

    fn sample() -> Summary {
        summarise(&[
            m("symmetric_eigen", "faer", "er-100", 1e6),
            m("symmetric_eigen", "faer", "er-200", 8e6),
            m("symmetric_eigen", "nalgebra", "er-100", 2e6),
            m("symmetric_eigen", "nalgebra", "er-200", 16e6),
            m("laplacian", "sparse", "1000", 5e3),
            Measurement {
                group: "odd".into(),
                function: None,
                parameter: Some("big".into()),
                full_id: "odd/big".into(),
                median_ns: 10.0,
            },
        ])
    }

    #[test]
    fn columns_rows_ratio_and_exponents() {
        let s = sample();
        assert_eq!(s.columns, vec!["nalgebra", "faer", "sparse"]);
        assert_eq!(s.rows.len(), 3);
        let cubic = &s.growth[&("symmetric_eigen".into(), Some("er".into()), "faer".into())];
        assert!((cubic.exponent - 3.0).abs() < 1e-12);
        // A single size gives no exponent.
        assert!(!s.growth.keys().any(|(op, _, _)| op == "laplacian"));
        assert_eq!(s.unparsed, vec![("odd/big".to_owned(), 10.0)]);
    }

    #[test]
    fn markdown_table_renders_rows_and_ratio() {
        let md = sample().markdown();
        assert!(
            md.contains("| operation | family | n | nalgebra | faer | sparse | faer/nalgebra |")
        );
        assert!(md.contains("| symmetric_eigen | er | 100 | 2.00 ms | 1.00 ms | - | 0.50 |"));
        assert!(md.contains("| laplacian | - | 1000 | - | - | 5.00 µs | - |"));
        assert!(md.contains("| symmetric_eigen | er | faer | 3.00 | - | 100, 200 |"));
        assert!(md.contains("| odd/big | 10.0 ns |"));
    }

    #[test]
    fn csv_has_one_line_per_row_and_raw_ns() {
        let s = sample();
        let csv = s.medians_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "operation,family,n,nalgebra_median_ns,faer_median_ns,sparse_median_ns,faer_over_nalgebra"
        );
        assert_eq!(lines.len(), 4);
        assert!(lines.contains(&"symmetric_eigen,er,200,16000000.0,8000000.0,,0.5000"));
        assert!(
            s.growth_csv()
                .contains("symmetric_eigen,er,nalgebra,3.0000,,2")
        );
        assert_eq!(csv_line(&["a,b", "c\"d"]), "\"a,b\",\"c\"\"d\"\n");
    }
}
