//! Random role assignment: actuators, sensors and compromised nodes.

use super::GenerateError;
use crate::network::Network;
use crate::rng::Rng;
use crate::roles::Roles;

/// How the random role sets may overlap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RoleOverlap {
    /// Actuators and compromised nodes are disjoint; sensors are drawn from all nodes, so a sensor
    /// may be an actuator or compromised (as node 7 is in the paper). Needs `q + m <= n`, `h <= n`.
    #[default]
    SensorsAnywhere,
    /// All three sets are disjoint. Needs `q + h + m <= n`.
    Disjoint,
}

/// Draw `q` actuators, `h` sensors and `m` compromised nodes uniformly (each set ascending).
///
/// # Errors
/// `q == 0`, `m == 0`, or sets that do not fit in the network.
pub fn random_roles(
    rng: &mut Rng,
    network: &Network,
    q: usize,
    h: usize,
    m: usize,
    overlap: RoleOverlap,
) -> Result<Roles, GenerateError> {
    let n = network.node_count();
    if q == 0 {
        return Err(GenerateError::invalid(
            "actuators",
            q,
            "at least one actuation node",
        ));
    }
    if m == 0 {
        return Err(GenerateError::invalid(
            "compromised",
            m,
            "at least one compromised node",
        ));
    }
    let exclusive = match overlap {
        RoleOverlap::SensorsAnywhere => q.saturating_add(m),
        RoleOverlap::Disjoint => q.saturating_add(h).saturating_add(m),
    };
    if exclusive > n || h > n {
        let need = match overlap {
            RoleOverlap::SensorsAnywhere => format!(
                "{q} actuators and {m} compromised nodes must be distinct ({exclusive} nodes) and {h} sensors need {h} nodes"
            ),
            RoleOverlap::Disjoint => {
                format!(
                    "{q} actuators, {h} sensors and {m} compromised nodes, pairwise disjoint, need {exclusive} nodes"
                )
            }
        };
        return Err(GenerateError::invalid(
            "actuators",
            q,
            format!("{need}, but the network has {n}"),
        ));
    }
    // Draw the exclusive sets together, shuffle, and split.
    let mut drawn = rng.sample_distinct(n, exclusive);
    rng.shuffle(&mut drawn);
    let mut actuators = drawn[..q].to_vec();
    let mut compromised = drawn[q..q + m].to_vec();
    let mut sensors = match overlap {
        RoleOverlap::Disjoint => drawn[q + m..].to_vec(),
        RoleOverlap::SensorsAnywhere => rng.sample_distinct(n, h),
    };
    for set in [&mut actuators, &mut sensors, &mut compromised] {
        set.sort_unstable();
    }
    Roles::new(network, &actuators, &sensors, &compromised).map_err(|e| {
        GenerateError::invalid("actuators", q, format!("internal generator error: {e}"))
    })
}
