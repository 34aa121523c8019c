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

use super::common::finite;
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
    #[arg(long, default_value_t = 0.1, value_parser = finite)]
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
    /// Output format (default: `edges` when --out ends in `.edges`, else `json`).
    #[arg(long, value_enum)]
    format: Option<FormatArg>,
    /// Output file (standard output when absent).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `LO,HI` as two numbers.
fn parse_weights(text: &str) -> Result<(f64, f64), CliError> {
    let bad = || {
        CliError::new(format!("--weights `{text}` is not a range LO,HI"))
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
    let from_extension = args
        .out
        .as_ref()
        .and_then(|p| p.extension())
        .is_some_and(|e| e == "edges");
    let format = args.format.unwrap_or(if from_extension {
        FormatArg::Edges
    } else {
        FormatArg::Json
    });
    let text = match format {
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

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn parse(words: &[&str]) -> Args {
        Cli::try_parse_from(std::iter::once("generate").chain(words.iter().copied()))
            .unwrap()
            .args
    }

    /// Run with `--out` set to a temporary `file`; the file's text and the path.
    fn generate_text(words: &[&str], file: &str) -> (String, PathBuf) {
        let dir = std::env::temp_dir().join(format!("obsblock-generate-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(file);
        let mut args = parse(words);
        args.out = Some(path.clone());
        run(args).unwrap();
        (std::fs::read_to_string(&path).unwrap(), path)
    }

    fn generate_to_file(words: &[&str], file: &str) -> (String, Scenario) {
        let (text, path) = generate_text(words, file);
        let scenario = Scenario::load(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        (text, scenario)
    }

    #[test]
    fn every_family_writes_a_loadable_reproducible_scenario() {
        let cases: [&[&str]; 7] = [
            &[
                "--family",
                "er",
                "--nodes",
                "40",
                "--connected",
                "--weights",
                "0.5,2",
            ],
            &[
                "--family",
                "er",
                "--nodes",
                "40",
                "--directed",
                "--degree",
                "3",
            ],
            &[
                "--family", "ws", "--nodes", "40", "--degree", "6", "--rewire", "0.2",
            ],
            &[
                "--family",
                "ba",
                "--nodes",
                "40",
                "--disjoint",
                "--sensors",
                "5",
            ],
            &["--family", "ring", "--nodes", "40", "--directed"],
            &["--family", "path", "--nodes", "40", "--format", "edges"],
            &["--family", "grid", "--nodes", "40", "--seed", "7"],
        ];
        // The format follows the file name unless given.
        let (text, _) = generate_to_file(&["--family", "ring", "--nodes", "5"], "ring.edges");
        assert!(text.starts_with("# obsblock edge list"));
        let (text, _) = generate_text(
            &["--family", "ring", "--nodes", "5", "--format", "json"],
            "ring2.edges",
        );
        assert!(text.starts_with('{'));
        for (j, words) in cases.iter().enumerate() {
            let (text, scenario) = generate_to_file(words, &format!("case{j}"));
            assert_eq!(scenario.network().node_count(), 40, "{words:?}");
            assert_eq!(scenario.roles().actuators().len(), 2);
            // The description is the command line that regenerates the same file.
            let line = scenario.description().unwrap().to_string();
            let again: Vec<&str> = line.split_whitespace().skip(2).collect();
            let mut again = again.clone();
            if words.contains(&"edges") {
                again.extend(["--format", "edges"]);
            }
            let (text2, _) = generate_to_file(&again, &format!("again{j}"));
            assert_eq!(text, text2, "{line}");
        }
    }

    #[test]
    fn families_get_the_documented_parameters() {
        let er = family(&parse(&[
            "--family", "er", "--nodes", "10", "--degree", "3",
        ]))
        .unwrap();
        assert_eq!(
            er,
            Family::ErdosRenyi {
                nodes: 10,
                edges: 15,
                directed: false,
                connected: false
            }
        );
        let ba = family(&parse(&[
            "--family", "ba", "--nodes", "10", "--degree", "6",
        ]))
        .unwrap();
        assert_eq!(
            ba,
            Family::BarabasiAlbert {
                nodes: 10,
                attach: 3
            }
        );
        let grid = family(&parse(&["--family", "grid", "--nodes", "12"])).unwrap();
        assert_eq!(grid, Family::Grid { rows: 3, cols: 4 });
    }

    #[test]
    fn bad_requests_explain_themselves() {
        let err = |words: &[&str]| run(parse(words)).unwrap_err().to_string();
        assert!(
            err(&["--family", "ws", "--nodes", "10", "--directed"])
                .starts_with("--directed is not available for --family ws")
        );
        assert!(
            err(&["--family", "grid", "--nodes", "12", "--rows", "5"])
                .starts_with("--rows 5 does not divide --nodes 12")
        );
        assert!(
            err(&["--family", "er", "--nodes", "10", "--weights", "1"])
                .starts_with("--weights `1` is not a range LO,HI")
        );
        assert!(
            err(&["--family", "er", "--nodes", "10", "--weights", "0,1"])
                .starts_with("weights = 0 cannot be generated")
        );
        assert!(
            err(&["--family", "ws", "--nodes", "10", "--degree", "3"])
                .starts_with("degree = 3 cannot be generated")
        );
        let roles = err(&[
            "--family",
            "ring",
            "--nodes",
            "5",
            "--actuators",
            "3",
            "--compromised",
            "3",
        ]);
        assert!(
            roles.contains("but the network has 5\nhint: lower --actuators"),
            "{roles}"
        );
    }
}
