//! [`DesignOptions`]: what a user can ask of a design (the `obsblock design` flags, the Python
//! keyword arguments), and their validation against the scenario before any engine runs.
//! Node ids and mode indices here are 1-based, as in scenario files.

use obsblock_graph::{Blocking, Scenario};
use obsblock_linalg::C64;

use super::PipelineError;

/// Which designs to compute.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    clap::ValueEnum,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Approach {
    /// Output feedback `u = -F1 y_O` (Algorithm 1).
    Output,
    /// State feedback `u = -F2 x` alone.
    State,
    /// State feedback with a Luenberger observer, `u = -F2 xhat` (Theorem 2).
    Observer,
    /// State feedback with one local observer per actuation node (Theorem 3).
    Distributed,
    /// Output and state feedback, the observer (when there are sensors) and the distributed
    /// observers (when the scenario gives local sensors).
    #[default]
    All,
}

impl Approach {
    /// Whether output feedback is asked for.
    pub fn output(self) -> bool {
        matches!(self, Self::Output | Self::All)
    }
    /// Whether state feedback is asked for (every approach but output feedback needs `F2`).
    pub fn state(self) -> bool {
        !matches!(self, Self::Output)
    }
    /// Whether the request needs full pole placement, which only the dense engine has.
    pub fn needs_placement(self) -> bool {
        matches!(self, Self::Observer | Self::Distributed)
    }
    /// Whether the observer is designed: asked for, or part of `all` when there are sensors.
    pub fn observer(self, has_sensors: bool) -> bool {
        self == Self::Observer || (self == Self::All && has_sensors)
    }
    /// Whether the distributed observers are designed: asked for, or part of `all` when the
    /// scenario gives local sensors.
    pub fn distributed(self, has_local_sensors: bool) -> bool {
        self == Self::Distributed || (self == Self::All && has_local_sensors)
    }
}

/// Which engine computes the design. Both give the same answer to the same question; the
/// choice is one of speed and memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Engine {
    /// Full eigendecomposition (`O(n^3)`, up to `obsblock_sparse::DENSE_LIMIT` nodes): every
    /// approach and every verification extra.
    Dense,
    /// Krylov eigenpairs, bordered sparse solves, low-rank gains, `O(nnz)` certificates: state
    /// and output feedback at any size.
    Sparse,
    /// Sparse from [`super::AUTO_SPARSE_FROM`] nodes when the sparse engine serves the whole
    /// request (state or output feedback, low-rank formula; `all` without observer parts),
    /// dense otherwise (up to the dense limit).
    #[default]
    Auto,
}

/// How the sparse engine solves (the dense engine ignores it). Same answer, other speed: the
/// automatic rule is `obsblock_sparse::SolverPath::Auto`'s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum SparseSolver {
    /// Products for a symmetric `L`, and for a directed one whose LU would cost more than
    /// products (see `lu_flop_limit`); factorizations otherwise and for a mode by value.
    #[default]
    Auto,
    /// Products with `L` alone (a mode by index): Lanczos and conjugate gradients, or Arnoldi
    /// and GMRES for a directed `L`.
    Products,
    /// Shift-invert Arnoldi and a bordered sparse LU, within the LU limits.
    Lu,
}

impl SparseSolver {
    /// The sparse engine's path.
    pub fn path(self) -> obsblock_sparse::SolverPath {
        match self {
            SparseSolver::Auto => obsblock_sparse::SolverPath::Auto,
            SparseSolver::Products => obsblock_sparse::SolverPath::Krylov,
            SparseSolver::Lu => obsblock_sparse::SolverPath::Lu,
        }
    }
}

/// Which linear-algebra backend runs the dense steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum BackendChoice {
    /// nalgebra's decompositions (plus obsblock's own Schur-based eigenvectors).
    Nalgebra,
    /// faer's blocked, multithreaded decompositions.
    #[default]
    Faer,
}

impl BackendChoice {
    /// The backend's name as reports print it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Nalgebra => "nalgebra",
            Self::Faer => "faer",
        }
    }
}

/// Which state-feedback formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Formula {
    /// `F2 = g w_p^T / (w_p^T vhat)` (rank one; rank two for a complex pair).
    #[default]
    LowRank,
    /// `B F2 = V' Lambda V'^{-1} - L` (needs every eigenvector: dense engine; for cross-checks).
    Full,
}

