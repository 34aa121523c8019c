//! `obsblock place` (TEMPORARY: being written).

use super::{CliError, CliResult};

/// Arguments of `obsblock place`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `obsblock place`.
pub fn run(_args: Args) -> CliResult {
    Err(CliError::new("`obsblock place` is not implemented yet"))
}
