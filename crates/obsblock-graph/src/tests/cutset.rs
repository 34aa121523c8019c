//! Minimum vertex cutsets: the paper's cut, separation checked by search, minimality against brute
//! force on small networks, and the cases without a cutset.

use super::{paper_network, random_network};
use crate::{CutsetError, Edge, Network, Role, RoleError, minimum_vertex_cutset};

/// Whether some directed path from an actuator reaches a compromised node avoiding `removed`.
fn path_exists(
    net: &Network,
    actuators: &[usize],
    compromised: &[usize],
    removed: &[usize],
) -> bool {
    let n = net.node_count();
    let mut blocked = vec![false; n];
    for &v in removed {
        blocked[v] = true;
    }
    let mut seen = vec![false; n];
    let mut stack: Vec<usize> = actuators.iter().copied().filter(|&a| !blocked[a]).collect();
    for &a in &stack {
        seen[a] = true;
    }
    while let Some(v) = stack.pop() {
        if compromised.contains(&v) {
            return true;
        }
        for &u in net.out_neighbours(v) {
            if !seen[u] && !blocked[u] {
                seen[u] = true;
                stack.push(u);
            }
        }
    }
    false
}

/// Every minimum vertex cut, by trying every subset of the free nodes (small n only).
fn brute_force_minimum_cuts(
    net: &Network,
    actuators: &[usize],
    compromised: &[usize],
) -> Vec<Vec<usize>> {
    let free: Vec<usize> = (0..net.node_count())
        .filter(|v| !actuators.contains(v) && !compromised.contains(v))
        .collect();
    let mut best = usize::MAX;
    let mut cuts = Vec::new();
    for mask in 0u32..(1 << free.len()) {
        let size = mask.count_ones() as usize;
        if size > best {
            continue;
        }
        let removed: Vec<usize> = (0..free.len())
            .filter(|b| mask >> b & 1 == 1)
            .map(|b| free[b])
            .collect();
        if !path_exists(net, actuators, compromised, &removed) {
            if size < best {
                best = size;
                cuts.clear();
            }
            cuts.push(removed);
        }
    }
    cuts
}

/// Nodes that can reach a compromised node along arcs avoiding `cut` (the smallest valid V_2).
fn influencing(net: &Network, compromised: &[usize], cut: &[usize]) -> Vec<usize> {
    let n = net.node_count();
    let mut seen = vec![false; n];
    let mut stack: Vec<usize> = compromised.to_vec();
    for &c in compromised {
        seen[c] = true;
    }
    while let Some(k) = stack.pop() {
        for &i in net.in_neighbours(k) {
            if !seen[i] && !cut.contains(&i) {
                seen[i] = true;
                stack.push(i);
            }
        }
    }
    (0..n).filter(|&v| seen[v]).collect()
}

#[test]
fn paper_cutset_is_node_6() {
    let net = paper_network();
    let cut = minimum_vertex_cutset(&net, &[0, 1], &[6, 8, 9, 10]).unwrap();
    assert_eq!(cut.cut, vec![5]);
    assert_eq!(cut.actuator_side, vec![0, 1, 2, 3, 4]);
    assert_eq!(cut.compromised_side, vec![6, 7, 8, 9, 10]);
    assert_eq!(cut.size(), 1);
}

#[test]
fn cutsets_separate_and_are_minimum_over_many_seeds() {
    let mut nontrivial = 0;
    for seed in 0..300 {
        let n = 6 + (seed as usize % 9);
        let directed = seed % 2 == 1;
        let net = random_network(seed, n, 0.2 + 0.1 * (seed % 3) as f64, directed);
        let (q, m) = (1 + (seed as usize / 2) % 3, 1 + (seed as usize / 6) % 3);
        let actuators: Vec<usize> = (0..q).collect();
        let compromised: Vec<usize> = (n - m..n).collect();
        match minimum_vertex_cutset(&net, &actuators, &compromised) {
            Ok(c) => {
                assert!(
                    !path_exists(&net, &actuators, &compromised, &c.cut),
                    "seed {seed}: cut does not separate"
                );
                let minimum = brute_force_minimum_cuts(&net, &actuators, &compromised);
                assert_eq!(c.size(), minimum[0].len(), "seed {seed}");
                assert!(minimum.contains(&c.cut), "seed {seed}");
                check_sides(&net, &c, &actuators, &compromised);
                assert_eq!(c.compromised_side, influencing(&net, &compromised, &c.cut));
                // The cut closest to the compromised nodes: its V_2 lies inside every other's.
                for other in &minimum {
                    let v2 = influencing(&net, &compromised, other);
                    assert!(
                        c.compromised_side.iter().all(|v| v2.contains(v)),
                        "seed {seed}: {other:?}"
                    );
                }
                nontrivial += usize::from(c.size() > 0);
            }
            Err(CutsetError::ActuatorAdjacentToCompromised {
                actuator,
                compromised: s,
            }) => {
                assert!(net.arc_weight(actuator, s).is_some());
                assert!(actuators.contains(&actuator) && compromised.contains(&s));
            }
            Err(e) => panic!("seed {seed}: unexpected {e}"),
        }
    }
    assert!(
        nontrivial > 60,
        "too few nontrivial cuts exercised: {nontrivial}"
    );
}

