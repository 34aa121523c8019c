//! Generators: pinned reference networks for fixed seeds (same seed, same network, everywhere),
//! structural properties over many seeds, and parameter errors.

use crate::generate::{
    Family, GenerateError, RoleOverlap, barabasi_albert, erdos_renyi, grid, path, random_roles,
    random_weights, ring, watts_strogatz,
};
use crate::{Network, Rng};

fn pairs(net: &Network) -> Vec<(usize, usize)> {
    net.edges().iter().map(|e| (e.from, e.to)).collect()
}

fn rng() -> Rng {
    Rng::seed_from_u64(1)
}

/// Reference outputs for seed 1. They follow from the pinned PRNG stream (see `rng.rs`) and the
/// documented algorithms; a change here changes every seeded benchmark and test network.
#[test]
fn reference_networks_for_seed_1() {
    let er = erdos_renyi(&mut rng(), 6, 7, false, false).unwrap();
    assert_eq!(
        pairs(&er),
        [(4, 3), (3, 2), (4, 0), (0, 2), (5, 3), (5, 4), (2, 1)]
    );
    let er = erdos_renyi(&mut rng(), 6, 7, false, true).unwrap();
    assert_eq!(
        pairs(&er),
        [(0, 3), (0, 1), (3, 5), (5, 2), (1, 4), (5, 4), (0, 2)]
    );
    let er = erdos_renyi(&mut rng(), 5, 8, true, true).unwrap();
    assert_eq!(
        pairs(&er),
        [
            (4, 0),
            (0, 1),
            (1, 2),
            (2, 3),
            (3, 4),
            (3, 0),
            (4, 2),
            (4, 3)
        ]
    );
    let dense = erdos_renyi(&mut rng(), 5, 8, false, false).unwrap();
    assert_eq!(
        pairs(&dense),
        [
            (0, 1),
            (0, 2),
            (0, 3),
            (0, 4),
            (1, 3),
            (1, 4),
            (2, 3),
            (3, 4)
        ]
    );
    let ws = watts_strogatz(&mut rng(), 8, 4, 0.3).unwrap();
    let expected = [
        (0, 1),
        (1, 2),
        (2, 3),
        (3, 4),
        (4, 5),
        (5, 0),
        (6, 7),
        (7, 0),
    ];
    assert_eq!(pairs(&ws)[..8], expected);
    assert_eq!(
        pairs(&ws)[8..],
        [
            (0, 2),
            (1, 3),
            (2, 4),
            (3, 5),
            (4, 6),
            (5, 7),
            (6, 0),
            (7, 3)
        ]
    );
    let ba = barabasi_albert(&mut rng(), 7, 2).unwrap();
    let expected = [
        (0, 1),
        (0, 2),
        (1, 2),
        (1, 3),
        (2, 3),
        (2, 4),
        (1, 4),
        (0, 5),
        (2, 5),
        (5, 6),
        (3, 6),
    ];
    assert_eq!(pairs(&ba), expected);
    let w = random_weights(&mut rng(), &ring(4, false).unwrap(), 0.5, 2.0).unwrap();
    let weights = w.weights();
    assert_eq!(
        weights,
        [
            1.5543827497382758,
            1.2806549299082854,
            1.3611585500295837,
            1.0869929030628567
        ]
    );
    let roles = random_roles(
        &mut rng(),
        &ring(10, false).unwrap(),
        2,
        3,
        2,
        RoleOverlap::SensorsAnywhere,
    )
    .unwrap();
    assert_eq!(
        (roles.actuators(), roles.sensors(), roles.compromised()),
        (&[4, 7][..], &[3, 5, 7][..], &[3, 5][..])
    );
}

#[test]
fn same_seed_same_network_other_seed_other_network() {
    let families = [
        Family::ErdosRenyi {
            nodes: 60,
            edges: 150,
            directed: false,
            connected: true,
        },
        Family::ErdosRenyi {
            nodes: 60,
            edges: 150,
            directed: true,
            connected: false,
        },
        Family::WattsStrogatz {
            nodes: 60,
            degree: 4,
            rewire: 0.2,
        },
        Family::BarabasiAlbert {
            nodes: 60,
            attach: 3,
        },
    ];
    for family in families {
        let a = family.generate(&mut Rng::seed_from_u64(9)).unwrap();
        let b = family.generate(&mut Rng::seed_from_u64(9)).unwrap();
        let c = family.generate(&mut Rng::seed_from_u64(10)).unwrap();
        assert_eq!(a, b, "{}", family.tag());
        assert_ne!(a, c, "{}", family.tag());
        assert_eq!(a.node_count(), family.node_count());
    }
}

