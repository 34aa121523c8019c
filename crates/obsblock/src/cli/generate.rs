//! `obsblock generate`: write a seeded random scenario (network, weights, roles) as JSON or as an
//! edge list. A thin layer over `obsblock_graph::generate`; the same arguments and seed give the
//! same file on every platform.
//!
//! Everything is drawn from one `Rng` seeded with `--seed`, in this order: the network, then the
//! weights (when `--weights` is given), then the roles.

use std::io::Write;
use std::path::PathBuf;

use clap::ValueEnum;
use obsblock_graph::generate::{
    Family, RoleOverlap, grid_dimensions, random_roles, random_weights,
};
use obsblock_graph::{Rng, Scenario};

use super::{CliError, CliResult};

/// Network families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FamilyArg {
    /// Erdős–Rényi G(n, M) with M = n * degree / 2 edges (n * degree arcs when directed).
    Er,
    /// Watts–Strogatz: ring lattice of degree `--degree`, rewired with probability `--rewire`.
    Ws,
    /// Barabási–Albert: each new node brings `--degree / 2` edges (mean degree about `--degree`).
    Ba,
    /// The cycle 1 - 2 - ... - n.
    Ring,
    /// The path 1 - 2 - ... - n.
    Path,
    /// A rows x cols 4-neighbour grid with rows * cols = `--nodes`.
    Grid,
}

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// A JSON scenario (`obsblock check FILE` reads it).
    Json,
    /// The compact edge-list text format, for very large networks.
    Edges,
}

/// Arguments of `obsblock generate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Network family.
    #[arg(long, value_enum)]
    family: FamilyArg,
    /// Number of nodes.
    #[arg(long)]
    nodes: usize,
    /// One-way edges (er, ring, path only).
    #[arg(long)]
    directed: bool,
    /// Force a connected network (er only; strongly connected when directed).
    #[arg(long)]
    connected: bool,
    /// Mean degree (er: 2M/n, or M/n when directed; ws: lattice degree, even; ba: twice the edges per new node).
    #[arg(long, default_value_t = 4)]
    degree: usize,
    /// Rewiring probability (ws only).
    #[arg(long, default_value_t = 0.1)]
    rewire: f64,
    /// Grid rows (grid only; default: the largest divisor of --nodes not above its square root).
    #[arg(long)]
    rows: Option<usize>,
    /// Random edge weights uniform in [LO, HI) instead of unit weights, e.g. `--weights 0.5,2`.
    #[arg(long, value_name = "LO,HI")]
    weights: Option<String>,
    /// Number of actuation nodes.
    #[arg(long, default_value_t = 2)]
    actuators: usize,
    /// Number of operator sensors (drawn from all nodes unless --disjoint).
    #[arg(long, default_value_t = 3)]
    sensors: usize,
    /// Number of compromised nodes (never actuators).
    #[arg(long, default_value_t = 2)]
    compromised: usize,
    /// Make actuators, sensors and compromised nodes pairwise disjoint.
    #[arg(long)]
    disjoint: bool,
    /// Seed of the random generator.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::Json)]
    format: FormatArg,
    /// Output file (standard output when absent).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `LO,HI` as two numbers.
fn parse_weights(text: &str) -> Result<(f64, f64), CliError> {
    let bad = || {
        CliError::new(format!("--weights {text:?} is not a range LO,HI"))
            .with_hint("give two positive numbers separated by a comma, e.g. --weights 0.5,2")
    };
    let (lo, hi) = text.split_once(',').ok_or_else(bad)?;
    Ok((
        lo.trim().parse().map_err(|_| bad())?,
        hi.trim().parse().map_err(|_| bad())?,
    ))
}

