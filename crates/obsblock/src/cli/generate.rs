//! `obsblock generate` (TEMPORARY: being written).

use super::{CliError, CliResult};

/// Arguments of `obsblock generate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `obsblock generate`.
pub fn run(_args: Args) -> CliResult {
    Err(CliError::new("`obsblock generate` is not implemented yet"))
}
