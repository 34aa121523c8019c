//! Where to block: at the compromised nodes themselves, or at a minimum vertex cutset that
//! separates them from the actuators (Corollaries 1 and 3), which needs fewer actuators.

use obsblock_graph::{Edge, Network, minimum_vertex_cutset};
use obsblock_linalg::{Backend, C64};

use crate::error::fmt_nodes;
use crate::{DesignError, Modes, Plant, Spectrum};

/// Which set the modified eigenvector must vanish on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BlockingRule {
    /// The compromised nodes when there are enough actuators (`q >= m + 1` for a real `lambda_p`,
    /// `m + 2` for a complex one), otherwise a minimum vertex cutset.
    #[default]
    Auto,
    /// Always the compromised nodes.
    Compromised,
    /// Always a minimum vertex cutset.
    Cutset,
}

/// The blocking set and why it was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockingSet {
    /// The nodes (0-based) where `vhat` vanishes.
    pub nodes: Vec<usize>,
    /// Where they come from.
    pub kind: BlockingKind,
    /// One sentence for the report: which set and why.
    pub reason: String,
}

/// The origin of a blocking set.
#[derive(Debug, Clone, PartialEq)]
pub enum BlockingKind {
    /// The compromised nodes.
    Compromised,
    /// A minimum vertex cutset `V_cut` with its sides `V_1` (actuators) and `V_2` (compromised).
    Cutset {
        /// `V_cut`.
        cut: Vec<usize>,
        /// `V_1`.
        actuator_side: Vec<usize>,
        /// `V_2`.
        compromised_side: Vec<usize>,
        /// Distance from `lambda_p` to the spectrum of `L[V_2, V_2]` (infinite when `V_2` is empty).
        spectral_distance: f64,
    },
}

/// Actuators needed to block `m` nodes (condition 2 of Theorems 1-3 and the paper's remark on real spectra).
pub fn actuators_needed(m: usize, complex: bool) -> usize {
    m + if complex { 2 } else { 1 }
}

impl BlockingSet {
    /// Choose the blocking set for eigenvalue `p` by `rule`. The network structure for the cutset is
    /// read off the off-diagonal pattern of `L` (arc `i -> k` where `L[k][i] != 0`).
    pub fn choose<B: Backend>(
        backend: &B,
        plant: &Plant,
        spectrum: &Spectrum,
        p: usize,
        rule: BlockingRule,
        spectral_tolerance: f64,
    ) -> Result<Self, DesignError> {
        let request = BlockingRequest {
            structure: &|| structure_network(plant),
            actuators: plant.actuators(),
            compromised: plant.compromised(),
            lambda: spectrum.values[p],
            complex: !spectrum.is_real(p),
            rule,
            tolerance: spectral_tolerance * plant.scale(),
        };
        Self::decide(&request, &mut |v2| {
            let block = plant
                .laplacian()
                .select_rows(v2.iter())
                .select_columns(v2.iter());
            distance_to_spectrum(backend, &block, plant.is_symmetric(), spectrum.values[p])
        })
    }

    /// The rule both engines share: the compromised nodes when there are enough actuators
    /// (or when asked), else a minimum vertex cutset of `structure` whose compromised side
    /// `V_2` does not have `lambda_p` as an eigenvalue of `L[V_2, V_2]`.
    /// `block_distance(V_2)` is `min |mu - lambda_p|` over that block's eigenvalues.
    pub fn decide(
        request: &BlockingRequest<'_>,
        block_distance: &mut dyn FnMut(&[usize]) -> Result<f64, DesignError>,
    ) -> Result<Self, DesignError> {
        let BlockingRequest {
            structure,
            actuators,
            compromised,
            lambda,
            complex,
            rule,
            tolerance,
        } = *request;
        let q = actuators.len();
        let m = compromised.len();
        let need = actuators_needed(m, complex);
        // The structure only when the rule reaches the cutset.
        let cutset = || -> Result<_, DesignError> {
            Ok(minimum_vertex_cutset(&structure()?, actuators, compromised))
        };
        if rule == BlockingRule::Compromised || (rule == BlockingRule::Auto && q >= need) {
            if q < need {
                let cutset_would_need = cutset()?.ok().map(|c| actuators_needed(c.size(), complex));
                return Err(DesignError::TooFewActuators {
                    have: q,
                    need,
                    blocking_set: m,
                    complex,
                    cutset_would_need,
                });
            }
            return Ok(Self {
                nodes: compromised.to_vec(),
                kind: BlockingKind::Compromised,
                reason: format!(
                    "blocking at the {m} compromised node(s) {}: {q} actuator(s) >= m + {} = {need}",
                    fmt_nodes(compromised),
                    need - m
                ),
            });
        }
        let cutset = match cutset()? {
            Ok(c) => c,
            Err(_) if rule == BlockingRule::Auto => {
                return Err(DesignError::TooFewActuators {
                    have: q,
                    need,
                    blocking_set: m,
                    complex,
                    cutset_would_need: None,
                });
            }
            Err(e) => {
                return Err(DesignError::NoCutset {
                    reason: e.to_string(),
                });
            }
        };
        if cutset.size() == 0 {
            // No path from an actuator to a compromised node: the null-space step would run on
            // an empty blocking set.
            return Err(DesignError::NoCutset {
                reason: "no path leads from an actuator to a compromised node (they lie in \
                         different components of the network), so the minimum cutset is empty: \
                         a mode of the actuators' component is already unobservable at the \
                         compromised nodes, and one of the compromised nodes' component cannot be \
                         moved by any actuator"
                    .into(),
            });
        }
        let need_cut = actuators_needed(cutset.size(), complex);
        if q < need_cut {
            return Err(DesignError::TooFewActuators {
                have: q,
                need,
                blocking_set: m,
                complex,
                cutset_would_need: Some(need_cut),
            });
        }
        let spectral_distance = if cutset.compromised_side.is_empty() {
            f64::INFINITY
        } else {
            block_distance(&cutset.compromised_side)?
        };
        if spectral_distance <= tolerance {
            return Err(DesignError::ModeInSubnetwork {
                lambda,
                distance: spectral_distance,
                tolerance,
                v2: cutset.compromised_side.clone(),
            });
        }
        let reason = format!(
            "blocking at the minimum vertex cutset V_cut = {} (Corollaries 1 and 3): it separates the actuators \
             (V_1 = {}) from the compromised nodes (V_2 = {}), needs {need_cut} actuator(s) where the {m} compromised \
             node(s) would need {need}, and lambda_p is {spectral_distance:.3e} away from the spectrum of L[V_2, V_2]",
            fmt_nodes(&cutset.cut),
            fmt_nodes(&cutset.actuator_side),
            fmt_nodes(&cutset.compromised_side)
        );
        Ok(Self {
            nodes: cutset.cut.clone(),
            kind: BlockingKind::Cutset {
                cut: cutset.cut,
                actuator_side: cutset.actuator_side,
                compromised_side: cutset.compromised_side,
                spectral_distance,
            },
            reason,
        })
    }
}

