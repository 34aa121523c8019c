//! Criterion benchmarks: sim (TEMPORARY placeholder, being written).
fn main() {}
