//! `obsblock paper` (TEMPORARY: being written).

use super::{CliError, CliResult};

/// Arguments of `obsblock paper`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `obsblock paper`.
pub fn run(_args: Args) -> CliResult {
    Err(CliError::new("`obsblock paper` is not implemented yet"))
}
