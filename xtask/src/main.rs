//! `cargo xtask`: project automation for obsblock, std-only apart from `serde_json` for
//! criterion's result files.
//!
//! Commands (each has `--help`):
//! - `cargo xtask ci`: everything `.ci/run` checks, in order, with a timing summary.
//! - `cargo xtask snapshots [--review | --accept | --reject | --check]`: insta snapshot
//!   maintenance without cargo-insta (delegates to it when installed).
//! - `cargo xtask bench [--quick] [--backend ..] [--family ..] [--sizes ..] [--out DIR]`: the
//!   criterion suite with a progress line and a markdown/CSV summary with growth exponents.
//! - `cargo xtask python`: the Python package's tests in a fresh virtual environment.
//! - `cargo xtask fuzz --minutes N`: the long run of the fuzz harness.

mod args;
mod bench;
mod ci;
mod fit;
mod fuzz;
mod progress;
mod python;
mod results;
mod snapdiff;
mod snapfiles;
mod snapshots;
mod summary;
mod workspace;

use std::fmt;
use std::process::ExitCode;

/// A failed xtask command: what went wrong and what to do about it.
#[derive(Debug)]
pub struct Error {
    message: String,
    hint: Option<String>,
}

impl Error {
    /// An error with a message only.
    pub fn new(message: impl Into<String>) -> Error {
        Error {
            message: message.into(),
            hint: None,
        }
    }

    /// Adds a hint saying how to fix it.
    pub fn hint(mut self, hint: impl Into<String>) -> Error {
        self.hint = Some(hint.into());
        self
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)?;
        if let Some(hint) = &self.hint {
            write!(f, "\n  hint: {hint}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Error {}

/// Result of an xtask step.
pub type Result<T> = std::result::Result<T, Error>;

const USAGE: &str = "\
cargo xtask: obsblock project automation

Usage: cargo xtask <COMMAND> [OPTIONS]

Commands:
  ci         run every CI check in order (what .ci/run runs)
  snapshots  run the insta snapshot tests; review, accept, reject or check pending snapshots
  bench      run the criterion benchmarks and write a summary table with growth exponents
  python     install the Python package into a fresh virtual environment and run its tests
  fuzz       run the fuzz harness (mutated scenarios, options, place systems) for N minutes

Run `cargo xtask <COMMAND> --help` for the options of a command.";

fn main() -> ExitCode {
    let mut argv = std::env::args().skip(1);
    let command = argv.next();
    let rest: Vec<String> = argv.collect();
    let outcome = match command.as_deref() {
        Some("ci") => ci::main(&rest),
        Some("snapshots") => snapshots::main(&rest),
        Some("bench") => bench::main(&rest),
        Some("python") => python::main(&rest),
        Some("fuzz") => fuzz::main(&rest),
        None | Some("-h" | "--help" | "help") => {
            println!("{USAGE}");
            Ok(())
        }
        Some(other) => Err(Error::new(format!("unknown command `{other}`")).hint(
            "the commands are ci, snapshots, bench, python and fuzz; see `cargo xtask --help`",
        )),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e}");
            ExitCode::FAILURE
        }
    }
}
