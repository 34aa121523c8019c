//! The tidy rules on planted samples: each must flag its violation and pass the fine code
//! beside it; and the lexer on a tricky line.

use super::*;

/// `(check, path, source, violations expected)`.
const SAMPLES: &[(Check, &str, &str, usize)] = &[
    (
        Check::ParallelReductions,
        "crates/obsblock-sim/src/x.rs",
        r#"
        //! `a.par_iter().sum()` in a doc does not count.
        fn f(a: &[f64], b: &[f64]) -> f64 {
            let s: f64 = a.par_iter().map(|x| x * x).sum();
            let t = a.par_chunks(64)
                .zip(b.par_chunks(64))
                .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
                .reduce(|| 0.0, |p, q| p + q);
            let u = (0..8).into_par_iter().fold(|| 0.0, |a, i| a + i as f64).sum::<f64>();
            s + t + u
        }
        "#,
        3,
    ),
    (
        Check::ParallelReductions,
        "crates/obsblock-sparse/src/y.rs",
        r#"
        fn f(a: &[f64], y: &mut [f64]) -> f64 {
            let parts: Vec<f64> = a.par_chunks(64).map(|x| x.iter().sum::<f64>()).collect();
            let s = a.par_chunks(64).map(|x| x.iter().sum()).collect::<Vec<f64>>().iter().sum::<f64>();
            y.par_chunks_mut(64).for_each(|c| c.iter_mut().for_each(|z| *z = c.iter().sum()));
            let n = a.par_iter().filter(|x| **x > 0.0).count();
            let serial: f64 = a.iter().sum();
            parts.iter().sum::<f64>() + s + serial + n as f64
        }
        "#,
        0,
    ),
    (
        Check::EngineRules,
        "crates/obsblock/src/pipeline/check.rs",
        r#"
        //! Choosing an engine: `(Engine, String)` in a doc does not count.
        fn engine_for(n: usize) -> Result<(Engine, String), PipelineError> {
            let msg = "(Engine, String)";
            let (engine, because): (Engine, String) = rules::check_engine(n)?;
            let pair: (Engine, &str) = (Engine::Dense, "asked for");
        }
        "#,
        2,
    ),
    (
        Check::EngineRules,
        "crates/obsblock/src/pipeline/rules.rs",
        "pub(crate) fn check_engine(n: usize) -> Result<(Engine, String), PipelineError> {}",
        0,
    ),
    (
        Check::DenseDecomposition,
        "crates/obsblock-assign/src/x.rs",
        r#"
        use nalgebra::{DMatrix, SymmetricEigen};
        use nalgebra::linalg::SVD as Decomp;
        fn f(a: DMatrix<f64>) {
            let e = a.clone().symmetric_eigen();
            let s = a.clone().svd(true, false);
            let l = a.clone()
                .lu();
            let t = faer::linalg::solvers::Qr::new(a.as_ref());
            let v = m.thin_svd().unwrap();
            let u = SymmetricEigen::new(a.clone());
            let c = a.cholesky();
        }
        "#,
        9,
    ),
    (
        Check::DenseDecomposition,
        "crates/obsblock-assign/src/y.rs",
        r#"
        //! `.svd()` in a doc, a.lu() in a comment
        use obsblock_linalg::{Backend, SymmetricEigen, Svd};
        use faer::linalg::matmul::matmul;
        fn f<B: Backend>(b: B, a: &DMatrix<f64>) {
            let s = b.svd(a)?;
            let e = b.symmetric_eigen(a, true)?;
            let l = b.lu(a)?.solve(&rhs)?;
            let r = gain.rank();
            let msg = "call .svd() or .lu()";
            let k = SolverPath::Lu;
            let x = a.sp_lu();
        }
        "#,
        1,
    ),
    (
        Check::DenseDecomposition,
        "crates/obsblock-sparse/src/lu.rs",
        r#"
        use faer::sparse::linalg::cholesky::factorize_symbolic_cholesky;
        use faer::linalg::solvers::Solve;
        fn f() { let lu = a.sp_lu(); let q = faer::linalg::qr::no_pivoting::factor::qr_in_place; }
        "#,
        1,
    ),
    (
        Check::DenseDecomposition,
        "crates/obsblock-linalg/src/nalgebra_backend/svd.rs",
        "use nalgebra::linalg::SVD; fn f() { let s = a.svd(true, true); }",
        0,
    ),
    (
        Check::ProductKernel,
        "crates/obsblock-sim/src/x.rs",
        r#"
        fn product(a: &CsrMatrix, x: &[f64], y: &mut [f64]) {
            for (r, yr) in y.iter_mut().enumerate() {
                let mut s = 0.0;
                for k in a.row_ptr[r]..a.row_ptr[r + 1] {
                    s += a.values[k] * x[a.cols[k]];
                }
                *yr = s;
            }
        }
        fn windows(offsets: &[usize], cols: &[u32], vals: &[f64], x: &[f64], y: &mut [f64]) {
            for (yr, w) in y.iter_mut().zip(offsets.windows(2)) {
                *yr = (w[0]..w[1]).map(|k| vals[k] * x[cols[k] as usize]).sum();
            }
        }
        fn accessor(l: &CsrMatrix, v: &[f64], r: usize) -> f64 {
            let (nbrs, vals) = l.row(r);
            nbrs.iter().zip(vals).map(|(&k, &a)| v[k] * a).sum()
        }
        fn compact(k: &CompactMatrix, x: &[f64], r: usize) -> f64 {
            k.row(r).map(|(c, v)| v * x[c]).sum()
        }
        "#,
        4,
    ),
    (
        Check::ProductKernel,
        "crates/obsblock-sim/src/y.rs",
        r#"
        fn transpose(a: &Csr) {
            for r in 0..n {
                for p in a.row_offsets[r]..a.row_offsets[r + 1] {
                    cols[next[a.cols[p]]] = r;
                    next[a.cols[p]] += 1;
                }
            }
        }
        fn entries(l: &CsrMatrix) {
            for r in 0..n {
                let (cols, vals) = l.row(r);
                for (&c, &v) in cols.iter().zip(vals) {
                    out.push(Triplet::new(r, c, v));
                }
            }
        }
        fn dense(f: &DMatrix<f64>, x: &[f64], i: usize) -> f64 {
            f.row(i).iter().zip(x).map(|(a, b)| a * b).sum::<f64>() + w[i] * x[i]
        }
        "#,
        0,
    ),
    (
        Check::ProductKernel,
        "crates/obsblock-graph/src/compact.rs",
        "fn update_rows() { for w in offsets.windows(2) { s += x[cols[k]] * vals[k]; } }",
        0,
    ),
    (
        Check::ModuleDoc,
        "crates/a/src/x.rs",
        "//! Docs.\nfn f() {}\n",
        0,
    ),
    (
        Check::ModuleDoc,
        "crates/a/src/x.rs",
        "\n//! Docs after a blank line.\n",
        1,
    ),
    (
        Check::ModuleDoc,
        "crates/a/src/x.rs",
        "#![allow(dead_code)]\n//! Docs.\n",
        1,
    ),
    (
        Check::ModuleDoc,
        "crates/a/src/x.rs",
        "/// An item doc.\nfn f() {}\n",
        1,
    ),
    (
        Check::PathAttribute,
        "crates/obsblock/src/cli/x.rs",
        r#"
        #[path = "other.rs"]
        mod other;
        #[cfg(test)]
        #[path = "tests/x.rs"] mod tests;
        include!("generated.rs");
        const DATA: &str = include_str!("data.json");
        // #[path = "commented.rs"]
        "#,
        3,
    ),
    (
        Check::PathAttribute,
        "tests/tests/x.rs",
        "#[path = \"common.rs\"] mod common;",
        0,
    ),
    (
        Check::Prng,
        "crates/obsblock-linalg/tests/common/mod.rs",
        r#"
        pub struct Rng(u64);
        impl Rng {
            pub fn next_u64(&mut self) -> u64 {
                self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15_u64);
                let mut z = self.0;
                z = (z ^ (z >> 30)).wrapping_mul(13);
                z = (z ^ (z >> 27)).wrapping_mul(17);
                z
            }
        }
        fn next(s: &mut u64) -> f64 {
            *s ^= *s << 13;
            let mut t = *s;
            t ^= t << 13;
            t ^= t >> 7;
            t ^= t << 17;
            t as f64
        }
        fn lcg(state: &mut u64) -> u64 {
            *state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            *state
        }
        struct Xoshiro { s: [u64; 4] }
        fn step(s: &mut [u64; 4]) -> u64 {
            let t = s[1] << 17;
            s[2] ^= s[0];
            s[3] = s[3].rotate_left(45);
            t
        }
        use rand::Rng as _;
        "#,
        10,
    ),
    (
        Check::Prng,
        "tests/tests/x.rs",
        r#"
        //! A splitmix64 copy (0x9E3779B97F4A7C15) in a doc is no copy.
        use obsblock_graph::Rng;
        pub struct TestRng(Rng);
        struct Gen { rng: obsblock_graph::Rng }
        fn normal(rng: &mut Rng) -> f64 { rng.next_f64() }
        fn hash(h: &mut u64, b: u8) { *h = h.rotate_left(8) ^ u64::from(b); }
        const NOTE: &str = "6364136223846793005";
        let strand = 3;
        "#,
        0,
    ),
    (
        Check::Prng,
        RNG_FILE,
        "pub struct Rng { s: [u64; 4] } const G: u64 = 0x9E37_79B9_7F4A_7C15;",
        0,
    ),
    (
        Check::DebugInMessages,
        "crates/obsblock-graph/src/x.rs",
        r#"
        fn f() -> String { format!("bad value {x:?}") }
        fn g() { assert!(ok, "{x:?}"); let s = format!("{x}"); }
        "#,
        1,
    ),
    (
        Check::IndexInMessages,
        "crates/obsblock-graph/src/x.rs",
        r#"
        fn f() -> String { format!("edges[{i}] (1 -> 2)") }
        fn g() -> String { format!("{name}[{}] is out of range", k) }
        fn h() -> String { format!("[{}]", inner) + &format!("x0 = [{}]", v) + "edge {k}" }
        fn i() { assert_eq!(a, b, "row[{i}]"); }
        "#,
        2,
    ),
    (
        Check::IndexInMessages,
        "tests/tests/x.rs",
        r#"fn f() -> String { format!("edges[{i}]") }"#,
        0,
    ),
];

