//! Network construction, validation messages and neighbour lists.

use super::{paper_network, random_network};
use crate::{Edge, GraphError, Network};

#[test]
fn paper_network_neighbours_are_symmetric_and_sorted() {
    let net = paper_network();
    assert_eq!(net.node_count(), 11);
    assert_eq!(net.edge_count(), 13);
    assert_eq!(net.arc_count(), 26);
    assert_eq!(net.in_neighbours(6), &[5, 7, 8, 9]); // node 7: 6, 8, 9, 10
    assert_eq!(net.out_neighbours(6), net.in_neighbours(6));
    assert_eq!(net.in_neighbours(10), &[9]);
    assert!(net.is_weakly_connected() && net.is_strongly_connected());
    assert!(net.isolated_nodes().is_empty());
    assert_eq!(net.arc_weight(0, 3), Some(1.0));
    assert_eq!(net.arc_weight(0, 1), None);
}

#[test]
fn directed_edges_go_one_way() {
    let net = Network::from_edges(3, true, [Edge::new(0, 1, 2.0), Edge::new(1, 2, 3.0)]).unwrap();
    assert_eq!(net.out_neighbours(0), &[1]);
    assert!(net.in_neighbours(0).is_empty());
    assert_eq!(net.in_neighbours(2), &[1]);
    assert_eq!(net.in_weights(2), &[3.0]);
    assert!(net.is_weakly_connected());
    assert!(!net.is_strongly_connected());
    let arcs: Vec<Edge> = net.arcs().collect();
    assert_eq!(arcs, vec![Edge::new(0, 1, 2.0), Edge::new(1, 2, 3.0)]);
}

#[test]
fn empty_network_is_rejected() {
    let err = Network::from_edges(0, false, []).unwrap_err();
    assert_eq!(err, GraphError::EmptyNetwork);
    assert!(err.to_string().contains("no nodes"));
}

#[test]
fn out_of_range_node_is_named_one_based() {
    let err = Network::from_edges(3, false, [Edge::unit(0, 1), Edge::unit(1, 3)]).unwrap_err();
    assert_eq!(
        err,
        GraphError::NodeOutOfRange {
            edge: 1,
            node: 3,
            nodes: 3
        }
    );
    assert_eq!(
        err.to_string(),
        "edge 2: node 4 is out of range 1..=3; node ids run from 1 to the number of nodes"
    );
}

#[test]
fn self_loop_is_rejected() {
    let err = Network::from_edges(3, true, [Edge::unit(2, 2)]).unwrap_err();
    assert_eq!(err, GraphError::SelfLoop { edge: 0, node: 2 });
    assert!(err.to_string().starts_with("edge 1: self-loop at node 3"));
}

#[test]
fn bad_weights_are_rejected() {
    for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = Network::from_edges(2, false, [Edge::new(0, 1, w)]).unwrap_err();
        assert!(
            matches!(
                err,
                GraphError::BadWeight {
                    edge: 0,
                    from: 0,
                    to: 1,
                    ..
                }
            ),
            "{err:?}"
        );
        assert!(err.to_string().contains("(1 -> 2)"));
    }
}

#[test]
fn duplicate_edges_name_both_positions() {
    let err = Network::from_edges(
        3,
        true,
        [Edge::unit(0, 1), Edge::unit(1, 2), Edge::unit(0, 1)],
    )
    .unwrap_err();
    assert_eq!(
        err,
        GraphError::DuplicateEdge {
            first: 0,
            second: 2,
            from: 0,
            to: 1
        }
    );
    assert_eq!(
        err.to_string(),
        "edge 3 repeats edge 1 (between nodes 1 and 2); give each edge once"
    );
    // Undirected: (1, 2) and (2, 1) are the same edge.
    let err = Network::from_edges(
        3,
        false,
        [Edge::unit(0, 1), Edge::unit(2, 0), Edge::unit(1, 0)],
    )
    .unwrap_err();
    assert_eq!(
        err,
        GraphError::DuplicateEdge {
            first: 0,
            second: 2,
            from: 1,
            to: 0
        }
    );
    // Directed: both directions are distinct edges.
    assert!(Network::from_edges(2, true, [Edge::unit(0, 1), Edge::unit(1, 0)]).is_ok());
}

#[test]
fn isolated_nodes_and_components_are_reported() {
    let net = Network::from_edges(5, false, [Edge::unit(0, 1), Edge::unit(3, 4)]).unwrap();
    assert_eq!(net.isolated_nodes(), vec![2]);
    assert_eq!(
        net.require_no_isolated_nodes(),
        Err(GraphError::IsolatedNodes { nodes: vec![2] })
    );
    assert!(
        net.require_no_isolated_nodes()
            .unwrap_err()
            .to_string()
            .contains("isolated node(s) 3 ")
    );
    assert_eq!(net.weak_components(), (vec![0, 0, 1, 2, 2], 3));
    assert_eq!(
        net.require_weakly_connected(),
        Err(GraphError::NotConnected {
            components: 3,
            unreachable: 2
        })
    );
    // One node alone is a connected network with no isolation problem.
    let single = Network::from_edges(1, false, []).unwrap();
    assert!(single.require_no_isolated_nodes().is_ok() && single.is_weakly_connected());
}

#[test]
fn neighbour_lists_match_the_edge_list_over_many_seeds() {
    for seed in 0..40 {
        let directed = seed % 2 == 0;
        let net = random_network(seed, 15, 0.3, directed);
        let mut from_edges: Vec<(usize, usize)> = Vec::new();
        for e in net.edges() {
            from_edges.push((e.from, e.to));
            if !directed {
                from_edges.push((e.to, e.from));
            }
        }
        from_edges.sort_unstable();
        let mut from_in: Vec<(usize, usize)> = (0..15)
            .flat_map(|k| net.in_neighbours(k).iter().map(move |&i| (i, k)))
            .collect();
        from_in.sort_unstable();
        let from_out: Vec<(usize, usize)> = net.arcs().map(|e| (e.from, e.to)).collect();
        assert_eq!(from_in, from_edges);
        assert_eq!(from_out, from_edges, "arcs() is sorted by (from, to)");
        for k in 0..15 {
            assert!(net.in_neighbours(k).windows(2).all(|w| w[0] < w[1]));
            for (&i, &w) in net.in_neighbours(k).iter().zip(net.in_weights(k)) {
                assert_eq!(net.arc_weight(i, k), Some(w));
            }
        }
    }
}

#[test]
fn with_weights_replaces_weights_in_edge_order() {
    let net = paper_network();
    let weights: Vec<f64> = (0..13).map(|j| 1.0 + j as f64).collect();
    let heavy = net.with_weights(&weights).unwrap();
    assert_eq!(heavy.arc_weight(9, 10), Some(13.0)); // edge 13 is (10, 11), 1-based
    assert!(matches!(
        net.with_weights(&[0.0; 13]),
        Err(GraphError::BadWeight { edge: 0, .. })
    ));
}
