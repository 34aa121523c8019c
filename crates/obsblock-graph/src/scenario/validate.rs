//! From the parsed file (1-based, unchecked) to a validated [`Scenario`] (0-based), and the checks
//! shared with scenarios built in code.

use std::collections::{BTreeMap, HashMap};

use super::file::{RawComplex, RawDesign, RawScenario, RawSimulation};
use super::{DesignSpec, ModeChoice, Scenario, ScenarioError, SimulationSpec};
use crate::C64;
use crate::error::Role;
use crate::network::{Edge, Network};
use crate::roles::Roles;

/// A 1-based id from a file as a 0-based node, or an error naming the place.
pub(crate) fn node(
    path: impl FnOnce() -> String,
    id: u64,
    n: usize,
) -> Result<usize, ScenarioError> {
    if id == 0 || id > n as u64 {
        return Err(ScenarioError::field(
            path(),
            format!("node {id} is out of range 1..={n}"),
        ));
    }
    Ok((id - 1) as usize)
}

/// A list of 1-based ids as 0-based nodes.
pub(crate) fn nodes(field: &str, ids: &[u64], n: usize) -> Result<Vec<usize>, ScenarioError> {
    ids.iter()
        .enumerate()
        .map(|(p, &id)| node(|| format!("{field}, entry {}", p + 1), id, n))
        .collect()
}

fn complex(c: RawComplex) -> C64 {
    C64::new(c.re, c.im)
}

/// A file's node count must fit its edges: more than `2 * edges + 1` nodes leaves most nodes in
/// no edge, which is a wrong count, and building the network would cost memory out of all
/// proportion to the file (checked before anything per node is allocated).
pub(crate) fn enough_edges(nodes: usize, edges: usize) -> Result<(), String> {
    if nodes <= 2 * edges + 1 {
        return Ok(());
    }
    Err(format!(
        "{nodes} nodes but only {edges} edge(s): at least {} nodes would be in no edge (a network \
         on n nodes without isolated nodes has at least n / 2 edges); check the node count, or \
         give the missing edges",
        nodes - 2 * edges
    ))
}

pub(crate) fn from_raw(raw: RawScenario) -> Result<Scenario, ScenarioError> {
    let n = usize::try_from(raw.network.nodes).unwrap_or(usize::MAX);
    if n == 0 {
        return Err(ScenarioError::field(
            "network.nodes",
            "a network needs at least one node",
        ));
    }
    if n >= 1 << 32 {
        return Err(ScenarioError::field(
            "network.nodes",
            format!("{n} nodes is more than obsblock supports (2^32 - 1)"),
        ));
    }
    enough_edges(n, raw.network.edges.len())
        .map_err(|m| ScenarioError::field("network.nodes", m))?;
    let mut edges = Vec::with_capacity(raw.network.edges.len());
    for (p, e) in raw.network.edges.iter().enumerate() {
        let from = node(|| format!("network.edges, edge {}", p + 1), e.from, n)?;
        let to = node(|| format!("network.edges, edge {}", p + 1), e.to, n)?;
        edges.push(Edge::new(from, to, e.weight.unwrap_or(1.0)));
    }
    let network = Network::from_edges(n, raw.network.directed, edges)?;
    let actuators = nodes(Role::Actuators.field(), &raw.actuators, n)?;
    let sensors = nodes(Role::Sensors.field(), &raw.sensors, n)?;
    let compromised = nodes(Role::Compromised.field(), &raw.compromised, n)?;
    let roles = Roles::new(&network, &actuators, &sensors, &compromised)?;
    let mut scenario = Scenario::new(network, roles)?;
    scenario.name = raw.name;
    scenario.description = raw.description;
    if let Some(design) = raw.design {
        let design = design_from_raw(design, n)?;
        scenario = scenario.with_design(design)?;
    }
    if let Some(sim) = raw.simulation {
        scenario = scenario.with_simulation(simulation_from_raw(sim))?;
    }
    Ok(scenario)
}

fn design_from_raw(raw: RawDesign, n: usize) -> Result<DesignSpec, ScenarioError> {
    let mode = match (raw.lambda_p, raw.mode_index) {
        (Some(_), Some(_)) => {
            return Err(ScenarioError::field(
                "design",
                "give lambda_p or mode_index, not both",
            ));
        }
        (Some(l), None) => Some(ModeChoice::Eigenvalue(complex(l))),
        (None, Some(i)) => {
            if i == 0 || i > n as u64 {
                return Err(ScenarioError::field(
                    "design.mode_index",
                    format!(
                        "{i} is out of range 1..={n} (1-based index into the ascending spectrum)"
                    ),
                ));
            }
            Some(ModeChoice::Index((i - 1) as usize))
        }
        (None, None) => None,
    };
    let local_sensors = match raw.local_sensors {
        None => None,
        Some(entries) => {
            let mut map = BTreeMap::new();
            let mut seen: HashMap<usize, String> = HashMap::new();
            for (key, ids) in entries.0 {
                let place = format!("design.local_sensors.\"{}\"", super::visible(&key));
                let id: u64 = key.trim().parse().map_err(|_| {
                    ScenarioError::field(
                        &place,
                        "the key must be a 1-based actuation node id, e.g. \"1\"",
                    )
                })?;
                let actuator = node(|| place.clone(), id, n)?;
                if let Some(first) = seen.insert(actuator, key.clone()) {
                    return Err(ScenarioError::field(
                        &place,
                        format!(
                            "node {id} is already given as \"{}\"",
                            super::visible(&first)
                        ),
                    ));
                }
                let sensors = ids
                    .iter()
                    .enumerate()
                    .map(|(p, &s)| node(|| format!("{place}, entry {}", p + 1), s, n))
                    .collect::<Result<Vec<_>, _>>()?;
                map.insert(actuator, sensors);
            }
            Some(map)
        }
    };
    Ok(DesignSpec {
        mode,
        block: raw.block.map(|v| v.into_iter().map(complex).collect()),
        lambda_d: raw.lambda_d.map(|v| v.into_iter().map(complex).collect()),
        observer_poles: raw
            .observer_poles
            .map(|v| v.into_iter().map(complex).collect()),
        local_sensors,
        blocking: raw.blocking.unwrap_or_default(),
    })
}

