//! Criterion benchmarks: place (TEMPORARY placeholder, being written).
fn main() {}
