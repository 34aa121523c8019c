//! Scenario files: a network, its node roles, and optionally what to design and simulate.
//!
//! # JSON shape (1-based node ids)
//! ```json
//! {
//!   "name": "paper", "description": "optional free text",
//!   "network": {"nodes": 11, "directed": false, "edges": [[1, 4], [2, 3, 0.5]]},
//!   "actuators": [1, 2], "sensors": [4, 5, 6, 7, 8], "compromised": [7, 9, 10, 11],
//!   "design": {
//!     "lambda_p": 0.1983,            // or "mode_index": 2 (1-based, ascending spectrum)
//!                                    // or "block": [0.1983, [0.5, 0.25]] (several at once)
//!     "lambda_d": [0, 0.1983, [0.5, 0.25]],
//!     "observer_poles": [-1, -2],    // one per node
//!     "local_sensors": {"1": [1, 4], "2": [2, 3]},
//!     "blocking": "auto"             // "auto" | "compromised" | "cutset"
//!   },
//!   "simulation": {"t_end": 20.0, "dt": 0.01, "x0": [1, 0]}
//! }
//! ```
//! `directed` defaults to `false`, an edge without weight has weight 1, `sensors` defaults to
//! empty, `design` and `simulation` and each of their fields are optional. A complex number is a
//! plain number or `[re, im]`. Unknown keys are errors. Syntax errors name line and column;
//! semantic errors name the field, e.g. `actuators, entry 3: node 12 is out of range 1..=11`
//! (entries, edges and node ids all 1-based).
//!
//! # Edge-list text format
//! For networks too large to read comfortably as JSON (see [`Scenario::from_edge_list_str`]).
//!
//! # Built-in scenarios
//! [`Scenario::builtin`]: `paper`, `paper-observer`, `paper-distributed` (Section IV of the paper).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::C64;
use crate::error::{GraphError, RoleError};
use crate::network::Network;
use crate::roles::Roles;

mod builtin;
mod edge_list;
mod file;
mod validate;
mod write;

/// Which nodes the controller makes the blocked mode vanish at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Blocking {
    /// Use a minimum cutset when it needs fewer actuators than the compromised set, else the
    /// compromised nodes.
    #[default]
    Auto,
    /// Block at the compromised nodes themselves (Algorithm 1 as stated).
    Compromised,
    /// Block at a minimum vertex cutset (Corollaries 1 and 3); fails if none exists.
    Cutset,
}

impl Blocking {
    /// The spelling used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Blocking::Auto => "auto",
            Blocking::Compromised => "compromised",
            Blocking::Cutset => "cutset",
        }
    }
}

/// Which open-loop mode to block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModeChoice {
    /// The eigenvalue `lambda_p` of `L` (as printed, e.g. 0.1983: a designer matches it to the
    /// nearest eigenvalue).
    Eigenvalue(C64),
    /// The index into the spectrum of `L` sorted ascending by real part (0-based here, 1-based as
    /// `mode_index` in files).
    Index(usize),
}

/// What to design (0-based nodes). Every part is optional; a designer fills in its defaults.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DesignSpec {
    /// The mode to block (`lambda_p` or `mode_index`).
    pub mode: Option<ModeChoice>,
    /// Several eigenvalues of `L` to block at once (`block`), each matched to the nearest
    /// eigenvalue; a complex value stands for its conjugate pair. Exclusive with `mode`.
    pub block: Option<Vec<C64>>,
    /// `Lambda_D`: the eigenvalues output feedback preserves (Algorithm 1).
    pub lambda_d: Option<Vec<C64>>,
    /// Observer poles, one per node (eigenvalues of `-(L + K C_O)`).
    pub observer_poles: Option<Vec<C64>>,
    /// Per actuation node, the nodes its local observer measures (`C_Oi`), for distributed observers.
    pub local_sensors: Option<BTreeMap<usize, Vec<usize>>>,
    /// Where to block.
    pub blocking: Blocking,
}

impl DesignSpec {
    /// Whether nothing is specified.
    pub fn is_empty(&self) -> bool {
        *self == DesignSpec::default()
    }
}

/// Simulation settings; every part optional.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimulationSpec {
    /// End time (`> 0`).
    pub t_end: Option<f64>,
    /// Output/integration step (`> 0`, at most `t_end`).
    pub dt: Option<f64>,
    /// Initial state, one entry per node.
    pub x0: Option<Vec<f64>>,
}