#[test]
fn erdos_renyi_has_exact_edge_count_and_connectivity_over_many_seeds() {
    for seed in 0..100 {
        let mut r = Rng::seed_from_u64(seed);
        let n = 2 + seed as usize % 30;
        let directed = seed % 2 == 0;
        let max = if directed {
            n * (n - 1)
        } else {
            n * (n - 1) / 2
        };
        let min = if directed { n } else { n - 1 };
        // Sparse, middle and dense requests exercise both sampling paths.
        for m in [min, (min + max) / 2, max] {
            let net = erdos_renyi(&mut r, n, m, directed, true).unwrap();
            assert_eq!(net.edge_count(), m);
            assert!(net.is_strongly_connected(), "seed {seed}, n {n}, m {m}");
            let loose = erdos_renyi(&mut r, n, m, directed, false).unwrap();
            assert_eq!(loose.edge_count(), m);
        }
    }
}

#[test]
fn erdos_renyi_is_roughly_uniform() {
    // G(4, 3) undirected: each of the 6 pairs is an edge with probability 1/2.
    let mut r = Rng::seed_from_u64(77);
    let mut counts = [0usize; 6];
    let pos = |i: usize, k: usize| match (i.min(k), i.max(k)) {
        (0, 1) => 0,
        (0, 2) => 1,
        (0, 3) => 2,
        (1, 2) => 3,
        (1, 3) => 4,
        _ => 5,
    };
    let trials = 6000;
    for _ in 0..trials {
        for e in erdos_renyi(&mut r, 4, 3, false, false).unwrap().edges() {
            counts[pos(e.from, e.to)] += 1;
        }
    }
    // Expected 3000 each; 5 sigma ~ 190.
    assert!(
        counts.iter().all(|&c| (2800..3200).contains(&c)),
        "{counts:?}"
    );
}

#[test]
fn watts_strogatz_keeps_edge_count_and_mean_degree() {
    for seed in 0..50 {
        let mut r = Rng::seed_from_u64(seed);
        let (n, k) = (20 + seed as usize, 2 + 2 * (seed as usize % 3));
        let p = [0.0, 0.1, 0.5, 1.0][seed as usize % 4];
        let net = watts_strogatz(&mut r, n, k, p).unwrap();
        assert_eq!(net.edge_count(), n * k / 2);
        if p == 0.0 {
            assert!((0..n).all(|v| net.in_neighbours(v).len() == k));
        }
    }
    // Rewiring a complete lattice is impossible and must not loop.
    assert_eq!(
        watts_strogatz(&mut rng(), 5, 4, 1.0).unwrap().edge_count(),
        10
    );
}

#[test]
fn barabasi_albert_is_connected_with_the_expected_edge_count() {
    for seed in 0..50 {
        let mut r = Rng::seed_from_u64(seed);
        let (n, m) = (10 + seed as usize, 1 + seed as usize % 4);
        let net = barabasi_albert(&mut r, n, m).unwrap();
        assert_eq!(net.edge_count(), m * (m + 1) / 2 + (n - m - 1) * m);
        assert!(net.is_weakly_connected());
        assert!((m + 1..n).all(|v| net.in_neighbours(v).len() >= m));
    }
}

#[test]
fn deterministic_families() {
    let r = ring(5, false).unwrap();
    assert_eq!(pairs(&r), [(0, 1), (1, 2), (2, 3), (3, 4), (4, 0)]);
    assert!(ring(5, true).unwrap().is_strongly_connected());
    let p = path(4, true).unwrap();
    assert_eq!(pairs(&p), [(0, 1), (1, 2), (2, 3)]);
    assert!(!p.is_strongly_connected());
    assert_eq!(path(1, false).unwrap().edge_count(), 0);
    let g = grid(2, 3).unwrap();
    assert_eq!(
        pairs(&g),
        [(0, 1), (1, 2), (3, 4), (4, 5), (0, 3), (1, 4), (2, 5)]
    );
    let big = grid(30, 40).unwrap();
    assert_eq!(big.edge_count(), 30 * 39 + 29 * 40);
    assert!(big.is_weakly_connected());
    assert_eq!(Family::Grid { rows: 30, cols: 40 }.node_count(), 1200);
    assert_eq!(crate::generate::grid_dimensions(1200), (30, 40));
    assert_eq!(crate::generate::grid_dimensions(13), (1, 13));
    assert_eq!(crate::generate::grid_dimensions(1), (1, 1));
}

#[test]
fn standard_families_generate() {
    for tag in ["er", "ws", "ba", "grid", "ring", "path"] {
        let family = Family::standard(tag, 120).unwrap();
        assert_eq!(family.tag(), tag);
        let net = family.generate(&mut rng()).unwrap();
        assert_eq!(net.node_count(), 120);
        assert!(tag == "ws" || net.is_weakly_connected(), "{tag}");
    }
    assert!(Family::standard("xx", 10).is_none());
}

