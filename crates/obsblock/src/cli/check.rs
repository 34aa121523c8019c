//! `obsblock check` (TEMPORARY: being written).

use super::{CliError, CliResult};

/// Arguments of `obsblock check`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `obsblock check`.
pub fn run(_args: Args) -> CliResult {
    Err(CliError::new("`obsblock check` is not implemented yet"))
}
