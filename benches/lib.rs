//! Shared configuration of obsblock's criterion benchmarks, read from the environment so that
//! `cargo xtask bench` can steer every bench target the same way.
//!
//! # Naming convention (the xtask summary parses it)
//!
//! Criterion group = operation (e.g. `symmetric_eigen`), function id = backend (`nalgebra` /
//! `faer`) or `sparse`, parameter = `n`, optionally prefixed by the family:
//! `BenchmarkId::new("faer", "ws-500")`. Results then live in
//! `target/criterion/<operation>/<backend>/<family>-<n>/new/estimates.json`. Use [`bench_id`] to
//! build the id so that the spelling never drifts.
//!
//! # Environment
//!
//! | variable | values | default |
//! |---|---|---|
//! | `OBSBLOCK_BENCH_QUICK` | `1`/`true`/`yes` (anything else, or unset, is off) | off |
//! | `OBSBLOCK_BENCH_SIZES` | comma list of node counts, e.g. `100,500,1000` | per bench |
//! | `OBSBLOCK_BENCH_BACKEND` | `nalgebra`, `faer`, `both` | `both` |
//! | `OBSBLOCK_BENCH_FAMILY` | `er`, `ws`, `ba`, `grid` (comma list allowed) | per bench |
//!
//! A malformed value stops the bench binary with a message naming the variable (exit code 2);
//! the `try_*` functions return the [`ConfigError`] instead.
//!
//! # API for bench authors
//!
//! ```
//! use criterion::Criterion;
//! use obsblock_benches::{Backend, Family, bench_id, backends, configure, families, group_settings, sizes};
//!
//! fn symmetric_eigen(c: &mut Criterion) {
//!     let mut group = c.benchmark_group("symmetric_eigen");
//!     for family in families(&[Family::ErdosRenyi]) {
//!         for n in sizes(&[100, 500, 1000, 2000], &[20, 50]) {
//!             group_settings(&mut group, n);
//!             for backend in backends().iter() {
//!                 // build the seeded network of `family` with `n` nodes here, then:
//!                 group.bench_function(bench_id(backend, Some(family), n), |b| b.iter(|| n * 2));
//!             }
//!         }
//!     }
//!     group.finish();
//! }
//!
//! // criterion_group!(name = benches; config = configure(Criterion::default()); targets = symmetric_eigen);
//! let _ = configure(Criterion::default());
//! assert_eq!(Backend::Faer.name(), "faer");
//! ```
//!
//! For a path without a backend choice (e.g. the sparse solver) pass the string `"sparse"` as the
//! function id: `bench_id("sparse", Some(Family::Grid), 10_000)`.

use std::fmt;
use std::time::Duration;

use criterion::measurement::Measurement;
use criterion::{BenchmarkGroup, BenchmarkId, Criterion};

/// Name of the quick-mode switch.
pub const ENV_QUICK: &str = "OBSBLOCK_BENCH_QUICK";
/// Name of the size-list override.
pub const ENV_SIZES: &str = "OBSBLOCK_BENCH_SIZES";
/// Name of the backend selector.
pub const ENV_BACKEND: &str = "OBSBLOCK_BENCH_BACKEND";
/// Name of the network-family selector.
pub const ENV_FAMILY: &str = "OBSBLOCK_BENCH_FAMILY";

/// A malformed benchmark environment variable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigError {
    /// The variable that holds the bad value.
    pub variable: &'static str,
    /// The value found.
    pub value: String,
    /// What would have been accepted.
    pub expected: &'static str,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}={:?} is not valid: expected {}",
            self.variable, self.value, self.expected
        )
    }
}

impl std::error::Error for ConfigError {}

/// A dense linear-algebra backend of obsblock-linalg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Backend {
    /// `obsblock_linalg::Nalgebra`.
    Nalgebra,
    /// `obsblock_linalg::Faer`.
    Faer,
}

impl Backend {
    /// The function id used in benchmark names (`nalgebra`, `faer`).
    pub fn name(self) -> &'static str {
        match self {
            Backend::Nalgebra => "nalgebra",
            Backend::Faer => "faer",
        }
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which backends a run measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Backends {
    /// Measure the nalgebra backend.
    pub nalgebra: bool,
    /// Measure the faer backend.
    pub faer: bool,
}

impl Backends {
    /// Whether `backend` is selected.
    pub fn includes(self, backend: Backend) -> bool {
        match backend {
            Backend::Nalgebra => self.nalgebra,
            Backend::Faer => self.faer,
        }
    }