#[test]
fn weights_stay_in_range() {
    let net = watts_strogatz(&mut rng(), 100, 4, 0.1).unwrap();
    let w = random_weights(&mut rng(), &net, 0.25, 4.0).unwrap();
    assert_eq!(pairs(&w), pairs(&net));
    assert!(w.edges().iter().all(|e| (0.25..4.0).contains(&e.weight)));
    let constant = random_weights(&mut rng(), &net, 2.0, 2.0).unwrap();
    assert!(constant.edges().iter().all(|e| e.weight == 2.0));
}

#[test]
fn roles_respect_overlap_rules_over_many_seeds() {
    let net = ring(12, false).unwrap();
    for seed in 0..100 {
        let mut r = Rng::seed_from_u64(seed);
        let disjoint = random_roles(&mut r, &net, 3, 4, 5, RoleOverlap::Disjoint).unwrap();
        let mut all: Vec<usize> = disjoint
            .actuators()
            .iter()
            .chain(disjoint.sensors())
            .chain(disjoint.compromised())
            .copied()
            .collect();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 12);
        let any = random_roles(&mut r, &net, 3, 12, 5, RoleOverlap::SensorsAnywhere).unwrap();
        assert!(
            any.actuators()
                .iter()
                .all(|a| !any.compromised().contains(a))
        );
        assert_eq!(any.sensors().len(), 12);
        for set in [any.actuators(), any.sensors(), any.compromised()] {
            assert!(set.windows(2).all(|w| w[0] < w[1]));
        }
    }
}

#[test]
fn bad_parameters_are_explained() {
    let msg = |e: GenerateError| e.to_string();
    assert_eq!(
        msg(erdos_renyi(&mut rng(), 4, 7, false, false).unwrap_err()),
        "edges = 7 cannot be generated: 4 nodes have only 6 distinct edges"
    );
    assert!(
        msg(erdos_renyi(&mut rng(), 5, 3, false, true).unwrap_err())
            .contains("needs at least 4 edges")
    );
    assert!(msg(erdos_renyi(&mut rng(), 0, 0, false, false).unwrap_err()).starts_with("nodes = 0"));
    assert!(msg(watts_strogatz(&mut rng(), 10, 3, 0.1).unwrap_err()).starts_with("degree = 3"));
    assert!(msg(watts_strogatz(&mut rng(), 4, 4, 0.1).unwrap_err()).starts_with("nodes = 4"));
    assert!(msg(watts_strogatz(&mut rng(), 10, 4, 1.5).unwrap_err()).starts_with("rewire = 1.5"));
    assert!(msg(barabasi_albert(&mut rng(), 10, 0).unwrap_err()).starts_with("degree = 0"));
    assert!(msg(barabasi_albert(&mut rng(), 3, 3).unwrap_err()).starts_with("nodes = 3"));
    assert!(msg(ring(2, false).unwrap_err()).contains("at least 3 nodes"));
    assert!(msg(grid(0, 3).unwrap_err()).starts_with("nodes = 0x3"));
    let net = ring(5, false).unwrap();
    assert!(
        msg(random_weights(&mut rng(), &net, 0.0, 1.0).unwrap_err()).starts_with("weights = 0")
    );
    assert!(msg(random_weights(&mut rng(), &net, 2.0, 1.0).unwrap_err()).contains(">= 2"));
    assert!(
        msg(random_roles(&mut rng(), &net, 3, 0, 3, RoleOverlap::SensorsAnywhere).unwrap_err())
            .contains(
                "must be distinct (6 nodes) and 0 sensors need 0 nodes, but the network has 5"
            )
    );
    assert!(
        msg(random_roles(&mut rng(), &net, 0, 0, 3, RoleOverlap::Disjoint).unwrap_err())
            .starts_with("actuators = 0")
    );
}

#[test]
fn a_network_too_large_for_the_machine_is_refused_before_generating() {
    // 4e9 nodes once asked for 128 GB and aborted; the estimate (over 500 GiB) refuses it at once
    // wherever /proc/meminfo tells the available memory.
    if std::fs::read_to_string("/proc/meminfo").is_err() {
        return;
    }
    let family = Family::Ring {
        nodes: 4_000_000_000,
        directed: false,
    };
    let e = family
        .generate(&mut Rng::seed_from_u64(1))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("4000000000 nodes and 4000000000 edges needs about"),
        "{e}"
    );
    assert!(e.contains("GiB available; generate fewer nodes"), "{e}");
}
