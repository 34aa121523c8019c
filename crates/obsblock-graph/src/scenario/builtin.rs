//! Built-in scenarios shipped with the crate (the files live in `scenarios/`).

use super::Scenario;

/// Name and JSON text of every built-in scenario.
const BUILTINS: [(&str, &str); 3] = [
    ("paper", include_str!("../../scenarios/paper.json")),
    (
        "paper-observer",
        include_str!("../../scenarios/paper-observer.json"),
    ),
    (
        "paper-distributed",
        include_str!("../../scenarios/paper-distributed.json"),
    ),
];

impl Scenario {
    /// A built-in scenario by name (see [`Scenario::builtin_names`]), or `None`.
    ///
    /// * `paper`: Section IV's 11-node network, actuators {1, 2}, sensors {4, 5, 6, 7, 8},
    ///   compromised {7, 9, 10, 11}; output feedback with `lambda_p = 0.1983` and
    ///   `Lambda_D = {0, 0.1983, 0.6616, 0.8536, 1.2169}`.
    /// * `paper-observer`: the same with sensors {6, 7, 8} (Algorithm 1 fails) and observer poles
    ///   -1, ..., -11.
    /// * `paper-distributed`: local sensors {1: [1, 4], 2: [2, 3]} for distributed observers.
    pub fn builtin(name: &str) -> Option<Scenario> {
        let (_, text) = BUILTINS.iter().find(|(n, _)| *n == name)?;
        // The shipped files are checked by the crate's tests; a failure here cannot happen at run time.
        Scenario::from_json_str(text).ok()
    }

    /// Names of the built-in scenarios.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTINS.iter().map(|(n, _)| *n).collect()
    }
}