    /// The selected backends, nalgebra first.
    pub fn iter(self) -> impl Iterator<Item = Backend> {
        [Backend::Nalgebra, Backend::Faer]
            .into_iter()
            .filter(move |b| self.includes(*b))
    }
}

/// A family of seeded random networks (generators live in obsblock-graph).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// Erdős–Rényi, tag `er`.
    ErdosRenyi,
    /// Watts–Strogatz small world, tag `ws`.
    WattsStrogatz,
    /// Barabási–Albert preferential attachment, tag `ba`.
    BarabasiAlbert,
    /// 2-D grid, tag `grid`.
    Grid,
}

impl Family {
    /// Every family, in tag order `er, ws, ba, grid`.
    pub const ALL: [Family; 4] = [
        Family::ErdosRenyi,
        Family::WattsStrogatz,
        Family::BarabasiAlbert,
        Family::Grid,
    ];

    /// The short tag used in benchmark parameters and on the command line.
    pub fn tag(self) -> &'static str {
        match self {
            Family::ErdosRenyi => "er",
            Family::WattsStrogatz => "ws",
            Family::BarabasiAlbert => "ba",
            Family::Grid => "grid",
        }
    }

    /// The family with tag `tag` (`er`, `ws`, `ba`, `grid`), if any.
    pub fn from_tag(tag: &str) -> Option<Family> {
        Family::ALL.into_iter().find(|f| f.tag() == tag)
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.tag())
    }
}

fn env_value(variable: &str) -> Option<String> {
    std::env::var(variable)
        .ok()
        .map(|v| v.trim().to_owned())
        .filter(|v| !v.is_empty())
}

fn or_exit<T>(result: Result<T, ConfigError>) -> T {
    result.unwrap_or_else(|e| {
        eprintln!("obsblock-benches: error: {e}");
        std::process::exit(2)
    })
}

/// Criterion's options that take a value (the next argument, which is then not the filter).
const VALUE_OPTIONS: &[&str] = &[
    "--save-baseline",
    "--baseline",
    "--baseline-lenient",
    "--load-baseline",
    "--sample-size",
    "--warm-up-time",
    "--measurement-time",
    "--nresamples",
    "--noise-threshold",
    "--confidence-level",
    "--significance-level",
    "--profile-time",
    "--output-format",
    "--plotting-backend",
    "--color",
    "--format",
];

/// The benchmark filter among a bench binary's arguments (`cargo bench --bench sparse --
/// FILTER`: criterion's first positional argument), if any; and whether they ask only for the
/// list of benchmarks (`--list`).
pub fn filter_of(args: &[String]) -> (Option<&str>, bool) {
    let list = args.iter().any(|a| a == "--list");
    let mut rest = args.iter().skip(1);
    while let Some(a) = rest.next() {
        if VALUE_OPTIONS.contains(&a.as_str()) {
            rest.next();
        } else if !a.starts_with('-') {
            return (Some(a), list);
        }
    }
    (None, list)
}

/// Whether a bench binary with these arguments runs the one-shot reports of bench group
/// `group`: criterion's filter narrows only its sampled benchmarks, so a one-shot outside them
/// (a 10^6-node design, minutes) asks here. Never while listing; with a filter, when it and the
/// group name overlap (one contains the other: a group's name, or one benchmark of it).
pub fn selected_by(args: &[String], group: &str) -> bool {
    match filter_of(args) {
        (_, true) => false,
        (None, false) => true,
        (Some(f), false) => group.contains(f) || f.contains(group),
    }
}

/// [`selected_by`] this process's arguments.
pub fn selected(group: &str) -> bool {
    let args: Vec<String> = std::env::args().collect();
    selected_by(&args, group)
}

/// Whether quick mode (`OBSBLOCK_BENCH_QUICK`) is on.
pub fn quick() -> bool {
    env_value(ENV_QUICK).is_some_and(|v| parse_flag(&v))
}

/// Parses a boolean switch: `1`, `true`, `yes`, `on` (any case) are on, everything else off.
pub fn parse_flag(value: &str) -> bool {
    matches!(
        value.trim().to_ascii_lowercase().as_str(),
        "1" | "true" | "yes" | "on"
    )
}

/// Parses a comma list of positive node counts (`"100, 500,1000"`).
pub fn parse_sizes(value: &str) -> Result<Vec<usize>, ConfigError> {
    let bad = || ConfigError {
        variable: ENV_SIZES,
        value: value.to_owned(),
        expected: "a comma list of node counts >= 1, e.g. 100,500,1000",
    };
    let sizes = value
        .split(',')
        .map(|s| s.trim().parse::<usize>().ok().filter(|&n| n >= 1))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(bad)?;
    if sizes.is_empty() {
        return Err(bad());
    }
    Ok(sizes)
}

