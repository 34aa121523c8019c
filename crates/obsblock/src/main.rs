//! The obsblock command-line program (being written).
fn main() {}
