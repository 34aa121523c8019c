//! `obsblock simulate` (TEMPORARY: being written).

use super::{CliError, CliResult};

/// Arguments of `obsblock simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Run `obsblock simulate`.
pub fn run(_args: Args) -> CliResult {
    Err(CliError::new("`obsblock simulate` is not implemented yet"))
}
