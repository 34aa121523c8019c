//! `cargo xtask bench`: runs every criterion bench target of obsblock-benches with the
//! benchmark environment set (see `benches/lib.rs`), shows progress, and writes a summary
//! (markdown and CSV) of medians, faer/nalgebra ratios and growth exponents.

use std::collections::BTreeSet;
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::mpsc;

use crate::args::Args;
use crate::progress::{Event, Progress, classify};
use crate::workspace::{self, format_duration, relative};
use crate::{Error, Result, results, summary};

const HELP: &str = "\
cargo xtask bench: criterion benchmarks of every obsblock layer with a summary report

Usage: cargo xtask bench [OPTIONS] [-- CRITERION_ARGS]

Options:
  --quick                  small sizes and short measurements (a smoke test for CI, minutes)
  --backend <B>            nalgebra, faer or both (default both)
  --family <F>             er, ws, ba, grid, a comma list, or all (default: each bench's own)
  --sizes <LIST>           comma list of node counts overriding each bench's sizes
  --bench <LIST>           only these bench targets (comma list of benches/benches/*.rs
                           names, e.g. linalg,graph; default all)
  --out <DIR>              where summary.md, medians.csv and growth.csv go
                           (default bench-results/)
  --no-run                 only summarise the results already in target/criterion
  -h, --help               this help

Everything after `--` goes to criterion, e.g. `-- symmetric_eigen` to filter by name.
The summary covers the benchmarks of this run; criterion's HTML report of a full run is
target/criterion/report/index.html (quick runs draw no plots). Runs `cargo bench -p obsblock-benches -p obsblock --bench '*'` with
OBSBLOCK_BENCH_QUICK / _SIZES / _BACKEND / _FAMILY set (read by benches/lib.rs); `-p obsblock`
is selected too so that the release build is shared with the obsblock binary.";

const BACKENDS: [&str; 4] = ["nalgebra", "faer", "both", "all"];
const FAMILIES: [&str; 5] = ["er", "ws", "ba", "grid", "all"];

/// The options of one bench run.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Options {
    quick: bool,
    backend: Option<String>,
    family: Option<String>,
    sizes: Option<String>,
    out: Option<PathBuf>,
    no_run: bool,
    targets: Vec<String>,
    criterion_args: Vec<String>,
}

impl Options {
    /// The options `cargo xtask ci` uses: `--quick`, nothing else.
    pub fn quick() -> Options {
        Options {
            quick: true,
            ..Options::default()
        }
    }

    fn parse(items: &[String]) -> Result<Options> {
        let mut args = Args::new("bench", items);
        let criterion_args = args.passthrough();
        let options = Options {
            quick: args.flag("--quick"),
            no_run: args.flag("--no-run"),
            backend: args.value("--backend")?,
            family: args.value("--family")?,
            sizes: args.value("--sizes")?,
            out: args.value("--out")?.map(PathBuf::from),
            targets: args
                .value("--bench")?
                .map(|list| list.split(',').map(|t| t.trim().to_owned()).collect())
                .unwrap_or_default(),
            criterion_args,
        };
        args.finish()?;
        options.validate()?;
        Ok(options)
    }

    fn validate(&self) -> Result<()> {
        if let Some(b) = &self.backend
            && !BACKENDS.contains(&b.to_ascii_lowercase().as_str())
        {
            return Err(Error::new(format!("--backend {b}: unknown backend"))
                .hint("use nalgebra, faer or both"));
        }
        if let Some(f) = &self.family {
            let bad = f
                .split(',')
                .find(|t| !FAMILIES.contains(&t.trim().to_ascii_lowercase().as_str()));
            if let Some(bad) = bad {
                return Err(Error::new(format!("--family {f}: unknown family `{bad}`"))
                    .hint("use er, ws, ba, grid, a comma list of them, or all"));
            }
        }
        if let Some(bad) = self
            .targets
            .iter()
            .find(|t| t.is_empty() || !t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
        {
            return Err(
                Error::new(format!("--bench: `{bad}` is not a bench target name"))
                    .hint("name files of benches/benches/ without .rs, e.g. --bench linalg,graph"),
            );
        }
        if let Some(s) = &self.sizes {
            let ok = s
                .split(',')
                .all(|n| n.trim().parse::<usize>().is_ok_and(|n| n >= 1));
            if !ok {
                return Err(
                    Error::new(format!("--sizes {s}: not a list of node counts")).hint(
                        "give positive integers separated by commas, e.g. --sizes 100,500,1000",
                    ),
                );
            }
        }
        Ok(())
    }

    /// The environment variables read by `benches/lib.rs`.
    fn environment(&self) -> Vec<(&'static str, String)> {
        let mut env = vec![(
            "OBSBLOCK_BENCH_QUICK",
            if self.quick { "1" } else { "0" }.to_owned(),
        )];
        let optional = [
            ("OBSBLOCK_BENCH_BACKEND", &self.backend),
            ("OBSBLOCK_BENCH_FAMILY", &self.family),
            ("OBSBLOCK_BENCH_SIZES", &self.sizes),
        ];
        for (name, value) in optional {
            // An unset option must not inherit a stale value from the caller's shell.
            env.push((name, value.clone().unwrap_or_default()));
        }
        env
    }
}

/// Entry point of `cargo xtask bench`.
pub fn main(items: &[String]) -> Result<()> {
    if Args::new("bench", items).wants_help() {
        println!("{HELP}");
        return Ok(());
    }
    run(&Options::parse(items)?)
}

/// The packages of every release-mode build (benches and the paper run in CI). Selecting
/// `obsblock` too, although only obsblock-benches has bench targets, makes cargo unify features
/// over both, so the CI's paper run reuses this build: with obsblock-benches alone, criterion's
/// feature choices (num-traits `default`, either `use_std`) differ from the binary's and cargo
/// rebuilds nalgebra and faer from scratch (measured: a second full release build).
pub const RELEASE_PACKAGES: [&str; 4] = ["-p", "obsblock-benches", "-p", "obsblock"];

fn bench_command(options: &Options) -> Command {
    let mut cmd = workspace::cargo();
    cmd.arg("bench").args(RELEASE_PACKAGES);
    if options.targets.is_empty() {
        cmd.args(["--bench", "*"]);
    }
    for target in &options.targets {
        cmd.args(["--bench", target]);
    }
    for (name, value) in options.environment() {
        cmd.env(name, value);
    }
    cmd
}

/// Runs the benchmarks (unless `--no-run`) and writes the summary.
pub fn run(options: &Options) -> Result<()> {
    let measured = if options.no_run {
        None
    } else {
        let mut build = bench_command(options);
        build.arg("--no-run");
        eprintln!(
            "xtask: building the benchmarks: {}",
            workspace::describe(&build)
        );
        workspace::run(&mut build)?;
        let total = count_benchmarks(options)?;
        Some(run_with_progress(options, total)?)
    };
    let criterion = workspace::criterion_dir();
    let mut all = results::read_all(&criterion)?;
    if let Some(ids) = &measured {
        all.retain(|m| ids.contains(&m.full_id));
    }
    if all.is_empty() {
        println!(
            "no benchmark results{}: the bench targets in benches/benches/ define no criterion \
             benchmarks yet (or the filter matched none), so there is nothing to summarise",
            if options.no_run {
                " in ".to_owned() + &criterion.display().to_string()
            } else {
                String::new()
            }
        );
        return Ok(());
    }
    let summary = summary::summarise(&all);
    let out = options
        .out
        .clone()
        .unwrap_or_else(|| workspace::root().join("bench-results"));
    write_summary(&out, &summary)?;
    println!("{}", summary.markdown());
    println!(
        "summary written to {}/summary.md, medians.csv, growth.csv",
        relative(&out)
    );
    let report = criterion.join("report").join("index.html");
    if options.quick {
        println!("quick mode draws no plots; criterion's HTML report comes from a full run");
    } else if report.exists() {
        println!("criterion's HTML report: {}", report.display());
    }
    Ok(())
}

fn write_summary(out: &PathBuf, summary: &summary::Summary) -> Result<()> {
    let write = |name: &str, text: String| {
        let path = out.join(name);
        std::fs::write(&path, text)
            .map_err(|e| Error::new(format!("could not write {}: {e}", path.display())))
    };
    std::fs::create_dir_all(out)
        .map_err(|e| Error::new(format!("could not create {}: {e}", out.display())))?;
    write(
        "summary.md",
        format!("# obsblock benchmark summary\n\n{}", summary.markdown()),
    )?;
    write("medians.csv", summary.medians_csv())?;
    write("growth.csv", summary.growth_csv())
}

/// Asks the bench binaries for their benchmark list (`criterion --list`) to size the progress bar.
fn count_benchmarks(options: &Options) -> Result<Option<usize>> {
    let mut cmd = bench_command(options);
    cmd.arg("--").args(&options.criterion_args).arg("--list");
    let output = cmd.stderr(Stdio::piped()).output().map_err(|e| {
        Error::new(format!(
            "could not start `{}`: {e}",
            workspace::describe(&cmd)
        ))
    })?;
    if !output.status.success() {
        eprintln!("{}", String::from_utf8_lossy(&output.stderr));
        return Err(Error::new(format!(
            "listing the benchmarks failed: `{}` ({})",
            workspace::describe(&cmd),
            output.status
        )));
    }
    let listed = String::from_utf8_lossy(&output.stdout)
        .lines()
        .filter(|l| l.ends_with(": benchmark"))
        .count();
    Ok(Some(listed))
}

enum Line {
    Out(String),
    Err(String),
}

/// Runs the benchmarks, driving the progress line; returns the ids measured.
fn run_with_progress(options: &Options, total: Option<usize>) -> Result<BTreeSet<String>> {
    let mut cmd = bench_command(options);
    if !options.criterion_args.is_empty() {
        cmd.arg("--").args(&options.criterion_args);
    }
    eprintln!("xtask: {}", workspace::describe(&cmd));
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            Error::new(format!(
                "could not start `{}`: {e}",
                workspace::describe(&cmd)
            ))
        })?;
    let (tx, rx) = mpsc::channel();
    let mut readers = Vec::new();
    if let Some(out) = child.stdout.take() {
        let tx = tx.clone();
        readers.push(std::thread::spawn(move || {
            for line in BufReader::new(out).lines().map_while(|l| l.ok()) {
                tx.send(Line::Out(line)).ok();
            }
        }));
    }
    if let Some(err) = child.stderr.take() {
        let tx = tx.clone();
        readers.push(std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(|l| l.ok()) {
                tx.send(Line::Err(line)).ok();
            }
        }));
    }
    drop(tx);
    let mut progress = Progress::new(total);
    let mut measured = BTreeSet::new();
    let mut slow = 0;
    for line in rx {
        match line {
            Line::Out(text) => {
                if !is_outlier_report(&text) {
                    progress.output(&text);
                }
            }
            Line::Err(text) => match classify(&text) {
                Event::Started(id) => progress.start(&id),
                Event::Finished(id) => {
                    if measured.insert(id) {
                        progress.finish_one();
                    }
                }
                Event::SlowWarning => slow += 1,
                Event::Target(target) => progress.message(&format!("xtask: running {target}")),
                Event::CargoStatus => {}
                Event::Other => {
                    if !text.trim().is_empty() {
                        progress.message(&text);
                    }
                }
            },
        }
    }
    for r in readers {
        r.join().ok();
    }
    progress.clear();
    let status = child
        .wait()
        .map_err(|e| Error::new(format!("waiting for cargo bench failed: {e}")))?;
    eprintln!(
        "xtask: {} benchmark(s) in {}{}",
        progress.done(),
        format_duration(progress.elapsed()),
        if slow > 0 {
            format!(
                "; {slow} needed longer than their target time (criterion extended the measurement)"
            )
        } else {
            String::new()
        }
    );
    if !status.success() {
        return Err(
            Error::new(format!("`{}` failed ({status})", workspace::describe(&cmd)))
                .hint("the bench output above shows which benchmark failed"),
        );
    }
    Ok(measured)
}

/// Criterion's outlier statistics (`Found 2 outliers among 10 measurements`, then indented
/// counts) and blank lines: noise in a summary run, the HTML report keeps them.
fn is_outlier_report(line: &str) -> bool {
    let t = line.trim();
    t.is_empty()
        || t.starts_with("Found ") && t.contains(" outliers among ")
        || line.starts_with("  ")
            && (t.ends_with(" mild") || t.ends_with(" severe"))
            && (t.contains("%) high ") || t.contains("%) low "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(items: &[&str]) -> Result<Options> {
        let v: Vec<String> = items.iter().map(|s| s.to_string()).collect();
        Options::parse(&v)
    }

    #[test]
    fn options_become_the_bench_environment() {
        let o = parse(&[
            "--quick",
            "--backend",
            "faer",
            "--sizes=10,20",
            "--",
            "eigen",
        ])
        .unwrap();
        assert_eq!(o.criterion_args, vec!["eigen".to_string()]);
        let env = o.environment();
        assert!(env.contains(&("OBSBLOCK_BENCH_QUICK", "1".into())));
        assert!(env.contains(&("OBSBLOCK_BENCH_BACKEND", "faer".into())));
        assert!(env.contains(&("OBSBLOCK_BENCH_SIZES", "10,20".into())));
        assert!(env.contains(&("OBSBLOCK_BENCH_FAMILY", String::new())));
    }

    #[test]
    fn outlier_statistics_are_filtered_but_results_kept() {
        assert!(is_outlier_report(
            "Found 2 outliers among 10 measurements (20.00%)"
        ));
        assert!(is_outlier_report("  1 (10.00%) high mild"));
        assert!(is_outlier_report("  2 (20.00%) low severe"));
        assert!(is_outlier_report(""));
        assert!(!is_outlier_report(
            "quadratic_op/faer/er-50 time:   [178.43 ns 217.22 ns 258.78 ns]"
        ));
        assert!(!is_outlier_report(
            "                        change: [-1.2% +0.3% +2.0%] (p = 0.70 > 0.05)"
        ));
    }

    #[test]
    fn bad_options_are_rejected_with_the_value() {
        for bad in [
            &["--backend", "lapack"][..],
            &["--family", "er,tree"],
            &["--sizes", "10,x"],
            &["--sizes", "0"],
            &["--fast"],
            &["--bench", "lin alg"],
        ] {
            let e = parse(bad).unwrap_err();
            let value = bad[bad.len() - 1];
            assert!(e.to_string().contains(value), "{e}");
        }
        assert!(parse(&["--family", "ws,grid"]).is_ok());
    }
}
