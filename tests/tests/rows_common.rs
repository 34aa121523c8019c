//! A shared helper of the engine-agreement tests (included with `#[path]` by `engines_agree.rs`
//! and `several_modes.rs`; compiled alone it only checks its own test).

#![allow(dead_code)]

use obsblock::pipeline::Rows;

/// `||a - b||_F / ||b||_F` of two report matrices.
pub fn rel(a: &Rows, b: &Rows) -> f64 {
    let diff: f64 = a
        .iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(x, y)| (x - y) * (x - y))
        .sum();
    let norm: f64 = b.iter().flatten().map(|y| y * y).sum();
    (diff / norm.max(f64::MIN_POSITIVE)).sqrt()
}

#[test]
fn relative_difference_is_scaled_by_the_second_matrix() {
    let a = vec![vec![1.0, 2.0]];
    let b = vec![vec![1.0, 4.0]];
    assert!((rel(&a, &b) - 2.0 / 17f64.sqrt()).abs() < 1e-15);
    assert_eq!(rel(&b, &b), 0.0);
}