/// How to choose the blocked eigenvector when `dim null(N4) > 1` (`--direction`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum DirectionChoice {
    /// `vhat` closest to the open-loop eigenvector `v_p` (the closed loop changes the mode's
    /// shape least).
    #[default]
    Closest,
    /// The least `||F2||_F` of blocking the mode alone (a generalised Rayleigh quotient on
    /// `null(N4)`).
    LeastGain,
    /// The least worst-case leak of the state feedback under edge-weight error, by a search on
    /// `null(N4)` ([`obsblock_assign::least_leak_direction`]; one blocked mode, dense engine).
    LeastLeak,
}

impl DirectionChoice {
    /// The rule of obsblock-assign both engines evaluate (the least-leak search starts from the
    /// closest direction's step).
    pub(crate) fn rule(self) -> obsblock_assign::DirectionRule {
        match self {
            Self::Closest | Self::LeastLeak => obsblock_assign::DirectionRule::ClosestToMode,
            Self::LeastGain => obsblock_assign::DirectionRule::LeastGain,
        }
    }

    /// The report's name of the choice (`closest_to_v_p`, `least_gain`, `least_leak`).
    pub(crate) fn name(self) -> &'static str {
        match self {
            Self::LeastLeak => "least_leak",
            other => other.rule().name(),
        }
    }
}

/// Which mode to block, overriding the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModeRequest {
    /// The k-th eigenvalue of `L`, 1-based, ascending by real part.
    Index(usize),
    /// The eigenvalue nearest this value (snapped to it, with a warning when it is not close).
    Value(C64),
}

/// Everything a design can be asked; `Default` is what `obsblock design SCENARIO` does.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOptions {
    /// Which designs.
    pub approach: Approach,
    /// Which engine.
    pub engine: Engine,
    /// Which backend for the dense steps.
    pub backend: BackendChoice,
    /// The mode to block; `None`: the scenario's, else the default rule (the slowest simple
    /// mode other than the consensus mode).
    pub mode: Option<ModeRequest>,
    /// Several modes to block at once by one state feedback (a complex mode stands for its
    /// conjugate pair); overrides `mode` and the scenario. `None`: as `mode` says.
    pub block: Option<Vec<ModeRequest>>,
    /// Block this many modes, chosen among the slowest [`DesignOptions::block_among`] for the
    /// least joint `||F2||_F` (exhaustively up to [`obsblock_assign::EXACT_SEARCH_LIMIT`] sets,
    /// greedily beyond); excludes `mode` and `block`. Dense engine.
    pub block_count: Option<usize>,
    /// The candidates of `block_count`: the slowest this many simple nonzero modes (a conjugate
    /// pair counts once). `None`: twice `block_count`.
    pub block_among: Option<usize>,
    /// Where to block; `None`: the scenario's (default automatic).
    pub blocking: Option<Blocking>,
    /// Sensor nodes (1-based) instead of the scenario's.
    pub sensors: Option<Vec<usize>>,
    /// State-feedback formula.
    pub formula: Formula,
    /// How to choose `h` (so `vhat`) when `dim null(N4) > 1`.
    pub direction: DirectionChoice,
    /// Give full gain matrices and vectors at every size (else up to
    /// [`super::FULL_MATRIX_LIMIT`] nodes).
    pub full: bool,
    /// Add each gain's leak under edge-weight error (`robustness`: the leak Jacobian, its worst
    /// case, the critical edges; [`obsblock_assign::Leak`]). Both engines.
    pub robustness: bool,
    /// Sparse engine, directed networks: factor (shift-invert Arnoldi, bordered LU) while one
    /// LU factorization is estimated within this many operations and within the work of
    /// [`obsblock_sparse::SHIFT_INVERT_PRODUCTS`] Arnoldi steps; by products alone (Arnoldi,
    /// GMRES) beyond, for a mode by index (0: always). A mode by value needs the LU and is
    /// refused beyond this limit.
    pub lu_flop_limit: f64,
    /// Sparse engine: products, factorizations, or the automatic rule.
    pub solver: SparseSolver,
    /// Dense engine: refuse a design estimated to cost more than this many operations
    /// ([`super::DENSE_FLOP_LIMIT`], about a minute on 2 cores).
    pub dense_flop_limit: f64,
    /// The name the report gives the scenario when it has none.
    pub label: Option<String>,
}

impl Default for DesignOptions {
    fn default() -> Self {
        Self {
            approach: Approach::All,
            engine: Engine::Auto,
            backend: BackendChoice::Faer,
            mode: None,
            block: None,
            block_count: None,
            block_among: None,
            blocking: None,
            sensors: None,
            formula: Formula::LowRank,
            direction: DirectionChoice::Closest,
            full: false,
            robustness: false,
            lu_flop_limit: obsblock_sparse::LU_FLOP_LIMIT,
            solver: SparseSolver::Auto,
            dense_flop_limit: super::DENSE_FLOP_LIMIT,
            label: None,
        }
    }
}

