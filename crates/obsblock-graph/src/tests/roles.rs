//! Role validation and the matrices B, C_O, C_A.

use super::paper_network;
use crate::{Role, RoleError, Roles, selection_matrix};

#[test]
fn paper_roles_give_selection_matrices() {
    let net = paper_network();
    let roles = Roles::new(&net, &[0, 1], &[3, 4, 5, 6, 7], &[6, 8, 9, 10]).unwrap();
    let b = roles.input_matrix();
    assert_eq!(b.shape(), (11, 2));
    assert_eq!((b[(0, 0)], b[(1, 1)], b.sum()), (1.0, 1.0, 2.0));
    let co = roles.sensor_matrix();
    assert_eq!(co.shape(), (5, 11));
    assert_eq!((co[(0, 3)], co[(4, 7)], co.sum()), (1.0, 1.0, 5.0));
    let ca = roles.adversary_matrix();
    assert_eq!(ca.shape(), (4, 11));
    assert_eq!((ca[(1, 8)], ca[(3, 10)], ca.sum()), (1.0, 1.0, 4.0));
    // C_A x picks the compromised states in order.
    let x = nalgebra::DVector::from_fn(11, |i, _| i as f64);
    assert_eq!((ca * x).as_slice(), &[6.0, 8.0, 9.0, 10.0]);
    assert_eq!(
        selection_matrix(3, &[2, 0]),
        nalgebra::DMatrix::from_row_slice(2, 3, &[0., 0., 1., 1., 0., 0.])
    );
}

#[test]
fn order_is_kept() {
    let roles = Roles::for_node_count(5, &[3, 1], &[], &[4]).unwrap();
    assert_eq!(roles.actuators(), &[3, 1]);
    assert_eq!(roles.input_matrix()[(3, 0)], 1.0);
    assert_eq!(roles.sensor_matrix().shape(), (0, 5));
    assert_eq!(roles.nodes_of(Role::Compromised), &[4]);
}

#[test]
fn invalid_roles_give_typed_errors() {
    let net = paper_network();
    let err = Roles::new(&net, &[0, 1, 11], &[], &[6]).unwrap_err();
    assert_eq!(
        err,
        RoleError::NodeOutOfRange {
            role: Role::Actuators,
            position: 2,
            node: 11,
            nodes: 11
        }
    );
    assert_eq!(
        err.to_string(),
        "actuators, entry 3: node 12 is out of range 1..=11"
    );
    let err = Roles::new(&net, &[0], &[3, 4, 3], &[6]).unwrap_err();
    assert_eq!(
        err,
        RoleError::Repeated {
            role: Role::Sensors,
            first: 0,
            second: 2,
            node: 3
        }
    );
    assert_eq!(
        err.to_string(),
        "sensors, entry 3: node 4 is already listed as entry 1; list each node once"
    );
    let err = Roles::new(&net, &[], &[], &[6]).unwrap_err();
    assert_eq!(
        err,
        RoleError::Empty {
            role: Role::Actuators
        }
    );
    let err = Roles::new(&net, &[0], &[], &[]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "compromised: the set is empty; give at least one node"
    );
    let roles = Roles::new(&net, &[0], &[], &[6]).unwrap();
    assert!(roles.with_sensors(&[5, 6, 7]).is_ok());
    assert!(roles.with_sensors(&[11]).is_err());
}