/// A scenario file that cannot be read, parsed or validated.
#[derive(Debug)]
pub enum ScenarioError {
    /// The file could not be read or written.
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// Not valid JSON, or not the scenario shape (serde_json names line and column).
    Json(serde_json::Error),
    /// A line of an edge-list file that cannot be read.
    EdgeList {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A value that parses but does not make sense, at a named place (`design.mode_index`).
    Field {
        /// Where: a field, and a 1-based entry or edge in it (`actuators, entry 3`,
        /// `design.local_sensors."3"`).
        path: String,
        /// What is wrong and what would be right.
        message: String,
    },
    /// The network is invalid (self-loop, duplicate edge, ...).
    Network(GraphError),
    /// The roles are invalid (repeated node, empty set, ...).
    Roles(RoleError),
    /// An error in a named file.
    InFile {
        /// The file.
        path: PathBuf,
        /// The error.
        error: Box<ScenarioError>,
    },
}

impl ScenarioError {
    pub(crate) fn field(path: impl Into<String>, message: impl Into<String>) -> Self {
        ScenarioError::Field {
            path: path.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScenarioError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            ScenarioError::Json(e) => write!(f, "{}", plain_json_message(&e.to_string())),
            ScenarioError::EdgeList { line, message } => write!(f, "line {line}: {message}"),
            ScenarioError::Field { path, message } => write!(f, "{path}: {message}"),
            ScenarioError::Network(e) if e.edge_position().is_some() => {
                write!(f, "network.edges, {e}")
            }
            ScenarioError::Network(e) => write!(f, "network: {e}"),
            ScenarioError::Roles(e) => write!(f, "{e}"),
            ScenarioError::InFile { path, error } => write!(f, "{}: {error}", path.display()),
        }
    }
}

impl std::error::Error for ScenarioError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ScenarioError::Io { source, .. } => Some(source),
            ScenarioError::Json(e) => Some(e),
            ScenarioError::Network(e) => Some(e),
            ScenarioError::Roles(e) => Some(e),
            ScenarioError::InFile { error, .. } => Some(error.as_ref()),
            _ => None,
        }
    }
}

impl From<GraphError> for ScenarioError {
    fn from(e: GraphError) -> Self {
        ScenarioError::Network(e)
    }
}

impl From<RoleError> for ScenarioError {
    fn from(e: RoleError) -> Self {
        ScenarioError::Roles(e)
    }
}

/// A validated scenario: a network, roles on it, and optional design and simulation settings.
///
/// Invariant: the roles, design and simulation all fit the network (node ranges, one observer pole
/// and one initial state per node, local sensors keyed by actuators).
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    name: Option<String>,
    description: Option<String>,
    network: Network,
    roles: Roles,
    design: DesignSpec,
    simulation: Option<SimulationSpec>,
}

impl Scenario {
    /// A scenario from a network and roles on it, with no design or simulation settings.
    ///
    /// # Errors
    /// [`ScenarioError::Field`] when the roles belong to a network of another size, or when the
    /// network has more than `2 * edges + 1` nodes (most of them isolated: the file it would write
    /// could not be read back).
    pub fn new(network: Network, roles: Roles) -> Result<Scenario, ScenarioError> {
        validate::enough_edges(network.node_count(), network.edge_count())
            .map_err(|m| ScenarioError::field("network.nodes", m))?;
        if roles.node_count() != network.node_count() {
            return Err(ScenarioError::field(
                "roles",
                format!(
                    "the roles are for {} nodes but the network has {}",
                    roles.node_count(),
                    network.node_count()
                ),
            ));
        }
        Ok(Scenario {
            name: None,
            description: None,
            network,
            roles,
            design: DesignSpec::default(),
            simulation: None,
        })
    }

    /// Set the name.
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// Set the description.
    pub fn with_description(mut self, description: impl Into<String>) -> Self {
        self.description = Some(description.into());
        self
    }

    /// Set the design specification, checking it against the network and roles.
    ///
    /// # Errors
    /// [`ScenarioError::Field`] naming the `design.*` field that does not fit.
    pub fn with_design(mut self, design: DesignSpec) -> Result<Self, ScenarioError> {
        validate::check_design(&design, &self.network, &self.roles)?;
        self.design = design;
        Ok(self)
    }

    /// Set the simulation settings, checking them against the network.
    ///
    /// # Errors
    /// [`ScenarioError::Field`] naming the `simulation.*` field that does not fit.
    pub fn with_simulation(mut self, simulation: SimulationSpec) -> Result<Self, ScenarioError> {
        validate::check_simulation(&simulation, self.network.node_count())?;
        self.simulation = Some(simulation);
        Ok(self)
    }

    /// The same scenario with other roles (e.g. another sensor set).
    ///
    /// # Errors
    /// As [`Scenario::new`] and [`Scenario::with_design`] (local sensors must stay keyed by actuators).
    pub fn with_roles(mut self, roles: Roles) -> Result<Self, ScenarioError> {
        let design = std::mem::take(&mut self.design);
        let mut s = Scenario::new(self.network, roles)?.with_design(design)?;
        s.name = self.name;
        s.description = self.description;
        s.simulation = self.simulation;
        Ok(s)
    }

    /// The name, if any.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The description, if any.
    pub fn description(&self) -> Option<&str> {
        self.description.as_deref()
    }

    /// The network.
    pub fn network(&self) -> &Network {
        &self.network
    }

    /// The node roles.
    pub fn roles(&self) -> &Roles {
        &self.roles
    }

    /// The design specification (empty when the file has none).
    pub fn design(&self) -> &DesignSpec {
        &self.design
    }

    /// The simulation settings, if the file has a `simulation` object.
    pub fn simulation(&self) -> Option<&SimulationSpec> {
        self.simulation.as_ref()
    }

