//! The `obsblock` command-line program: a thin layer over the library crates.
//!
//! Every subcommand lives in its own file under `cli/`; this file only hands over to [`cli::main`].

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