/// Parses a backend selector: `nalgebra`, `faer` or `both`.
pub fn parse_backends(value: &str) -> Result<Backends, ConfigError> {
    match value.trim().to_ascii_lowercase().as_str() {
        "nalgebra" => Ok(Backends {
            nalgebra: true,
            faer: false,
        }),
        "faer" => Ok(Backends {
            nalgebra: false,
            faer: true,
        }),
        "both" | "all" => Ok(Backends {
            nalgebra: true,
            faer: true,
        }),
        _ => Err(ConfigError {
            variable: ENV_BACKEND,
            value: value.to_owned(),
            expected: "nalgebra, faer or both",
        }),
    }
}

/// Parses a family selector: a comma list of `er`, `ws`, `ba`, `grid` (or `all`).
pub fn parse_families(value: &str) -> Result<Vec<Family>, ConfigError> {
    if value.trim().eq_ignore_ascii_case("all") {
        return Ok(Family::ALL.to_vec());
    }
    let mut out = Vec::new();
    for tag in value.split(',') {
        let family =
            Family::from_tag(&tag.trim().to_ascii_lowercase()).ok_or_else(|| ConfigError {
                variable: ENV_FAMILY,
                value: value.to_owned(),
                expected: "a comma list of er, ws, ba, grid (or all)",
            })?;
        if !out.contains(&family) {
            out.push(family);
        }
    }
    Ok(out)
}

/// The node counts to measure: `OBSBLOCK_BENCH_SIZES` if set, else `default_quick` in quick mode,
/// else `default_full`.
pub fn try_sizes(
    default_full: &[usize],
    default_quick: &[usize],
) -> Result<Vec<usize>, ConfigError> {
    match env_value(ENV_SIZES) {
        Some(v) => parse_sizes(&v),
        None if quick() => Ok(default_quick.to_vec()),
        None => Ok(default_full.to_vec()),
    }
}

/// [`try_sizes`], exiting with a message on a malformed variable.
pub fn sizes(default_full: &[usize], default_quick: &[usize]) -> Vec<usize> {
    or_exit(try_sizes(default_full, default_quick))
}

/// The backends to measure (`OBSBLOCK_BENCH_BACKEND`, default both).
pub fn try_backends() -> Result<Backends, ConfigError> {
    match env_value(ENV_BACKEND) {
        Some(v) => parse_backends(&v),
        None => Ok(Backends {
            nalgebra: true,
            faer: true,
        }),
    }
}

/// [`try_backends`], exiting with a message on a malformed variable.
pub fn backends() -> Backends {
    or_exit(try_backends())
}

/// The network families to measure: `OBSBLOCK_BENCH_FAMILY` if set, else `default`.
pub fn try_families(default: &[Family]) -> Result<Vec<Family>, ConfigError> {
    env_value(ENV_FAMILY).map_or(Ok(default.to_vec()), |v| parse_families(&v))
}

/// [`try_families`], exiting with a message on a malformed variable.
pub fn families(default: &[Family]) -> Vec<Family> {
    or_exit(try_families(default))
}

/// Measurement settings for one benchmark of size `n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Settings {
    /// Criterion warm-up time.
    pub warm_up: Duration,
    /// Criterion target measurement time.
    pub measurement: Duration,
    /// Number of samples (criterion's minimum is 10).
    pub sample_size: usize,
}

/// The settings for size `n`: short in quick mode; in a full run fewer samples as `n` grows
/// (100 up to n = 100, 30 up to 500, 10 above) so a run up to n = 2000 stays within minutes.
pub fn settings(quick: bool, n: usize) -> Settings {
    if quick {
        return Settings {
            warm_up: Duration::from_millis(200),
            measurement: Duration::from_millis(500),
            sample_size: 10,
        };
    }
    let sample_size = match n {
        0..=100 => 100,
        101..=500 => 30,
        _ => 10,
    };
    Settings {
        warm_up: Duration::from_secs(1),
        measurement: Duration::from_secs(if n > 500 { 10 } else { 5 }),
        sample_size,
    }
}

