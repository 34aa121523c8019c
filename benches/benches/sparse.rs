//! Criterion benchmarks: sparse (TEMPORARY placeholder, being written).
fn main() {}