/// A validated request: the options resolved against the scenario (0-based inside).
#[derive(Debug, Clone)]
pub(crate) struct Request {
    pub approach: Approach,
    pub backend: BackendChoice,
    /// `None`: the default rule. With several modes, the first of them.
    pub mode: Option<ModeRequest>,
    /// The further modes blocked by the same state feedback (empty: one mode).
    pub more: Vec<ModeRequest>,
    /// `--block-count K --block-among M`: choose `K` modes among `M` candidates.
    pub select: Option<(usize, usize)>,
    pub blocking: Blocking,
    /// 0-based.
    pub sensors: Vec<usize>,
    pub formula: Formula,
    pub direction: DirectionChoice,
    pub full: bool,
    pub robustness: bool,
    pub lu_flop_limit: f64,
    pub solver: SparseSolver,
    pub dense_flop_limit: f64,
    pub label: String,
}

impl DesignOptions {
    /// `block_count` and `block_among`, checked against the network size.
    fn selection(&self, n: usize) -> Result<Option<(usize, usize)>, PipelineError> {
        let Some(k) = self.block_count else {
            return match self.block_among {
                Some(_) => Err(PipelineError::bad_input(
                    "block_among chooses the candidates of block_count; give both",
                )),
                None => Ok(None),
            };
        };
        if self.mode.is_some() || self.block.is_some() {
            return Err(PipelineError::bad_input(
                "block_count chooses the modes itself; give it or the modes (mode, block), not both",
            ));
        }
        let among = self.block_among.unwrap_or(2 * k);
        if k == 0 || among < k || among >= n {
            return Err(PipelineError::bad_input(format!(
                "block_count = {k} among {among} candidates: need 1 <= count <= among <= n - 1 = {} \
                 (the candidates are the slowest nonzero modes)",
                n.saturating_sub(1)
            )));
        }
        Ok(Some((k, among)))
    }

    /// Check every option against the scenario, before anything is computed.
    pub(crate) fn validate(&self, scenario: &Scenario) -> Result<Request, PipelineError> {
        let n = scenario.network().node_count();
        let bad = PipelineError::bad_input;
        let sensors = match &self.sensors {
            None => scenario.roles().sensors().to_vec(),
            Some(list) => {
                let mut seen = std::collections::BTreeSet::new();
                for &k in list {
                    if k == 0 || k > n {
                        return Err(bad(format!(
                            "sensor node {k} is out of range: node ids are 1-based, 1..={n}"
                        )));
                    }
                    if !seen.insert(k) {
                        return Err(bad(format!("sensor node {k} is listed twice")));
                    }
                }
                list.iter().map(|k| k - 1).collect()
            }
        };
        let spec = scenario.design();
        let scale = scenario.network().laplacian_scale();
        let from_spec = |m: obsblock_graph::ModeChoice| match m {
            obsblock_graph::ModeChoice::Eigenvalue(z) => ModeRequest::Value(z),
            obsblock_graph::ModeChoice::Index(i) => ModeRequest::Index(i + 1),
        };
        let modes: Vec<ModeRequest> = match (&self.block, self.mode, &spec.block) {
            (Some(list), _, _) => list.clone(),
            (None, Some(m), _) => vec![m],
            (None, None, Some(values)) => values.iter().map(|&z| ModeRequest::Value(z)).collect(),
            (None, None, None) => spec.mode.map(from_spec).into_iter().collect(),
        };
        if self.block.as_ref().is_some_and(Vec::is_empty) {
            return Err(bad(
                "no mode to block was given: list the modes, or leave the list out for the default mode"
                    .into(),
            ));
        }
        for (i, &m) in modes.iter().enumerate() {
            let what = match modes.len() {
                1 => "lambda_p".to_string(),
                _ => format!("the modes to block, entry {}: lambda", i + 1),
            };
            check_mode(m, n, scale, &what)?;
        }
        let (mode, more) = match modes.split_first() {
            Some((first, rest)) => (Some(*first), rest.to_vec()),
            None => (None, Vec::new()),
        };
        let select = self.selection(n)?;
        if let Some(poles) = &spec.observer_poles {
            check_self_conjugate(poles).map_err(|m| bad(format!("design.observer_poles: {m}")))?;
        }
        if !(self.lu_flop_limit.is_finite() && self.lu_flop_limit >= 0.0) {
            return Err(bad(format!(
                "the LU operation limit must be a number at least 0 (0 designs directed networks by \
                 products alone), not {}",
                obsblock_linalg::format::real(self.lu_flop_limit)
            )));
        }
        super::cost::validate_limit(self.dense_flop_limit)?;
        let label = scenario
            .name()
            .map(str::to_string)
            .or_else(|| self.label.clone())
            .unwrap_or_else(|| "scenario".into());
        Ok(Request {
            approach: self.approach,
            backend: self.backend,
            mode: if select.is_some() { None } else { mode },
            more: if select.is_some() { Vec::new() } else { more },
            select,
            blocking: self.blocking.unwrap_or(spec.blocking),
            sensors,
            formula: self.formula,
            direction: self.direction,
            full: self.full,
            robustness: self.robustness,
            lu_flop_limit: self.lu_flop_limit,
            solver: self.solver,
            dense_flop_limit: self.dense_flop_limit,
            label,
        })
    }
}

