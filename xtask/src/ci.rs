//! `cargo xtask ci`: the CI pipeline, step by step, stopping at the first failure, with a
//! timing summary. `.ci/run` only checks the toolchain and then runs this, so the two agree.

use std::time::{Duration, Instant};

use crate::args::Args;
use crate::workspace::{self, format_duration};
use crate::{Error, Result, bench, snapshots};

const HELP: &str = "\
cargo xtask ci: run every CI check in order, stop at the first failure

Usage: cargo xtask ci [--list | --keep-going]

  --list        print the steps without running them
  --keep-going  run every step even after a failure, then fail if any failed (for a full
                picture and step timings; .ci/run stops at the first failure)
  -h, --help    this help

Steps:
STEPS
The release-mode steps (bench, paper) share one build: both use cargo's `bench` profile and the
same package selection (-p obsblock-benches -p obsblock), so features unify identically; the
paper step builds the binary that way and runs it from target/release/.";

/// One CI step.
struct Step {
    title: &'static str,
    action: Action,
}

enum Action {
    Cargo(&'static [&'static str]),
    Snapshots,
    QuickBench,
    Paper,
    Python,
}

const STEPS: [Step; 9] = [
    Step {
        title: "cargo fmt --all --check",
        action: Action::Cargo(&["fmt", "--all", "--check"]),
    },
    Step {
        title: "cargo clippy --workspace --all-targets -- -D warnings",
        action: Action::Cargo(&[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ]),
    },
    Step {
        title: "cargo test --release",
        action: Action::Cargo(&["test", "--release"]),
    },
    Step {
        title: "cargo test --release -p xtask -p obsblock-benches",
        action: Action::Cargo(&["test", "--release", "-p", "xtask", "-p", "obsblock-benches"]),
    },
    Step {
        title: "cargo test --release -p obsblock-linalg --no-default-features",
        action: Action::Cargo(&[
            "test",
            "--release",
            "-p",
            "obsblock-linalg",
            "--no-default-features",
        ]),
    },
    Step {
        title: "cargo xtask snapshots --check",
        action: Action::Snapshots,
    },
    Step {
        title: "cargo xtask bench --quick",
        action: Action::QuickBench,
    },
    Step {
        title: "obsblock paper (the main job, on the bench build)",
        action: Action::Paper,
    },
    Step {
        title: "cargo xtask python (pytest python/tests in a fresh virtual environment)",
        action: Action::Python,
    },
];

fn step_list() -> String {
    STEPS
        .iter()
        .enumerate()
        .map(|(i, s)| format!("  {}. {}", i + 1, s.title))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Entry point of `cargo xtask ci`.
pub fn main(items: &[String]) -> Result<()> {
    let mut args = Args::new("ci", items);
    if args.wants_help() {
        println!("{}", HELP.replace("STEPS", &step_list()));
        return Ok(());
    }
    let list = args.flag("--list");
    let keep_going = args.flag("--keep-going");
    args.finish()?;
    if list {
        println!("{}", step_list());
        return Ok(());
    }
    run_all(keep_going)
}

fn run_step(step: &Step) -> Result<()> {
    match step.action {
        Action::Cargo(args) => workspace::run(workspace::cargo().args(args)),
        Action::Snapshots => snapshots::check(),
        Action::QuickBench => bench::run(&bench::Options::quick()),
        Action::Paper => paper(),
        Action::Python => crate::python::run(),
    }
}

/// The main job (`cargo run --release -p obsblock -- paper` in the README) on the bench step's
/// build: same profile and package selection, then the binary from `target/release/`.
fn paper() -> Result<()> {
    let mut build = workspace::cargo();
    build
        .args(["build", "--profile", "bench"])
        .args(bench::RELEASE_PACKAGES)
        .args(["--bench", "*", "--bin", "obsblock"]);
    println!("xtask: {}", workspace::describe(&build));
    workspace::run(&mut build)?;
    let binary = workspace::target_dir()
        .join("release")
        .join(format!("obsblock{}", std::env::consts::EXE_SUFFIX));
    let mut run = std::process::Command::new(&binary);
    run.arg("paper").current_dir(workspace::root());
    println!("xtask: {} paper", binary.display());
    workspace::run(&mut run)
}

fn run_all(keep_going: bool) -> Result<()> {
    let start = Instant::now();
    let mut timings: Vec<(&str, Duration, bool)> = Vec::new();
    let mut failures = Vec::new();
    for (i, step) in STEPS.iter().enumerate() {
        println!("\n==> [{}/{}] {}", i + 1, STEPS.len(), step.title);
        let t = Instant::now();
        let outcome = run_step(step);
        timings.push((step.title, t.elapsed(), outcome.is_ok()));
        if let Err(e) = outcome {
            eprintln!("xtask: error: {e}");
            failures.push(step.title);
            if !keep_going {
                break;
            }
        }
    }
    println!(
        "\n{}",
        render_timings(&timings, start.elapsed(), STEPS.len())
    );
    match failures.as_slice() {
        [] => {
            println!("CI passed");
            Ok(())
        }
        [one] => Err(Error::new(format!("CI failed at `{one}`"))),
        many => Err(Error::new(format!(
            "CI failed at {} steps: {}",
            many.len(),
            many.iter()
                .map(|t| format!("`{t}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// The timing summary: one line per step run, then the total and the steps not reached.
fn render_timings(timings: &[(&str, Duration, bool)], total: Duration, steps: usize) -> String {
    let width = timings.iter().map(|t| t.0.len()).max().unwrap_or(0);
    let mut out = String::from("CI timing summary:\n");
    for (title, d, ok) in timings {
        let mark = if *ok { "ok  " } else { "FAIL" };
        out.push_str(&format!(
            "  {mark} {title:<width$}  {:>9}\n",
            format_duration(*d)
        ));
    }
    let skipped = steps - timings.len();
    out.push_str(&format!("  total {}", format_duration(total)));
    if skipped > 0 {
        out.push_str(&format!(" ({skipped} step(s) not run)"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_summary_marks_failure_and_skipped_steps() {
        let t = [
            ("cargo fmt --all --check", Duration::from_secs(2), true),
            ("cargo test --release", Duration::from_secs(75), false),
        ];
        let s = render_timings(&t, Duration::from_secs(77), 7);
        assert!(
            s.contains("  ok   cargo fmt --all --check       2.0s"),
            "{s}"
        );
        assert!(
            s.contains("  FAIL cargo test --release         1m15s"),
            "{s}"
        );
        assert!(s.ends_with("total 1m17s (5 step(s) not run)"), "{s}");
    }

    #[test]
    fn steps_keep_the_readme_test_command_and_their_titles_match() {
        // README.md's test command, and the members it leaves out.
        assert!(STEPS.iter().any(|s| s.title == "cargo test --release"));
        let readme = include_str!("../../README.md");
        assert!(
            readme
                .lines()
                .take(8)
                .any(|l| l.starts_with("cargo test --release "))
        );
        for s in &STEPS {
            if let Action::Cargo(args) = s.action {
                assert_eq!(s.title, format!("cargo {}", args.join(" ")));
            }
        }
    }
}
