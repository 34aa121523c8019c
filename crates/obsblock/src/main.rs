//! The `obsblock` command-line program: a thin layer over the library crates.
//!
//! Every subcommand lives in its own file under `cli/`; this file only hands over to [`cli::main`].

mod cli;

/// Large arrays on transparent huge pages: 18% off a 10^7-node design (obsblock-graph's memory.rs).
#[global_allocator]
static ALLOCATOR: obsblock_graph::LargePages = obsblock_graph::LargePages;

fn main() -> std::process::ExitCode {
    cli::main()
}