/// What [`BlockingSet::decide`] needs to know, on either engine.
#[derive(Clone, Copy)]
pub struct BlockingRequest<'a> {
    /// The network's arcs (`i -> k` for every nonzero `L[k][i]`, `i != k`), built only when
    /// the rule needs the cutset: the compromised nodes need no structure, and a 10^7-node
    /// network's takes seconds and gigabytes.
    pub structure: &'a dyn Fn() -> Result<Network, DesignError>,
    /// Actuation nodes.
    pub actuators: &'a [usize],
    /// Compromised nodes.
    pub compromised: &'a [usize],
    /// `lambda_p`.
    pub lambda: C64,
    /// Whether `lambda_p` is complex (a pair needs one more actuator).
    pub complex: bool,
    /// The rule.
    pub rule: BlockingRule,
    /// Absolute distance below which `lambda_p` counts as an eigenvalue of `L[V_2, V_2]`.
    pub tolerance: f64,
}

impl std::fmt::Debug for BlockingRequest<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BlockingRequest")
            .field("actuators", &self.actuators)
            .field("compromised", &self.compromised)
            .field("lambda", &self.lambda)
            .field("complex", &self.complex)
            .field("rule", &self.rule)
            .field("tolerance", &self.tolerance)
            .finish_non_exhaustive()
    }
}

/// The network structure behind `L`: an arc `i -> k` for every nonzero `L[k][i]`, `i != k`.
fn structure_network(plant: &Plant) -> Result<Network, DesignError> {
    let n = plant.node_count();
    let l = plant.laplacian();
    let arcs = (0..n).flat_map(|i| {
        (0..n)
            .filter(move |&k| k != i && l[(k, i)] != 0.0)
            .map(move |k| (i, k))
    });
    structure(n, arcs.collect())
}

/// The directed structure network of a state matrix from its off-diagonal nonzeros
/// (`(i, k)` for `L[k][i] != 0`, an arc `i -> k`), in one canonical order, so that both engines
/// hand the cutset search the same graph and it picks the same minimum cutset among several.
pub fn structure(n: usize, mut arcs: Vec<(usize, usize)>) -> Result<Network, DesignError> {
    arcs.sort_unstable();
    arcs.dedup();
    Network::from_edges(n, true, arcs.into_iter().map(|(i, k)| Edge::unit(i, k))).map_err(|e| {
        DesignError::InvalidPlant {
            reason: e.to_string(),
        }
    })
}

/// `min |mu - lambda|` over the eigenvalues `mu` of a block `L[V_2, V_2]` (both engines' cutset
/// condition).
pub fn distance_to_spectrum<B: Backend>(
    backend: &B,
    block: &nalgebra::DMatrix<f64>,
    symmetric: bool,
    lambda: C64,
) -> Result<f64, DesignError> {
    let values: Vec<C64> = if symmetric {
        backend
            .symmetric_eigen(block, false)?
            .values
            .iter()
            .map(|&x| C64::new(x, 0.0))
            .collect()
    } else {
        backend
            .eigen(block, obsblock_linalg::EigenVectors::None)?
            .values
            .iter()
            .copied()
            .collect()
    };
    Ok(values
        .iter()
        .map(|mu| (mu - lambda).norm())
        .fold(f64::INFINITY, f64::min))
}
