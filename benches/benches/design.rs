//! Criterion benchmarks: design (TEMPORARY placeholder, being written).
fn main() {}
