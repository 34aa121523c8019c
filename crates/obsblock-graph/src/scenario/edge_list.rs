//! The edge-list text format, for networks with millions of edges: header lines, then one edge per
//! line. Read and written in O(nodes + edges).
//!
//! ```text
//! # obsblock edge list (1-based node ids); blank lines and '#' comments are ignored
//! name paper
//! nodes 11
//! directed false
//! actuators 1 2
//! sensors 4 5 6 7 8
//! compromised 7 9 10 11
//! edges
//! 1 4
//! 2 3 0.5
//! ```
//! Header keywords: `nodes` (required), `directed` (`true`/`false`, default `false`), `name`
//! (rest of the line), `description` (rest of the line), `actuators`, `sensors`, `compromised`
//! (node ids separated by spaces; `sensors` may be empty or absent). The line `edges` ends the
//! header; each following line is `from to` or `from to weight`. The format carries the network
//! and the roles only: design and simulation settings live in JSON scenarios.

use std::fmt::Write;

use super::{Scenario, ScenarioError};
use crate::error::{Role, RoleError};
use crate::network::{Edge, Network};
use crate::roles::Roles;

fn err(line: usize, message: impl Into<String>) -> ScenarioError {
    ScenarioError::EdgeList {
        line,
        message: message.into(),
    }
}

/// Header values collected before the `edges` line.
#[derive(Default)]
struct Header {
    name: Option<String>,
    description: Option<String>,
    nodes: Option<usize>,
    directed: bool,
    roles: [Option<(usize, Vec<u64>)>; 3],
}

/// The words of an edge line (none for a blank or comment line).
fn edge_words(raw: &str) -> std::str::SplitAsciiWhitespace<'_> {
    raw.split('#').next().unwrap_or("").split_ascii_whitespace()
}

/// The 1-based line of edge `position` (0-based) of a list whose `edges` line is `edges_line`:
/// the lines are counted again here, on the error path only, rather than kept for every edge
/// (at 3 * 10^7 edges, 240 MB).
fn edge_line(text: &str, edges_line: usize, position: usize) -> usize {
    text.lines()
        .enumerate()
        .skip(edges_line)
        .filter(|(_, raw)| edge_words(raw).next().is_some())
        .nth(position)
        .map_or(edges_line, |(i, _)| i + 1)
}

/// A 1-based id as a 0-based node, or an error naming the line.
fn id_to_node(line: usize, what: &str, id: u64, n: usize) -> Result<usize, ScenarioError> {
    if id == 0 || id > n as u64 {
        return Err(err(
            line,
            format!("{what}node {id} is out of range 1..={n}"),
        ));
    }
    Ok((id - 1) as usize)
}

fn role_slot(keyword: &str) -> Option<(usize, Role)> {
    match keyword {
        "actuators" => Some((0, Role::Actuators)),
        "sensors" => Some((1, Role::Sensors)),
        "compromised" => Some((2, Role::Compromised)),
        _ => None,
    }
}

fn parse_ids(
    line: usize,
    words: std::str::SplitAsciiWhitespace<'_>,
) -> Result<Vec<u64>, ScenarioError> {
    words
        .map(|w| {
            w.parse::<u64>().map_err(|_| {
                err(
                    line,
                    format!("{} is not a node id (a positive integer)", quoted(w)),
                )
            })
        })
        .collect()
}

