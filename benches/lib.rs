//! Shared configuration of obsblock's criterion benchmarks, read from the environment so that
//! `cargo xtask bench` can steer every bench target the same way.
//!
//! Naming convention (the xtask summary parses it): criterion group = operation (e.g.
//! `symmetric_eigen`), function id = backend (`nalgebra` / `faer`) or `sparse`, parameter = `n`,
//! optionally prefixed by the family: `BenchmarkId::new("faer", "ws-500")`. Results then live in
//! `target/criterion/<operation>/<backend>/<family>-<n>/new/estimates.json`.
//!
//! Environment: `OBSBLOCK_BENCH_QUICK=1` (small sizes, short measurement), `OBSBLOCK_BENCH_SIZES`
//! (comma list), `OBSBLOCK_BENCH_BACKEND` (`nalgebra`, `faer`, `both`), `OBSBLOCK_BENCH_FAMILY`
//! (`er`, `ws`, `ba`, `grid`).
