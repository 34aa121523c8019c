//! The on-disk JSON shape of a scenario (1-based node ids), deserialized by streaming: edge lists
//! go straight into vectors of small structs, never through `serde_json::Value`, so a network
//! with millions of edges loads in about a second.

use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};

use super::Blocking;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScenario {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    pub network: RawNetwork,
    pub actuators: Vec<u64>,
    #[serde(default)]
    pub sensors: Vec<u64>,
    pub compromised: Vec<u64>,
    #[serde(default)]
    pub design: Option<RawDesign>,
    #[serde(default)]
    pub simulation: Option<RawSimulation>,
}

/// `"network": {"nodes": N, "directed": false, "edges": [...]}`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawNetwork {
    pub nodes: u64,
    #[serde(default)]
    pub directed: bool,
    pub edges: Vec<RawEdge>,
}

/// `[from, to]` or `[from, to, weight]`.
#[derive(Debug)]
pub(crate) struct RawEdge {
    pub from: u64,
    pub to: u64,
    pub weight: Option<f64>,
}

/// `"design": {...}`; every field optional.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDesign {
    #[serde(default)]
    pub lambda_p: Option<RawComplex>,
    #[serde(default)]
    pub mode_index: Option<u64>,
    #[serde(default)]
    pub block: Option<Vec<RawComplex>>,
    #[serde(default)]
    pub lambda_d: Option<Vec<RawComplex>>,
    #[serde(default)]
    pub observer_poles: Option<Vec<RawComplex>>,
    #[serde(default)]
    pub local_sensors: Option<RawLocalSensors>,
    #[serde(default)]
    pub blocking: Option<Blocking>,
}

/// `"simulation": {"t_end": .., "dt": .., "x0": [..]}`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSimulation {
    #[serde(default)]
    pub t_end: Option<f64>,
    #[serde(default)]
    pub dt: Option<f64>,
    #[serde(default)]
    pub x0: Option<Vec<f64>>,
}

/// A complex number: a plain number or `[re, im]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawComplex {
    pub re: f64,
    pub im: f64,
}

/// `{"1": [1, 4], ...}` in file order, repeats kept so that validation can report them.
#[derive(Debug)]
pub(crate) struct RawLocalSensors(pub Vec<(String, Vec<u64>)>);

impl<'de> Deserialize<'de> for RawEdge {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct EdgeVisitor;
        impl<'de> Visitor<'de> for EdgeVisitor {
            type Value = RawEdge;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an edge [from, to] or [from, to, weight] with 1-based node ids")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawEdge, A::Error> {
                let from = seq
                    .next_element::<u64>()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let to = seq
                    .next_element::<u64>()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                let weight = seq.next_element::<f64>()?;
                if weight.is_some() && seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &self));
                }
                Ok(RawEdge { from, to, weight })
            }
        }
        d.deserialize_seq(EdgeVisitor)
    }
}

impl<'de> Deserialize<'de> for RawComplex {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct ComplexVisitor;
        impl<'de> Visitor<'de> for ComplexVisitor {
            type Value = RawComplex;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or a complex number [re, im]")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawComplex, E> {
                Ok(RawComplex { re: v, im: 0.0 })
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawComplex, E> {
                Ok(RawComplex {
                    re: v as f64,
                    im: 0.0,
                })
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawComplex, E> {
                Ok(RawComplex {
                    re: v as f64,
                    im: 0.0,
                })
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawComplex, A::Error> {
                let re = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let im = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(RawComplex { re, im })
            }
        }
        d.deserialize_any(ComplexVisitor)
    }
}

impl<'de> Deserialize<'de> for RawLocalSensors {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct MapVisitor;
        impl<'de> Visitor<'de> for MapVisitor {
            type Value = RawLocalSensors;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(
                    "an object from actuation node id to its sensor ids, e.g. {\"1\": [1, 4]}",
                )
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawLocalSensors, A::Error> {
                let mut entries = Vec::new();
                while let Some((key, nodes)) = map.next_entry::<String, Vec<u64>>()? {
                    entries.push((key, nodes));
                }
                Ok(RawLocalSensors(entries))
            }
        }
        d.deserialize_map(MapVisitor)
    }
}