impl Scenario {
    /// Parse the edge-list text format (see the module docs of [`crate::scenario`]).
    ///
    /// # Errors
    /// [`ScenarioError::EdgeList`] naming the 1-based line; node and role errors name the line too.
    pub fn from_edge_list_str(text: &str) -> Result<Scenario, ScenarioError> {
        let text = super::without_bom(text);
        let mut header = Header::default();
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
        let mut edges_line = None;
        for (ln, raw) in lines.by_ref() {
            let trimmed = raw.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            let (keyword, free_text) = trimmed
                .split_once(char::is_whitespace)
                .unwrap_or((trimmed, ""));
            // Free text (name, description) may contain '#'; elsewhere it starts a comment.
            let rest = free_text.split('#').next().unwrap_or("");
            match keyword {
                "edges" => {
                    edges_line = Some(ln);
                    break;
                }
                "name" => header.name = Some(free_text.trim().to_string()),
                "description" => header.description = Some(free_text.trim().to_string()),
                "nodes" => {
                    let n: usize = rest.trim().parse().map_err(|_| {
                        err(ln, format!("nodes {}: expected a count", quoted(rest)))
                    })?;
                    if n == 0 || n >= 1 << 32 {
                        return Err(err(
                            ln,
                            format!("nodes {n}: give between 1 and 2^32 - 1 nodes"),
                        ));
                    }
                    header.nodes = Some(n);
                }
                "directed" => {
                    header.directed = match rest.trim() {
                        "true" => true,
                        "false" => false,
                        other => {
                            return Err(err(
                                ln,
                                format!("directed {}: expected true or false", quoted(other)),
                            ));
                        }
                    }
                }
                k if k.starts_with(|c: char| c.is_ascii_digit()) => {
                    return Err(err(
                        ln,
                        "expected the line `edges` before the first edge line",
                    ));
                }
                k => match role_slot(k) {
                    Some((slot, role)) => {
                        if header.roles[slot].is_some() {
                            return Err(err(ln, format!("{role} given twice")));
                        }
                        header.roles[slot] =
                            Some((ln, parse_ids(ln, rest.split_ascii_whitespace())?));
                    }
                    None => {
                        return Err(err(
                            ln,
                            format!(
                                "unknown header line {}; expected nodes, directed, name, description, actuators, sensors, compromised or edges",
                                quoted(k)
                            ),
                        ));
                    }
                },
            }
        }
        let n = header
            .nodes
            .ok_or_else(|| err(1, "missing header line `nodes N`"))?;
        let Some(edges_line) = edges_line else {
            return Err(err(
                text.lines().count().max(1),
                "missing the line `edges` that starts the edge list",
            ));
        };
        let mut edges = Vec::new();
        for (ln, raw) in lines {
            let mut words = edge_words(raw);
            let Some(first) = words.next() else { continue };
            let parse_id = |w: &str| {
                w.parse::<u64>()
                    .map_err(|_| err(ln, format!("{} is not a node id", quoted(w))))
            };
            let from = parse_id(first)?;
            let to = parse_id(
                words
                    .next()
                    .ok_or_else(|| err(ln, "an edge line is `from to [weight]`"))?,
            )?;
            let weight = match words.next() {
                None => 1.0,
                Some(w) => w
                    .parse::<f64>()
                    .map_err(|_| err(ln, format!("{} is not a weight", quoted(w))))?,
            };
            if words.next().is_some() {
                return Err(err(
                    ln,
                    "an edge line is `from to [weight]`; extra words found",
                ));
            }
            let from = id_to_node(ln, "", from, n)?;
            let to = id_to_node(ln, "", to, n)?;
            edges.push(Edge::new(from, to, weight));
        }
        super::validate::enough_edges(n, edges.len())
            .map_err(|m| ScenarioError::field("nodes", m))?;
        let network = Network::from_edges(n, header.directed, edges).map_err(|e| {
            match e.edge_position() {
                Some(p) => err(edge_line(text, edges_line, p), e.to_string()),
                None => ScenarioError::Network(e),
            }
        })?;
        let mut sets: [Vec<usize>; 3] = Default::default();
        for (slot, role) in [
            (0, Role::Actuators),
            (1, Role::Sensors),
            (2, Role::Compromised),
        ] {
            match &header.roles[slot] {
                Some((ln, ids)) => {
                    sets[slot] = ids
                        .iter()
                        .map(|&id| id_to_node(*ln, &format!("{role}: "), id, n))
                        .collect::<Result<_, _>>()?;
                }
                None if role != Role::Sensors => {
                    return Err(err(1, format!("missing header line `{role} ...`")));
                }
                None => {}
            }
        }
        let roles = Roles::new(&network, &sets[0], &sets[1], &sets[2]).map_err(|e| {
            let role = match &e {
                RoleError::Empty { role }
                | RoleError::NodeOutOfRange { role, .. }
                | RoleError::Repeated { role, .. } => *role,
            };
            let slot = [Role::Actuators, Role::Sensors, Role::Compromised]
                .iter()
                .position(|r| *r == role)
                .unwrap_or(0);
            err(
                header.roles[slot].as_ref().map_or(1, |(ln, _)| *ln),
                e.to_string(),
            )
        })?;
        let mut scenario = Scenario::new(network, roles)?;
        scenario.name = header.name;
        scenario.description = header.description;
        Ok(scenario)
    }

    /// The network and roles in the edge-list format (design and simulation settings are not
    /// part of it). Weights are omitted when 1.
    pub fn to_edge_list_string(&self) -> String {
        let net = &self.network;
        let mut out = String::with_capacity(64 + 14 * net.edge_count());
        out.push_str("# obsblock edge list (1-based node ids)\n");
        for (keyword, value) in [("name", &self.name), ("description", &self.description)] {
            if let Some(v) = value {
                let _ = writeln!(out, "{keyword} {}", v.replace(['\n', '\r'], " "));
            }
        }
        let _ = writeln!(
            out,
            "nodes {}\ndirected {}",
            net.node_count(),
            net.is_directed()
        );
        for role in [Role::Actuators, Role::Sensors, Role::Compromised] {
            let _ = write!(out, "{role}");
            for v in self.roles.nodes_of(role) {
                let _ = write!(out, " {}", v + 1);
            }
            out.push('\n');
        }
        out.push_str("edges\n");
        for e in net.edges() {
            if e.weight == 1.0 {
                let _ = writeln!(out, "{} {}", e.from + 1, e.to + 1);
            } else {
                let _ = writeln!(out, "{} {} {:?}", e.from + 1, e.to + 1, e.weight);
            }
        }
        out
    }
}

/// A word of the file for a message, in backquotes ([`super::visible`]).
fn quoted(word: &str) -> String {
    format!("`{}`", super::visible(word))
}
