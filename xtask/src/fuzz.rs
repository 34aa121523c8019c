//! `cargo xtask fuzz --minutes N [--seed S]`: the long run of the fuzz harness
//! (`tests/tests/fuzz`): seeded mutations of scenarios, options and `place` systems against the
//! error contract, for N minutes. Failures are written to `target/fuzz-failures/`; keep each as
//! a corpus file in `tests/fuzz-corpus/` once fixed.

use crate::args::Args;
use crate::workspace::{self, describe};
use crate::{Error, Result};

const HELP: &str = "\
cargo xtask fuzz: run the fuzz harness for a while

Usage: cargo xtask fuzz [--minutes N] [--seed S]

  --minutes N  how long (default 10)
  --seed S     the campaign's seed (default 2; CI's short run uses 1)
  -h, --help   this help

Runs `cargo test --release -p obsblock-tests --test fuzz -- --ignored fuzz_long`. Each case is a
seeded mutation of a scenario (JSON or edge list) with random options, or a random `place`
system; the contract is a typed error with a readable message, or a certified, finite result,
within 20 s. Failing cases go to target/fuzz-failures/ with the reason.";

/// Entry point of `cargo xtask fuzz`.
pub fn main(items: &[String]) -> Result<()> {
    let mut args = Args::new("fuzz", items);
    if args.wants_help() {
        println!("{HELP}");
        return Ok(());
    }
    let minutes: f64 = match args.value("--minutes")? {
        None => 10.0,
        Some(m) => m
            .parse()
            .ok()
            .filter(|m: &f64| m.is_finite() && *m > 0.0)
            .ok_or_else(|| Error::new(format!("--minutes {m}: give a positive number")))?,
    };
    let seed: u64 = match args.value("--seed")? {
        None => 2,
        Some(s) => s
            .parse()
            .map_err(|_| Error::new(format!("--seed {s}: give a whole number")))?,
    };
    args.finish()?;
    let mut cmd = workspace::cargo();
    cmd.args([
        "test",
        "--release",
        "-p",
        "obsblock-tests",
        "--test",
        "fuzz",
        "--",
    ])
    .args(["--ignored", "fuzz_long", "--nocapture"])
    .env(
        "OBSBLOCK_FUZZ_SECONDS",
        format!("{}", (minutes * 60.0).round() as u64),
    )
    .env("OBSBLOCK_FUZZ_SEED", seed.to_string());
    println!("xtask: {} ({minutes} min, seed {seed})", describe(&cmd));
    workspace::run(&mut cmd)
}