#[test]
fn large_network_cut_separates() {
    // A 20 x 20 grid (too large for brute force): the cut must separate, and be no larger than
    // two cuts known to separate, the free neighbours of either side.
    let net = crate::generate::grid(20, 20).unwrap();
    let actuators = [0, 21, 42];
    let compromised = [399, 378, 210];
    let c = minimum_vertex_cutset(&net, &actuators, &compromised).unwrap();
    assert!(!path_exists(&net, &actuators, &compromised, &c.cut));
    check_sides(&net, &c, &actuators, &compromised);
    let free_neighbours = |set: &[usize]| {
        let mut nb: Vec<usize> = set
            .iter()
            .flat_map(|&v| net.out_neighbours(v).to_vec())
            .collect();
        nb.sort_unstable();
        nb.dedup();
        nb.retain(|v| !actuators.contains(v) && !compromised.contains(v));
        nb
    };
    for bound in [free_neighbours(&actuators), free_neighbours(&compromised)] {
        assert!(!path_exists(&net, &actuators, &compromised, &bound));
        assert!(c.size() <= bound.len());
    }
}

fn check_sides(net: &Network, c: &crate::Cutset, actuators: &[usize], compromised: &[usize]) {
    let n = net.node_count();
    let mut all: Vec<usize> = c
        .cut
        .iter()
        .chain(&c.actuator_side)
        .chain(&c.compromised_side)
        .copied()
        .collect();
    all.sort_unstable();
    assert_eq!(all, (0..n).collect::<Vec<_>>(), "sides partition the nodes");
    assert!(actuators.iter().all(|a| c.actuator_side.contains(a)));
    assert!(compromised.iter().all(|s| c.compromised_side.contains(s)));
    for e in net.arcs() {
        assert!(
            !(c.actuator_side.contains(&e.from) && c.compromised_side.contains(&e.to)),
            "arc {} -> {} crosses from V_1 into V_2",
            e.from + 1,
            e.to + 1
        );
    }
}

#[test]
fn direction_matters() {
    // 1 -> 2 -> 3 and 3 -> 4 -> 1: only node 2 lies on a path from actuator 1 to compromised 3.
    let arcs = [
        Edge::unit(0, 1),
        Edge::unit(1, 2),
        Edge::unit(2, 3),
        Edge::unit(3, 0),
    ];
    let net = Network::from_edges(4, true, arcs).unwrap();
    let c = minimum_vertex_cutset(&net, &[0], &[2]).unwrap();
    assert_eq!(c.cut, vec![1]);
    // Node 4 influences node 1 only, never a compromised node: it stays on the actuator side.
    assert_eq!(c.actuator_side, vec![0, 3]);
    assert_eq!(c.compromised_side, vec![2]);
    // An arc from a compromised node to an actuator needs no cut.
    let net = Network::from_edges(2, true, [Edge::unit(1, 0)]).unwrap();
    let c = minimum_vertex_cutset(&net, &[0], &[1]).unwrap();
    assert!(c.cut.is_empty());
    assert_eq!((c.actuator_side, c.compromised_side), (vec![0], vec![1]));
}

#[test]
fn cut_closest_to_the_compromised_nodes_is_chosen() {
    // Path 1 - 2 - 3 - 4: both {2} and {3} are minimum; {3} leaves the smaller compromised side.
    let net = Network::from_edges(
        4,
        false,
        [Edge::unit(0, 1), Edge::unit(1, 2), Edge::unit(2, 3)],
    )
    .unwrap();
    let c = minimum_vertex_cutset(&net, &[0], &[3]).unwrap();
    assert_eq!(c.cut, vec![2]);
    assert_eq!(c.compromised_side, vec![3]);
}

#[test]
fn long_path_needs_no_recursion() {
    let n = 200_000;
    let edges = (0..n - 1).map(|i| Edge::unit(i, i + 1));
    let net = Network::from_edges(n, false, edges).unwrap();
    let c = minimum_vertex_cutset(&net, &[0], &[n - 1]).unwrap();
    assert_eq!(c.cut, vec![n - 2]);
}

#[test]
fn no_cutset_cases_are_named() {
    let net = paper_network();
    let err = minimum_vertex_cutset(&net, &[0, 6], &[6, 8]).unwrap_err();
    assert_eq!(err, CutsetError::ActuatorCompromised { node: 6 });
    assert!(err.to_string().contains("actuation node 7 is compromised"));
    let err = minimum_vertex_cutset(&net, &[0, 1], &[3, 8]).unwrap_err();
    assert_eq!(
        err,
        CutsetError::ActuatorAdjacentToCompromised {
            actuator: 0,
            compromised: 3
        }
    );
    assert!(
        err.to_string()
            .contains("actuation node 1 has an edge to compromised node 4")
    );
    let err = minimum_vertex_cutset(&net, &[0], &[]).unwrap_err();
    assert_eq!(
        err,
        CutsetError::Roles(RoleError::Empty {
            role: Role::Compromised
        })
    );
}