/// The family with its parameters, from the command line.
fn family(args: &Args) -> Result<Family, CliError> {
    let n = args.nodes;
    if args.directed
        && !matches!(
            args.family,
            FamilyArg::Er | FamilyArg::Ring | FamilyArg::Path
        )
    {
        let tag = args
            .family
            .to_possible_value()
            .map_or_else(String::new, |v| v.get_name().to_string());
        return Err(
            CliError::new(format!("--directed is not available for --family {tag}"))
                .with_hint("directed networks come from er, ring and path"),
        );
    }
    Ok(match args.family {
        FamilyArg::Er => {
            let edges = if args.directed {
                n.saturating_mul(args.degree)
            } else {
                n.saturating_mul(args.degree) / 2
            };
            Family::ErdosRenyi {
                nodes: n,
                edges,
                directed: args.directed,
                connected: args.connected,
            }
        }
        FamilyArg::Ws => Family::WattsStrogatz {
            nodes: n,
            degree: args.degree,
            rewire: args.rewire,
        },
        FamilyArg::Ba => Family::BarabasiAlbert {
            nodes: n,
            attach: args.degree / 2,
        },
        FamilyArg::Ring => Family::Ring {
            nodes: n,
            directed: args.directed,
        },
        FamilyArg::Path => Family::Path {
            nodes: n,
            directed: args.directed,
        },
        FamilyArg::Grid => {
            let rows = match args.rows {
                Some(r) => r,
                None => grid_dimensions(n).0,
            };
            if rows == 0 || !n.is_multiple_of(rows) {
                return Err(
                    CliError::new(format!("--rows {rows} does not divide --nodes {n}"))
                        .with_hint("a grid has rows * cols nodes; pick --rows dividing --nodes"),
                );
            }
            Family::Grid {
                rows,
                cols: n / rows,
            }
        }
    })
}

/// The command line that regenerates the scenario (only the options that shaped it).
fn command_line(args: &Args, family: &Family) -> String {
    let mut line = format!(
        "obsblock generate --family {} --nodes {}",
        family.tag(),
        args.nodes
    );
    match family {
        Family::ErdosRenyi { .. } => line.push_str(&format!(" --degree {}", args.degree)),
        Family::WattsStrogatz { .. } => line.push_str(&format!(
            " --degree {} --rewire {}",
            args.degree, args.rewire
        )),
        Family::BarabasiAlbert { .. } => line.push_str(&format!(" --degree {}", args.degree)),
        Family::Grid { rows, .. } => line.push_str(&format!(" --rows {rows}")),
        Family::Ring { .. } | Family::Path { .. } => {}
    }
    for (flag, on) in [
        (" --directed", args.directed),
        (" --connected", args.connected),
    ] {
        if on {
            line.push_str(flag);
        }
    }
    if let Some(w) = &args.weights {
        line.push_str(&format!(" --weights {w}"));
    }
    line.push_str(&format!(
        " --actuators {} --sensors {} --compromised {}{} --seed {}",
        args.actuators,
        args.sensors,
        args.compromised,
        if args.disjoint { " --disjoint" } else { "" },
        args.seed
    ));
    line
}

/// Run `obsblock generate`.
pub fn run(args: Args) -> CliResult {
    let family = family(&args)?;
    let mut rng = Rng::seed_from_u64(args.seed);
    let mut network = family.generate(&mut rng)?;
    if let Some(text) = &args.weights {
        let (lo, hi) = parse_weights(text)?;
        network = random_weights(&mut rng, &network, lo, hi)?;
    }
    let overlap = if args.disjoint {
        RoleOverlap::Disjoint
    } else {
        RoleOverlap::SensorsAnywhere
    };
    let roles = random_roles(
        &mut rng,
        &network,
        args.actuators,
        args.sensors,
        args.compromised,
        overlap,
    )
    .map_err(|e| {
        CliError::from(e)
            .with_hint("lower --actuators, --sensors or --compromised, or raise --nodes")
    })?;
    let name = format!(
        "{}-n{}-seed{}",
        family.tag(),
        network.node_count(),
        args.seed
    );
    let scenario = Scenario::new(network, roles)?
        .with_name(name)
        .with_description(command_line(&args, &family));
    let text = match args.format {
        FormatArg::Json => scenario.to_json_string_pretty(),
        FormatArg::Edges => scenario.to_edge_list_string(),
    };
    match &args.out {
        Some(path) => std::fs::write(path, text)
            .map_err(|e| CliError::new(format!("cannot write {}: {e}", path.display()))),
        None => match std::io::stdout().lock().write_all(text.as_bytes()) {
            // A closed pipe (`obsblock generate ... | head`) is not an error.
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::new(format!(
                "cannot write to standard output: {e}"
            ))),
            _ => Ok(()),
        },
    }
}
