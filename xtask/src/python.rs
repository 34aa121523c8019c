//! `cargo xtask python`: the Python package's tests in a fresh virtual environment. Creates
//! `target/python-venv` anew, installs the package from the checkout with its test extras
//! (`pip install ./python[test]`, which builds the Rust library through maturin), and runs
//! `pytest python/tests` against the release `obsblock` binary for the CLI comparisons.

use std::process::Command;

use crate::args::Args;
use crate::workspace::{self, describe};
use crate::{Error, Result};

const HELP: &str = "\
cargo xtask python: install the Python package into a fresh virtual environment and run its tests

Usage: cargo xtask python

  Creates target/python-venv (removing an old one), runs `pip install ./python[test]` in it
  (a source build of the bindings: maturin and the test packages come from PyPI), then
  `python -m pytest -q python/tests`. The interpreter is $PYTHON, else python3. The CLI
  comparisons use target/release/obsblock, built first (up to date, that costs nothing;
  $OBSBLOCK_BIN overrides). Within `cargo xtask ci` the paper step has just built it.
  -h, --help  this help";

/// Entry point of `cargo xtask python`.
pub fn main(items: &[String]) -> Result<()> {
    let args = Args::new("python", items);
    if args.wants_help() {
        println!("{HELP}");
        return Ok(());
    }
    args.finish()?;
    if std::env::var_os("OBSBLOCK_BIN").is_none() {
        let mut build = workspace::cargo();
        build.args(["build", "--release", "-p", "obsblock", "--bin", "obsblock"]);
        step(&mut build)?;
    }
    run()
}

/// Build the environment and run the tests (against target/release/obsblock when it exists).
pub fn run() -> Result<()> {
    let root = workspace::root();
    let venv = workspace::target_dir().join("python-venv");
    if venv.exists() {
        std::fs::remove_dir_all(&venv)
            .map_err(|e| Error::new(format!("cannot remove {}: {e}", venv.display())))?;
    }
    let python = std::env::var_os("PYTHON").unwrap_or_else(|| "python3".into());
    let mut create = Command::new(&python);
    create.args(["-m", "venv"]).arg(&venv);
    step(&mut create).map_err(|e| {
        e.hint("CI needs CPython >= 3.9 with the venv module (Debian: apt install python3-venv)")
    })?;
    let bin = venv.join("bin");
    let mut install = Command::new(bin.join("pip"));
    install
        .args(["install", "--disable-pip-version-check", "./python[test]"])
        .current_dir(&root);
    step(&mut install)?;
    let mut pytest = Command::new(bin.join("python"));
    pytest
        .args(["-m", "pytest", "-q", "python/tests"])
        .current_dir(&root);
    let binary = workspace::target_dir().join("release").join("obsblock");
    if std::env::var_os("OBSBLOCK_BIN").is_none() && binary.exists() {
        pytest.env("OBSBLOCK_BIN", &binary);
    }
    step(&mut pytest)
}

fn step(cmd: &mut Command) -> Result<()> {
    println!("xtask: {}", describe(cmd));
    workspace::run(cmd)
}