fn simulation_from_raw(raw: RawSimulation) -> SimulationSpec {
    SimulationSpec {
        t_end: raw.t_end,
        dt: raw.dt,
        x0: raw.x0,
    }
}

fn check_finite(path: &str, values: &[C64]) -> Result<(), ScenarioError> {
    match values
        .iter()
        .position(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        Some(p) => Err(ScenarioError::field(
            format!("{path}, entry {}", p + 1),
            "not a finite number",
        )),
        None => Ok(()),
    }
}

/// Check a design specification against a network and roles.
pub(crate) fn check_design(
    design: &DesignSpec,
    network: &Network,
    roles: &Roles,
) -> Result<(), ScenarioError> {
    let n = network.node_count();
    match design.mode {
        Some(ModeChoice::Index(i)) if i >= n => {
            return Err(ScenarioError::field(
                "design.mode_index",
                format!(
                    "{} is out of range 1..={n} (1-based index into the ascending spectrum)",
                    i + 1
                ),
            ));
        }
        Some(ModeChoice::Eigenvalue(l)) => check_finite("design.lambda_p", &[l])
            .map_err(|_| ScenarioError::field("design.lambda_p", "not a finite number"))?,
        _ => {}
    }
    if let Some(block) = &design.block {
        if block.is_empty() {
            return Err(ScenarioError::field(
                "design.block",
                "empty; give the eigenvalues to block, or leave block out for the default mode",
            ));
        }
        if design.mode.is_some() {
            return Err(ScenarioError::field(
                "design",
                "give block (several modes) or lambda_p / mode_index (one), not both",
            ));
        }
        check_finite("design.block", block)?;
    }
    if let Some(ld) = &design.lambda_d {
        if ld.is_empty() {
            return Err(ScenarioError::field(
                "design.lambda_d",
                "empty; give the eigenvalues to preserve",
            ));
        }
        if ld.len() > n {
            return Err(ScenarioError::field(
                "design.lambda_d",
                format!("{} values for {n} nodes", ld.len()),
            ));
        }
        check_finite("design.lambda_d", ld)?;
    }
    if let Some(poles) = &design.observer_poles {
        if poles.len() != n {
            return Err(ScenarioError::field(
                "design.observer_poles",
                format!(
                    "{} poles given for {n} nodes; give one pole per node",
                    poles.len()
                ),
            ));
        }
        check_finite("design.observer_poles", poles)?;
    }
    if let Some(local) = &design.local_sensors {
        for (&actuator, sensors) in local {
            let place = format!("design.local_sensors.\"{}\"", actuator + 1);
            if actuator >= n {
                return Err(ScenarioError::field(
                    place,
                    format!("node {} is out of range 1..={n}", actuator + 1),
                ));
            }
            if !roles.actuators().contains(&actuator) {
                return Err(ScenarioError::field(
                    place,
                    format!("node {} is not an actuation node", actuator + 1),
                ));
            }
            if sensors.is_empty() {
                return Err(ScenarioError::field(
                    place,
                    "empty; give the nodes this local observer measures",
                ));
            }
            let mut first_at = HashMap::new();
            for (p, &s) in sensors.iter().enumerate() {
                if s >= n {
                    return Err(ScenarioError::field(
                        format!("{place}, entry {}", p + 1),
                        format!("node {} is out of range 1..={n}", s + 1),
                    ));
                }
                if let Some(first) = first_at.insert(s, p) {
                    return Err(ScenarioError::field(
                        format!("{place}, entry {}", p + 1),
                        format!("node {} is already listed as entry {}", s + 1, first + 1),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Check simulation settings against the number of nodes.
pub(crate) fn check_simulation(sim: &SimulationSpec, n: usize) -> Result<(), ScenarioError> {
    let positive = |path: &str, v: Option<f64>| match v {
        Some(t) if !(t.is_finite() && t > 0.0) => Err(ScenarioError::field(
            path,
            format!("{t} is not a finite number > 0"),
        )),
        _ => Ok(()),
    };
    positive("simulation.t_end", sim.t_end)?;
    positive("simulation.dt", sim.dt)?;
    if let (Some(t), Some(dt)) = (sim.t_end, sim.dt)
        && dt > t
    {
        return Err(ScenarioError::field(
            "simulation.dt",
            format!("step {dt} exceeds t_end = {t}"),
        ));
    }
    if let Some(x0) = &sim.x0 {
        if x0.len() != n {
            return Err(ScenarioError::field(
                "simulation.x0",
                format!(
                    "{} entries for {n} nodes; give one initial state per node",
                    x0.len()
                ),
            ));
        }
        if let Some(p) = x0.iter().position(|x| !x.is_finite()) {
            return Err(ScenarioError::field(
                format!("simulation.x0, entry {}", p + 1),
                "not a finite number",
            ));
        }
    }
    Ok(())
}
