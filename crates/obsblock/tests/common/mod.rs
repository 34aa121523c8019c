//! Helpers shared by the CLI tests: run the `obsblock` binary and read its output.

#![allow(dead_code, clippy::unwrap_used)]

use std::process::{Command, Output};

/// Run `obsblock ARGS`.
pub fn obsblock(args: &[&str]) -> Output {
    obsblock_with(args, &[])
}

/// Run `obsblock ARGS` with these environment variables set.
pub fn obsblock_with(args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_obsblock"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .unwrap()
}

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