/// Criterion defaults for every obsblock bench target (use as `config = configure(Criterion::default())`
/// in `criterion_group!`). Quick mode shortens warm-up and measurement, bootstraps less and draws
/// no plots (plotting took about 3 s per benchmark on 2 busy cores, four times the measurement;
/// a quick run is a smoke test, the full run keeps criterion's HTML report).
pub fn configure(c: Criterion) -> Criterion {
    let quick = quick();
    let s = settings(quick, 0);
    let c = c
        .warm_up_time(s.warm_up)
        .measurement_time(s.measurement)
        .sample_size(s.sample_size);
    if quick {
        c.nresamples(10_000).without_plots()
    } else {
        c
    }
}

/// Applies [`settings`] for size `n` to the benchmarks added to `group` next.
pub fn group_settings<M: Measurement>(group: &mut BenchmarkGroup<'_, M>, n: usize) {
    let s = settings(quick(), n);
    group
        .warm_up_time(s.warm_up)
        .measurement_time(s.measurement)
        .sample_size(s.sample_size);
}

/// The parameter string of the naming convention: `<family>-<n>` or `<n>`.
pub fn parameter(family: Option<Family>, n: usize) -> String {
    match family {
        Some(f) => format!("{}-{n}", f.tag()),
        None => n.to_string(),
    }
}

/// The benchmark id of the naming convention: function id `function` (a [`Backend`] or `"sparse"`),
/// parameter `<family>-<n>` or `<n>`.
pub fn bench_id(function: impl fmt::Display, family: Option<Family>, n: usize) -> BenchmarkId {
    BenchmarkId::new(function.to_string(), parameter(family, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_shots_follow_the_command_lines_filter_and_never_run_while_listing() {
        let args = |a: &[&str]| -> Vec<String> { a.iter().map(|s| s.to_string()).collect() };
        let plain = args(&["sparse-bin", "--bench"]);
        assert_eq!(filter_of(&plain), (None, false));
        assert!(selected_by(&plain, "sparse_leak"));
        let filtered = args(&[
            "sparse-bin",
            "--bench",
            "--sample-size",
            "10",
            "sparse_directed",
        ]);
        assert_eq!(filter_of(&filtered), (Some("sparse_directed"), false));
        assert!(selected_by(&filtered, "sparse_directed"));
        assert!(!selected_by(&filtered, "sparse_state_feedback"));
        let one = args(&["sparse-bin", "--bench", "sparse_directed/gauss-seidel"]);
        assert!(selected_by(&one, "sparse_directed"));
        let listing = args(&["sparse-bin", "--bench", "--list"]);
        assert!(!selected_by(&listing, "sparse_leak"));
    }

    #[test]
    fn sizes_parse_and_reject() {
        assert_eq!(parse_sizes(" 100, 500,2000").unwrap(), vec![100, 500, 2000]);
        assert!(parse_sizes("100,,5").is_err());
        assert!(parse_sizes("0").is_err());
        assert!(parse_sizes("ten").is_err());
        let e = parse_sizes("x").unwrap_err();
        assert!(e.to_string().contains(ENV_SIZES));
    }

    #[test]
    fn backends_parse() {
        let nal = parse_backends("NAlgebra").unwrap();
        assert_eq!(nal.iter().collect::<Vec<_>>(), vec![Backend::Nalgebra]);
        let both = parse_backends("both").unwrap();
        assert_eq!(
            both.iter().collect::<Vec<_>>(),
            vec![Backend::Nalgebra, Backend::Faer]
        );
        assert!(parse_backends("lapack").is_err());
    }

    #[test]
    fn families_parse_dedup_and_round_trip() {
        assert_eq!(
            parse_families("ws, er,ws").unwrap(),
            vec![Family::WattsStrogatz, Family::ErdosRenyi]
        );
        assert_eq!(parse_families("all").unwrap(), Family::ALL.to_vec());
        assert!(parse_families("er,tree").is_err());
        for f in Family::ALL {
            assert_eq!(Family::from_tag(f.tag()), Some(f));
        }
    }

    #[test]
    fn parameter_follows_convention() {
        assert_eq!(parameter(Some(Family::Grid), 400), "grid-400");
        assert_eq!(parameter(None, 7), "7");
    }

    #[test]
    fn settings_shrink_samples_with_size() {
        assert_eq!(settings(true, 5000).sample_size, 10);
        assert!(settings(false, 50).sample_size > settings(false, 300).sample_size);
        assert_eq!(settings(false, 2000).sample_size, 10);
        assert!(settings(true, 10).measurement < settings(false, 10).measurement);
    }

    #[test]
    fn flags() {
        assert!(parse_flag("1") && parse_flag("TRUE") && parse_flag(" yes "));
        assert!(!parse_flag("0") && !parse_flag("") && !parse_flag("no"));
    }
}