/// A mode request that can name an eigenvalue of `L`: a 1-based index in range, or a finite
/// value within `2 ||L||` of 0 (every eigenvalue lies within `||L||`).
fn check_mode(mode: ModeRequest, n: usize, scale: f64, what: &str) -> Result<(), PipelineError> {
    let bad = PipelineError::bad_input;
    match mode {
        ModeRequest::Index(0) => Err(bad(
            "the mode index is 1-based: 1 is the smallest eigenvalue (the consensus mode 0)".into(),
        )),
        ModeRequest::Index(k) if k > n => Err(bad(format!(
            "mode index {k} is out of range: L has {n} eigenvalues"
        ))),
        ModeRequest::Value(z) if !(z.re.is_finite() && z.im.is_finite()) => Err(bad(format!(
            "{what} must be a finite number, not {}",
            fmt_value(z)
        ))),
        ModeRequest::Value(z) if z.norm() > 2.0 * scale => Err(PipelineError::bad_input_with_hint(
            format!(
                "{what} = {} is far from every eigenvalue of L: they all lie within \
                 ||L|| = max(||L||_1, ||L||_inf) = {} of 0 (Gershgorin), and it is more \
                 than twice that away",
                fmt_value(z),
                fmt_value(C64::new(scale, 0.0))
            ),
            "give a value near an eigenvalue (`obsblock check` lists them), or a mode index",
        )),
        _ => Ok(()),
    }
}

/// Poles must be finite, and every complex pole's conjugate must be among them as often.
fn check_self_conjugate(poles: &[C64]) -> Result<(), String> {
    if let Some(z) = poles
        .iter()
        .find(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        return Err(format!("{} is not a finite number", fmt_value(*z)));
    }
    let scale = poles.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let close = |a: C64, b: C64| (a - b).norm() <= 1e-10 * scale;
    for z in poles.iter().filter(|z| z.im != 0.0) {
        let count = |w: C64| poles.iter().filter(|&&p| close(p, w)).count();
        if count(*z) != count(z.conj()) {
            return Err(format!(
                "{} has no matching conjugate {}: a real gain can only place a self-conjugate set",
                fmt_value(*z),
                fmt_value(z.conj())
            ));
        }
    }
    Ok(())
}

/// A complex value for messages: the one style of [`obsblock_linalg::format`].
pub(crate) fn fmt_value(z: C64) -> String {
    obsblock_linalg::format::complex(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_print_short() {
        assert_eq!(fmt_value(C64::new(3.9999999999999996, 0.0)), "4");
        assert_eq!(fmt_value(C64::new(1e15, 0.0)), "1e15");
        assert_eq!(fmt_value(C64::new(1e200, 0.0)), "1e200");
        assert_eq!(fmt_value(C64::new(0.5, -2.0)), "0.5-2i");
        assert_eq!(fmt_value(C64::new(1.0, 1e-7)), "1+1e-7i");
    }

    #[test]
    fn observer_poles_must_be_self_conjugate() {
        let ok = [
            C64::new(-1.0, 2.0),
            C64::new(-1.0, -2.0),
            C64::new(-3.0, 0.0),
        ];
        assert!(check_self_conjugate(&ok).is_ok());
        let lone = [C64::new(-1.0, 2.0), C64::new(-3.0, 0.0)];
        assert!(
            check_self_conjugate(&lone)
                .unwrap_err()
                .contains("conjugate")
        );
        assert!(check_self_conjugate(&[C64::new(f64::NAN, 0.0)]).is_err());
    }
}