    /// Parse and validate a JSON scenario.
    ///
    /// ```
    /// use obsblock_graph::Scenario;
    /// let text = r#"{"network": {"nodes": 3, "edges": [[1, 2], [2, 3, 0.5]]},
    ///               "actuators": [1], "compromised": [3]}"#;
    /// let s = Scenario::from_json_str(text)?;
    /// assert_eq!(s.network().arc_weight(2, 1), Some(0.5)); // 0-based in code
    /// let bad = text.replace("[1], \"comp", "[4], \"comp");
    /// let err = Scenario::from_json_str(&bad).unwrap_err();
    /// assert_eq!(err.to_string(), "actuators, entry 1: node 4 is out of range 1..=3");
    /// # Ok::<(), obsblock_graph::ScenarioError>(())
    /// ```
    ///
    /// # Errors
    /// [`ScenarioError::Json`] (with line and column) for syntax, unknown keys or wrong types;
    /// [`ScenarioError::Field`], [`ScenarioError::Network`], [`ScenarioError::Roles`] for values
    /// that do not fit.
    pub fn from_json_str(text: &str) -> Result<Scenario, ScenarioError> {
        let text = without_bom(text);
        if text.trim_start().starts_with('[') {
            // serde would read the array as the object's fields in order and name a field type.
            return Err(ScenarioError::field(
                "the top level",
                "a scenario is a JSON object ({\"network\": ..., \"actuators\": [...], \
                 \"compromised\": [...]}), not an array",
            ));
        }
        let raw: file::RawScenario = serde_json::from_str(text).map_err(ScenarioError::Json)?;
        validate::from_raw(raw)
    }

    /// Read a scenario file: JSON for a `.json` file, the edge-list format for `.edges`, and
    /// otherwise JSON when the first non-blank character is `{`.
    ///
    /// # Errors
    /// [`ScenarioError::Io`], or the parse error wrapped in [`ScenarioError::InFile`].
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let parsed = match path.extension().and_then(|e| e.to_str()) {
            Some("json") => Scenario::from_json_str(&text),
            Some("edges") => Scenario::from_edge_list_str(&text),
            _ => Scenario::from_str_any(&text),
        };
        parsed.map_err(|e| ScenarioError::InFile {
            path: path.to_path_buf(),
            error: Box::new(e),
        })
    }

    /// Parse JSON or edge-list text, chosen by the first non-blank character (`{` means JSON).
    ///
    /// # Errors
    /// As [`Scenario::from_json_str`] or [`Scenario::from_edge_list_str`].
    pub fn from_str_any(text: &str) -> Result<Scenario, ScenarioError> {
        if without_bom(text).trim_start().starts_with('{') {
            Scenario::from_json_str(text)
        } else {
            Scenario::from_edge_list_str(text)
        }
    }

    /// The scenario as pretty JSON in the shape [`Scenario::from_json_str`] reads (one edge per
    /// line, weights omitted when 1, numbers in shortest round-trip form).
    pub fn to_json_string_pretty(&self) -> String {
        write::to_json(self)
    }

    /// Write [`Scenario::to_json_string_pretty`] to a file.
    ///
    /// # Errors
    /// [`ScenarioError::Io`].
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), ScenarioError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_json_string_pretty()).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Write [`Scenario::to_edge_list_string`] to a file.
    ///
    /// # Errors
    /// [`ScenarioError::Io`].
    pub fn save_edge_list(&self, path: impl AsRef<Path>) -> Result<(), ScenarioError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_edge_list_string()).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// Text without a leading byte-order mark (editors on Windows write one; it is not content).
pub(crate) fn without_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// serde's message in the file's terms: no Rust type names (`struct RawScenario with 8
/// elements`), no `u64`.
fn plain_json_message(message: &str) -> String {
    let mut out = message.to_string();
    for (rust, words) in [
        ("struct RawScenario", "a scenario object"),
        ("struct RawNetwork", "a network object"),
        ("struct RawDesign", "a design object"),
        ("struct RawSimulation", "a simulation object"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected f64", "expected a number"),
    ] {
        out = out.replace(rust, words);
    }
    // ` with 8 elements` after a type name says nothing to a user.
    while let Some(at) = out.find(" with ") {
        let rest = &out[at + 6..];
        let digits = rest.chars().take_while(char::is_ascii_digit).count();
        let tail = &rest[digits..];
        let noun = [" elements", " element"]
            .into_iter()
            .find(|n| tail.starts_with(n));
        match (digits, noun) {
            (1.., Some(noun)) => out.replace_range(at..at + 6 + digits + noun.len(), ""),
            _ => break,
        }
    }
    out
}

/// Text of the file for a message, with invisible characters named (`<U+FEFF>` for a
/// byte-order mark inside a line) instead of Rust escapes.
pub(crate) fn visible(word: &str) -> String {
    word.chars()
        .map(|c| {
            if c.is_control() || matches!(c, '\u{feff}' | '\u{200b}') {
                format!("<U+{:04X}>", u32::from(c))
            } else {
                c.to_string()
            }
        })
        .collect()
}