#[test]
fn the_checks_catch_planted_samples() {
    for (k, &(check, path, source, expected)) in SAMPLES.iter().enumerate() {
        let found = violations(check, path, source);
        assert_eq!(
            found.len(),
            expected,
            "sample {k} ({check:?}, {path}): expected {expected} violations, found:\n{}",
            found
                .iter()
                .map(Violation::to_string)
                .collect::<Vec<_>>()
                .join("\n")
        );
    }
}

#[test]
fn the_lexer_keeps_code_and_drops_comments_and_strings() {
    let toks = tokenize(
        "let a = r#\"x.svd()\"#; /* a.lu() /* nested */ */ let c = 'x';\n\
         let d: &'a str = \"\\\"\"; let e = 0x9e37_u64 + 1e-3 + 2.5f64 + 3usize + 1..2;",
    );
    let code: Vec<&str> = toks
        .iter()
        .map(Token::code)
        .filter(|s| !s.is_empty())
        .collect();
    assert_eq!(
        code.join(" "),
        "let a = ; let c = ; let d : & 'a str = ; \
         let e = 0x9e37_u64 + 1e-3 + 2.5f64 + 3usize + 1 .. 2 ;"
    );
    assert_eq!(
        toks.iter().find(|t| t.text == "0x9e37_u64").map(|t| t.kind),
        Some(Kind::Int(Some(0x9e37)))
    );
    assert_eq!(
        toks.iter().find(|t| t.text == "3usize").map(|t| t.kind),
        Some(Kind::Int(Some(3)))
    );
    assert_eq!(toks.last().map(|t| t.line), Some(2));
}
