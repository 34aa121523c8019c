//! Criterion benchmarks: graph (TEMPORARY placeholder, being written).
fn main() {}
