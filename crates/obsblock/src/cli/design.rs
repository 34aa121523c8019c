//! `obsblock design` (TEMPORARY: being written).

use super::{CliError, CliResult};

/// Arguments of `obsblock design`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `obsblock design`.
pub fn run(_args: Args) -> CliResult {
    Err(CliError::new("`obsblock design` is not implemented yet"))
}
