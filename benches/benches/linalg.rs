//! Criterion benchmarks: linalg (TEMPORARY placeholder, being written).
fn main() {}
