//! Keyword arguments as the library's options. Names and values are the CLI's (`approach`,
//! `engine`, `backend`, `blocking`, `direction`, `formula` take the same words as the flags), validated here
//! with the library's messages; node ids and mode indices are 1-based as in scenario files.

use clap::ValueEnum;
use obsblock::pipeline::{self, DesignOptions, ModeRequest, load_scenario};
use obsblock_graph::{Blocking, Scenario};
use obsblock_linalg::C64;

use crate::errors::{Failure, bad};

/// A scenario as the Python side passes it: a name or path, or the JSON text of a dict.
pub fn scenario(text: &str, is_json: bool) -> Result<(Scenario, String), Failure> {
    if is_json {
        let s = Scenario::from_json_str(text).map_err(|e| bad(format!("scenario: {e}")))?;
        Ok((s, "scenario".into()))
    } else {
        Ok((load_scenario(text)?, text.to_string()))
    }
}

/// One of a CLI value enum's words.
pub fn choice<T: ValueEnum>(what: &str, value: Option<&str>) -> Result<Option<T>, Failure> {
    let Some(value) = value else {
        return Ok(None);
    };
    T::from_str(value, false).map(Some).map_err(|_| {
        let words: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value().map(|p| p.get_name().to_string()))
            .collect();
        bad(format!(
            "{what} must be one of {}, not `{value}`",
            words.join(", ")
        ))
    })
}

/// `blocking=`: the scenario file's words (`design.blocking`), read by its own deserializer.
pub fn blocking(value: Option<&str>) -> Result<Option<Blocking>, Failure> {
    value
        .map(|word| {
            serde_json::from_value(serde_json::Value::String(word.to_string())).map_err(|_| {
                bad(format!(
                    "blocking must be one of auto, compromised, cutset, not `{word}`"
                ))
            })
        })
        .transpose()
}

/// The mode to block: `mode_index` (1-based) or `lambda_p` (a number, complex allowed).
pub fn mode(
    mode_index: Option<usize>,
    lambda_p: Option<(f64, f64)>,
) -> Result<Option<ModeRequest>, Failure> {
    match (mode_index, lambda_p) {
        (Some(_), Some(_)) => Err(bad(
            "give mode_index or lambda_p, not both (they choose the same thing)",
        )),
        (Some(k), None) => Ok(Some(ModeRequest::Index(k))),
        (None, Some((re, im))) => Ok(Some(ModeRequest::Value(C64::new(re, im)))),
        (None, None) => Ok(None),
    }
}

/// The design choices every call shares.
pub struct Choices<'a> {
    pub backend: Option<&'a str>,
    pub mode_index: Option<usize>,
    pub lambda_p: Option<(f64, f64)>,
    /// Several modes by 1-based index (the CLI's `--mode-index 2,3`).
    pub block: Option<Vec<usize>>,
    /// `--block-count K --block-among M`.
    pub block_count: Option<usize>,
    pub block_among: Option<usize>,
    pub blocking: Option<&'a str>,
    pub sensors: Option<Vec<usize>>,
    pub direction: Option<&'a str>,
    pub dense_flop_limit: Option<f64>,
}

impl Choices<'_> {
    /// As design options (the rest at their defaults).
    pub fn options(self, label: &str) -> Result<DesignOptions, Failure> {
        let mode = mode(self.mode_index, self.lambda_p)?;
        if self.block.is_some() && mode.is_some() {
            return Err(bad(
                "give block (several modes) or mode_index / lambda_p (one mode), not both",
            ));
        }
        Ok(DesignOptions {
            backend: choice("backend", self.backend)?.unwrap_or_default(),
            mode,
            block: self
                .block
                .map(|list| list.into_iter().map(ModeRequest::Index).collect()),
            block_count: self.block_count,
            block_among: self.block_among,
            blocking: blocking(self.blocking)?,
            sensors: self.sensors,
            direction: choice("direction", self.direction)?.unwrap_or_default(),
            dense_flop_limit: self.dense_flop_limit.unwrap_or(pipeline::DENSE_FLOP_LIMIT),
            label: Some(label.to_string()),
            ..Default::default()
        })
    }
}
