//! Argument parsing, dispatch and error reporting shared by every subcommand.
//!
//! Contract: success exits 0; bad input or an infeasible request prints one readable message on
//! stderr (`obsblock: error: ...`, optionally a `hint:` line) and exits 2; no panic, no backtrace.

use std::fmt;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod check;
mod common;
mod design;
mod design_report;
mod generate;
mod paper;
mod place;
mod progress;
mod robustness;
mod simulate;

/// Observability-blocking control design for network synchronization dynamics.
#[derive(Debug, Parser)]
#[command(name = "obsblock", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the paper's Section IV end to end and compare with the published numbers.
    Paper(paper::Args),
    /// Spectrum, eigenvalue gaps, controllability, observability and the minimum cutset of a scenario.
    Check(check::Args),
    /// Design observability-blocking controllers for a scenario.
    #[command(after_help = design::RULES)]
    Design(design::Args),
    /// Pole placement: gain K with eig(A - B K) = poles.
    Place(place::Args),
    /// Simulate a closed loop and the adversary's view.
    Simulate(simulate::Args),
    /// How fast the blocking leaks when the true edge weights differ from the model's: the leak
    /// Jacobian and a Monte Carlo of perturbed networks.
    Robustness(robustness::Args),
    /// Write a seeded random scenario.
    Generate(generate::Args),
}

pub use obsblock::pipeline::BackendChoice;

/// A failure to report to the user: a message, an optional hint on what to do, and a kind
/// for `--json` (`bad_input` unless said otherwise).
#[derive(Debug)]
pub struct CliError {
    message: String,
    hint: Option<String>,
    kind: &'static str,
}

impl CliError {
    /// An error with a message only.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            hint: None,
            kind: "bad_input",
        }
    }

    /// Under `--json`, print the error as `{"error": {"kind", "message", "hint"}}` on stdout
    /// (it still goes to stderr as one line when returned).
    pub fn print_json_if(self, json: bool) -> Self {
        if json {
            let value = serde_json::json!({"error": {
                "kind": self.kind, "message": self.message, "hint": self.hint,
            }});
            if let Ok(text) = serde_json::to_string_pretty(&value) {
                println!("{text}");
            }
        }
        self
    }

    /// Attach a hint (what the user can do about it).
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }
}

impl CliError {
    /// A pipeline error with its kind and hint.
    pub fn pipeline(e: &obsblock::pipeline::PipelineError) -> Self {
        Self {
            message: e.to_string(),
            hint: e.hint(),
            kind: e.kind(),
        }
    }
}

impl<E: std::error::Error> From<E> for CliError {
    fn from(e: E) -> Self {
        Self::new(e.to_string())
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.message)?;
        if let Some(h) = &self.hint {
            write!(f, "\nhint: {h}")?;
        }
        Ok(())
    }
}

/// What every subcommand returns.
pub type CliResult = Result<(), CliError>;

/// Parse the command line, run the subcommand, report errors. Exit code 2 on any error.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            let _ = e.print(); // --help, --version
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // The contract's first line (`obsblock: error: ...`), then clap's usage and tips.
            let text = e.render().to_string();
            let mut lines = text.lines();
            let first = lines.next().unwrap_or_default();
            let message = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("obsblock: error: {message}");
            for line in lines {
                eprintln!("{line}");
            }
            if std::env::args().any(|a| a == "--json") {
                // A script asked for JSON: it gets the error object here too.
                let _ = CliError::new(message)
                    .with_hint("obsblock --help lists the commands and their flags")
                    .print_json_if(true);
            }
            return ExitCode::from(2);
        }
    };
    let result = progress::shown(|| match cli.command {
        Command::Paper(a) => paper::run(a),
        Command::Check(a) => check::run(a),
        Command::Design(a) => design::run(a),
        Command::Place(a) => place::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Robustness(a) => robustness::run(a),
        Command::Generate(a) => generate::run(a),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("obsblock: error: {e}");
            ExitCode::from(2)
        }
    }
}
