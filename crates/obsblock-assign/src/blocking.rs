//! Where to block: at the compromised nodes themselves, or at a minimum vertex cutset that
//! separates them from the actuators (Corollaries 1 and 3), which needs fewer actuators.

use obsblock_graph::{Cutset, CutsetError, Edge, Network, minimum_vertex_cutset};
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
        let q = plant.actuators().len();
        let m = plant.compromised().len();
        let complex = !spectrum.is_real(p);
        let need = actuators_needed(m, complex);
        if rule == BlockingRule::Compromised || (rule == BlockingRule::Auto && q >= need) {
            if q < need {
                let cutset_would_need = structure_cutset(plant)?
                    .ok()
                    .map(|c| actuators_needed(c.size(), complex));
                return Err(DesignError::TooFewActuators {
                    have: q,
                    need,
                    blocking_set: m,
                    complex,
                    cutset_would_need,
                });
            }
            return Ok(Self {
                nodes: plant.compromised().to_vec(),
                kind: BlockingKind::Compromised,
                reason: format!(
                    "blocking at the {m} compromised node(s) {}: {q} actuator(s) >= m + {} = {need}",
                    fmt_nodes(plant.compromised()),
                    need - m
                ),
            });
        }
        let cutset = match structure_cutset(plant)? {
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
        let lambda = spectrum.values[p];
        let spectral_distance =
            distance_to_block_spectrum(backend, plant, &cutset.compromised_side, lambda)?;
        let tolerance = spectral_tolerance * plant.scale();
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

/// The network structure behind `L` and its minimum vertex cutset.
pub(crate) fn structure_cutset(plant: &Plant) -> Result<Result<Cutset, CutsetError>, DesignError> {
    let n = plant.node_count();
    let l = plant.laplacian();
    let arcs = (0..n).flat_map(|i| {
        (0..n)
            .filter(move |&k| k != i && l[(k, i)] != 0.0)
            .map(move |k| Edge::unit(i, k))
    });
    let network = Network::from_edges(n, true, arcs).map_err(|e| DesignError::InvalidPlant {
        reason: e.to_string(),
    })?;
    Ok(minimum_vertex_cutset(
        &network,
        plant.actuators(),
        plant.compromised(),
    ))
}

/// `min |mu - lambda|` over the eigenvalues `mu` of `L[V_2, V_2]`.
fn distance_to_block_spectrum<B: Backend>(
    backend: &B,
    plant: &Plant,
    v2: &[usize],
    lambda: C64,
) -> Result<f64, DesignError> {
    if v2.is_empty() {
        return Ok(f64::INFINITY);
    }
    let block = plant
        .laplacian()
        .select_rows(v2.iter())
        .select_columns(v2.iter());
    let values: Vec<C64> = if plant.is_symmetric() {
        backend
            .symmetric_eigen(&block, false)?
            .values
            .iter()
            .map(|&x| C64::new(x, 0.0))
            .collect()
    } else {
        backend
            .eigen(&block, obsblock_linalg::EigenVectors::None)?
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
