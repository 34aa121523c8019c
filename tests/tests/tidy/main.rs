//! Tidy tests: the invariants of ARCHITECTURE.md ("Invariants") checked on the workspace's source
//! text, in the style of rust-analyzer's tidy tests.
//!
//! Every `.rs` file under `crates/`, `python/`, `xtask/`, `tests/`, `benches/` and `examples/`
//! is read and lexed (comments, doc comments and string literals never match a rule), and each
//! test fails with `file:line` for:
//!
//! * a dense decomposition of nalgebra or faer named outside `crates/obsblock-linalg` (algorithms
//!   call the `Backend` trait; `crates/obsblock-sparse` may use faer's sparse LU, `faer::sparse`);
//! * a second hand-written sparse product: the one kernel is `CompactMatrix::update_rows`
//!   (`crates/obsblock-graph/src/compact.rs`);
//! * a file whose first line is not a `//!` doc;
//! * a `#[path = ...]` attribute (or an `include!` of Rust code) in `crates/`;
//! * a PRNG other than `obsblock_graph::Rng` (`crates/obsblock-graph/src/rng.rs`);
//! * an engine choice (a function returning `(Engine, String)`: the engine and why) outside
//!   `crates/obsblock/src/pipeline/rules.rs`;
//! * a rayon chain that reduces (`sum`, `product`, `reduce`, `fold`, ...) before it collects:
//!   its partial results combine along the work-splitting tree, which follows the stealing, so
//!   two runs of one design differ in the last bits (collect, then add in order, as
//!   `obsblock_sparse`'s `kernel::sum_blocks` does).
//!
//! Known violations live in [`ALLOWED`], each with its reason. An entry that no longer matches
//! anything fails its test too, so the list can only shrink. `the_checks_catch_planted_samples`
//! runs every rule on small samples, so a rule that silently stopped matching fails as well.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The rules, one test each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Check {
    /// Only obsblock-linalg names nalgebra's or faer's dense decompositions.
    DenseDecomposition,
    /// Every sparse product goes through `CompactMatrix::update_rows`.
    ProductKernel,
    /// A `//!` doc on the first line of every file.
    ModuleDoc,
    /// No `#[path]` (or `include!` of Rust code) in the crates.
    PathAttribute,
    /// One PRNG, `obsblock_graph::Rng`.
    Prng,
    /// No `{:?}` in a message: Debug output of library types and Rust string escapes are not
    /// the user's terms.
    DebugInMessages,
    /// No `name[{i}]` in a message: positions are 1-based and in words (`edge 2`, `actuators,
    /// entry 3`), since an index in brackets reads as a 0-based one.
    IndexInMessages,
    /// Every automatic engine choice (design, check, simulate) lives in the pipeline's
    /// `rules.rs`, so the rules the user reads about are defined once, side by side.
    EngineRules,
    /// Parallel reductions add their parts in order, so a run repeats exactly.
    ParallelReductions,
}

/// The only file that may hold a sparse product loop.
const KERNEL_FILE: &str = "crates/obsblock-graph/src/compact.rs";
/// The only file that may choose an engine.
const RULES_FILE: &str = "crates/obsblock/src/pipeline/rules.rs";
/// The only file that may hold a PRNG.
const RNG_FILE: &str = "crates/obsblock-graph/src/rng.rs";
/// The crate that wraps the dense decompositions.
const LINALG_DIR: &str = "crates/obsblock-linalg/";
/// The crate that may call faer's sparse LU directly.
const SPARSE_DIR: &str = "crates/obsblock-sparse/";
/// The top-level folders that hold Rust files.
const ROOTS: &[&str] = &["crates", "python", "xtask", "tests", "benches", "examples"];

/// A known violation that stays for now: it matches a violation of `check` in `path` whose source
/// line contains `line_contains`.
struct Allowed {
    check: Check,
    path: &'static str,
    line_contains: &'static str,
    /// Why it is still here; every entry is to be removed, not added to.
    why: &'static str,
}

const ALLOWED: &[Allowed] = &[
    Allowed {
        check: Check::ProductKernel,
        path: "crates/obsblock-graph/src/laplacian.rs",
        line_contains: "v * x[c]",
        why: "CsrMatrix::mul_vec_into: the reference product of the kernel's tests, and behind \
              obsblock-sim's `LinearOperator for CsrMatrix`",
    },
    Allowed {
        check: Check::ProductKernel,
        path: "crates/obsblock-assign/src/verify.rs",
        line_contains: "vc[j] * a",
        why: "ClosedLoopProduct: its own row form of the dense L and product loop; to go through \
              CompactMatrix::update_rows",
    },
    Allowed {
        check: Check::DebugInMessages,
        path: "crates/obsblock-graph/src/scenario/write.rs",
        line_contains: "format!(\"{x:?}\")",
        why: "not a message: a scenario file's number, in the shortest form that reads back exactly",
    },
    Allowed {
        check: Check::DebugInMessages,
        path: "crates/obsblock-graph/src/scenario/edge_list.rs",
        line_contains: "e.weight",
        why: "not a message: an edge list's weight, in the shortest form that reads back exactly",
    },
    Allowed {
        check: Check::DebugInMessages,
        path: "crates/obsblock-sparse/src/lu.rs",
        line_contains: "let name = format!",
        why: "faer's sparse errors have no Display: faer_reason reads the variant name and says \
              it in words",
    },
    Allowed {
        check: Check::ProductKernel,
        path: "crates/obsblock-sparse/src/output_feedback.rs",
        line_contains: "cols[c][k] * a",
        why: "L[actuators, :] V_h row by row: to go through CompactMatrix::update_rows",
    },
];

// ---------------------------------------------------------------------------------------------
// The tests.

/// One test per rule, each running [`enforce`].
macro_rules! tidy_tests {
    ($($name:ident: $check:ident,)*) => {
        $(
            #[test]
            fn $name() {
                enforce(Check::$check);
            }
        )*
    };
}

tidy_tests! {
    dense_decompositions_only_in_linalg: DenseDecomposition,
    one_sparse_product_kernel: ProductKernel,
    every_file_starts_with_a_module_doc: ModuleDoc,
    no_path_attributes_in_crates: PathAttribute,
    one_prng: Prng,
    no_debug_formatting_in_messages: DebugInMessages,
    no_bracketed_positions_in_messages: IndexInMessages,
    engine_choices_only_in_rules: EngineRules,
    parallel_reductions_in_order: ParallelReductions,
}

/// Run `check` over the workspace, drop the allowed violations, and fail with the rest and with
/// every allow-list entry of `check` that matched nothing.
fn enforce(check: Check) {
    let files = workspace_files();
    let mut found: Vec<Violation> = files
        .iter()
        .flat_map(|f| violations(check, &f.path, &f.text))
        .collect();
    let allowed: Vec<&Allowed> = ALLOWED.iter().filter(|a| a.check == check).collect();
    let mut used = vec![false; allowed.len()];
    found.retain(|v| match allowed.iter().position(|a| a.matches(v)) {
        Some(k) => {
            used[k] = true;
            false
        }
        None => true,
    });
    let mut report: Vec<String> = found.iter().map(Violation::to_string).collect();
    for (a, used) in allowed.iter().zip(used) {
        if !used {
            report.push(format!(
                "{}: the ALLOWED entry for `{}` ({}) matches nothing any more: remove it from \
                 tests/tests/tidy.rs",
                a.path, a.line_contains, a.why
            ));
        }
    }
    assert!(
        report.is_empty(),
        "{} ({}), see ARCHITECTURE.md, \"Invariants\":\n{}",
        check.rule(),
        report.len(),
        report.join("\n")
    );
}

impl Check {
    fn rule(self) -> &'static str {
        match self {
            Check::DenseDecomposition => {
                "only obsblock-linalg names nalgebra's or faer's dense decompositions: call them \
                 through obsblock_linalg::Backend"
            }
            Check::ProductKernel => {
                "one sparse product kernel: route the product through \
                 obsblock_graph::CompactMatrix::update_rows"
            }
            Check::ModuleDoc => "every .rs file starts with a `//!` doc on its first line",
            Check::PathAttribute => {
                "no `#[path]` in crates/: make the file a module of its own directory"
            }
            Check::Prng => {
                "one PRNG, obsblock_graph::Rng (crates/obsblock-graph/src/rng.rs): draw from it \
                 (a wrapper type must hold an `Rng`)"
            }
            Check::DebugInMessages => {
                "no `{:?}` in a message of library or program code: say it in words (a name, \
                 backquoted text, a number), not as Rust's Debug output"
            }
            Check::IndexInMessages => {
                "no `name[{i}]` position in a message of library or program code: say it \
                 1-based in words (`edge 2`, `actuators, entry 3`)"
            }
            Check::EngineRules => {
                "engine choices live in crates/obsblock/src/pipeline/rules.rs: add the rule                  there beside the others and call it"
            }
            Check::ParallelReductions => {
                "a parallel reduction adds its parts in order: collect them, then sum or fold the \
                 Vec (rayon's sum, reduce and fold combine in an order that follows the stealing)"
            }
        }
    }
}

impl Allowed {
    fn matches(&self, v: &Violation) -> bool {
        v.path == self.path && v.source.contains(self.line_contains)
    }
}

// ---------------------------------------------------------------------------------------------
// The workspace.

/// A Rust file: its path relative to the workspace root (with `/`), and its text.
struct SourceFile {
    path: String,
    text: String,
}

fn workspace_root() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests package lives in the workspace")
        .to_path_buf();
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).expect("workspace Cargo.toml");
    assert!(
        manifest.contains("[workspace]"),
        "{} is not the workspace root",
        root.display()
    );
    root
}

/// Every `.rs` file of the workspace (read once), sorted by path.
fn workspace_files() -> &'static [SourceFile] {
    static FILES: OnceLock<Vec<SourceFile>> = OnceLock::new();
    FILES.get_or_init(|| {
        let root = workspace_root();
        let mut paths = Vec::new();
        for dir in ROOTS {
            collect_rs(&root.join(dir), &mut paths);
        }
        paths.sort();
        let files: Vec<SourceFile> = paths
            .iter()
            .map(|p| SourceFile {
                path: p
                    .strip_prefix(&root)
                    .expect("below the root")
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy())
                    .collect::<Vec<_>>()
                    .join("/"),
                text: std::fs::read_to_string(p)
                    .unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display())),
            })
            .collect();
        assert!(
            files.iter().any(|f| f.path == RNG_FILE) && files.iter().any(|f| f.path == KERNEL_FILE),
            "the walk from {} missed the workspace's sources",
            root.display()
        );
        files
    })
}

fn collect_rs(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries {
        let path = entry.expect("directory entry").path();
        let name = path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') {
                collect_rs(&path, out);
            }
        } else if name.ends_with(".rs") {
            out.push(path);
        }
    }
}

/// One broken rule.
#[derive(Debug)]
struct Violation {
    path: String,
    line: usize,
    what: String,
    /// The offending source line, trimmed.
    source: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}: {}\n    | {}",
            self.path, self.line, self.what, self.source
        )
    }
}

/// What one rule found in one file: a line (1-based) and a description.
type Found = (usize, String);

fn violations(check: Check, path: &str, text: &str) -> Vec<Violation> {
    let found = match check {
        Check::ModuleDoc => module_doc(text),
        Check::DenseDecomposition => dense_decompositions(path, &tokenize(text)),
        Check::ProductKernel => product_kernels(path, &tokenize(text)),
        Check::PathAttribute => path_attributes(path, &tokenize(text)),
        Check::Prng => prngs(path, &tokenize(text)),
        Check::DebugInMessages => debug_in_messages(path, &tokenize(text)),
        Check::IndexInMessages => index_in_messages(path, &tokenize(text)),
        Check::EngineRules => engine_rules(path, &tokenize(text)),
        Check::ParallelReductions => parallel_reductions(&tokenize(text)),
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut out: Vec<Violation> = Vec::new();
    for (line, what) in found {
        if out.last().is_some_and(|v| v.line == line) {
            continue;
        }
        out.push(Violation {
            path: path.to_string(),
            line,
            what,
            source: lines.get(line - 1).map_or("", |l| l.trim()).to_string(),
        });
    }
    out
}

// ---------------------------------------------------------------------------------------------
// The rules.

/// (f) A string literal holding `:?}` in a message ([`message_literals`]).
fn debug_in_messages(path: &str, toks: &[Token]) -> Vec<Found> {
    message_literals(path, toks)
        .filter(|t| t.text.contains(":?}"))
        .map(|t| (t.line, "Debug formatting `{:?}` in a message".into()))
        .collect()
}

/// (g) A string literal with a placeholder in brackets right after a name or another
/// placeholder (`edges[{i}]`, `{name}[{}]`) in a message ([`message_literals`]); a list printed
/// whole (`"[{}]"`, `x0 = [{}]`) has a quote or a space before its bracket.
fn index_in_messages(path: &str, toks: &[Token]) -> Vec<Found> {
    let indexed = |s: &str| {
        let b = s.as_bytes();
        (1..b.len()).any(|k| {
            b[k] == b'['
                && b.get(k + 1) == Some(&b'{')
                && (b[k - 1].is_ascii_alphanumeric() || b[k - 1] == b'_' || b[k - 1] == b'}')
                && s[k..]
                    .find('}')
                    .is_some_and(|e| s[k + e..].starts_with("}]"))
        })
    };
    message_literals(path, toks)
        .filter(|t| indexed(&t.text))
        .map(|t| {
            (
                t.line,
                "a bracketed position `name[{i}]` in a message".into(),
            )
        })
        .collect()
}

/// The string literals of the non-test code of a crate's or the bindings' `src/`, outside
/// `assert!`-family macros (test failure output may show Debug values and indices).
fn message_literals<'a>(path: &str, toks: &'a [Token]) -> impl Iterator<Item = &'a Token> {
    let library =
        (path.starts_with("crates/") && path.contains("/src/")) || path.starts_with("python/src/");
    let skip = !library || path.contains("/tests/") || path.ends_with("/tests.rs");
    // Test modules come last in this tree's files: stop at the first `#[cfg(test)]`.
    let end = if skip {
        0
    } else {
        (0..toks.len())
            .find(|&i| {
                toks[i].is("#")
                    && toks.get(i + 2).is_some_and(|t| t.is_ident("cfg"))
                    && toks.get(i + 4).is_some_and(|t| t.is_ident("test"))
            })
            .unwrap_or(toks.len())
    };
    (0..end).filter_map(move |i| {
        let t = &toks[i];
        if t.kind != Kind::Str {
            return None;
        }
        // The macro the literal belongs to: the nearest `name !` before it.
        let in_assert = (0..i).rev().take(60).find_map(|j| {
            (toks[j].is("!") && j > 0)
                .then(|| toks[j - 1].ident())
                .flatten()
                .map(|name| name.contains("assert") || name == "unreachable")
        });
        (in_assert != Some(true)).then_some(t)
    })
}

/// (c) The first line is a `//!` doc. No file of the tree puts an attribute first, so none may.
fn module_doc(text: &str) -> Vec<Found> {
    if text.lines().next().is_some_and(|l| l.starts_with("//!")) {
        Vec::new()
    } else {
        vec![(1, "no `//!` doc on the first line".into())]
    }
}

/// nalgebra and faer decompositions called as methods without arguments. The `Backend` methods of
/// the same names (`svd`, `lu`, `qr`, `schur`, `eigen`, `symmetric_eigen`, `singular_values`)
/// always take the matrix, so an empty argument list is the library's own method.
const NO_ARG_METHODS: &[&str] = &[
    "svd",
    "eigen",
    "eigenvalues",
    "symmetric_eigen",
    "schur",
    "lu",
    "qr",
    "singular_values",
    "determinant",
    "try_inverse",
    "try_inverse_mut",
    "polar",
];

/// Decomposition methods whose names obsblock does not use, with any arguments (or a turbofish).
const METHODS: &[&str] = &[
    // nalgebra
    "try_svd",
    "svd_unordered",
    "try_svd_unordered",
    "try_symmetric_eigen",
    "symmetric_eigenvalues",
    "try_schur",
    "complex_eigenvalues",
    "full_piv_lu",
    "col_piv_qr",
    "cholesky",
    "udu",
    "lblt",
    "hessenberg",
    "bidiagonalize",
    "symmetric_tridiagonalize",
    "try_polar",
    "singular_values_unordered",
    "pseudo_inverse",
    "try_inverse_to",
    "ln_determinant",
    // faer
    "thin_svd",
    "partial_piv_lu",
    "self_adjoint_eigen",
    "self_adjoint_eigenvalues",
    "generalized_eigen",
    "eigendecomposition",
    "llt",
    "ldlt",
    "pseudoinverse",
];

/// faer's sparse factorizations: allowed in obsblock-sparse only.
const SPARSE_METHODS: &[&str] = &["sp_lu", "sp_cholesky", "sp_qr"];

/// Decomposition types no obsblock type shares a name with.
const DENSE_TYPES: &[&str] = &[
    // nalgebra
    "SVD",
    "Schur",
    "LU",
    "FullPivLU",
    "QR",
    "ColPivQR",
    "Cholesky",
    "Hessenberg",
    "Bidiagonal",
    "SymmetricTridiagonal",
    "UDU",
    "LBLT",
    // faer
    "PartialPivLu",
    "FullPivLu",
    "ColPivQr",
    "SelfAdjointEigen",
    "GeneralizedEigen",
    "Llt",
    "Ldlt",
    "Lblt",
];

/// Path segments below `nalgebra::` that name decompositions (obsblock-linalg has its own
/// `SymmetricEigen` and `Eigen`, so these count only under nalgebra).
const NALGEBRA_SEGMENTS: &[&str] = &["linalg", "SymmetricEigen", "Eigen"];

/// Path segments below `faer::` that name decompositions (`faer::linalg::matmul` is a product and
/// `faer::linalg::solvers::Solve` a trait, both fine).
const FAER_SEGMENTS: &[&str] = &[
    "lu", "qr", "svd", "evd", "gevd", "cholesky", "Lu", "Qr", "Svd", "Eigen",
];

/// (a) Dense decompositions outside obsblock-linalg: methods, types and module paths.
fn dense_decompositions(path: &str, toks: &[Token]) -> Vec<Found> {
    if path.starts_with(LINALG_DIR) {
        return Vec::new();
    }
    let sparse = path.starts_with(SPARSE_DIR);
    let mut found = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        let at = |k: usize| toks.get(i + k).map_or("", Token::code);
        if t.is(".")
            && let Some(name) = toks.get(i + 1).and_then(Token::ident)
        {
            let open = at(2) == "(";
            let empty = open && at(3) == ")";
            let call = open || at(2) == "::";
            let hit = (empty && NO_ARG_METHODS.contains(&name))
                || (call && METHODS.contains(&name))
                || (open && name == "svd" && matches!(at(3), "true" | "false"))
                || (open && name == "rank" && !empty)
                || (call && !sparse && SPARSE_METHODS.contains(&name));
            if hit {
                found.push((
                    toks[i + 1].line,
                    format!("dense decomposition `.{name}(..)`"),
                ));
            }
        }
        let Some(name) = t.ident() else { continue };
        if DENSE_TYPES.contains(&name) {
            found.push((t.line, format!("dense decomposition type `{name}`")));
        }
        if name == "SymmetricEigen" && at(1) == "::" && matches!(at(2), "new" | "try_new") {
            found.push((t.line, format!("nalgebra's `SymmetricEigen::{}`", at(2))));
        }
        let rooted = i == 0 || !matches!(toks[i - 1].code(), "::" | ".");
        if rooted && at(1) == "::" && matches!(name, "nalgebra" | "na" | "faer") {
            let segments = path_segments(toks, i + 1);
            let bad = if name == "faer" {
                if sparse && segments.first().is_some_and(|s| s.text == "sparse") {
                    None
                } else {
                    segments
                        .iter()
                        .find(|s| FAER_SEGMENTS.contains(&s.text.as_str()))
                }
            } else {
                segments
                    .iter()
                    .find(|s| NALGEBRA_SEGMENTS.contains(&s.text.as_str()))
            };
            if let Some(s) = bad {
                found.push((
                    s.line,
                    format!("dense decomposition path `{name}::..::{}`", s.text),
                ));
            }
        }
    }
    found
}

/// The segments of the path that continues at `toks[i]` (a `::`): plain segments, every name in
/// a `{..}` group of a `use`, turbofish arguments skipped.
fn path_segments(toks: &[Token], mut i: usize) -> Vec<&Token> {
    let mut out = Vec::new();
    while toks.get(i).is_some_and(|t| t.is("::")) {
        let Some(next) = toks.get(i + 1) else { break };
        if next.ident().is_some() {
            out.push(next);
            i += 2;
        } else if next.is("{") {
            let close = matching(toks, i + 1);
            out.extend(toks[i + 2..close].iter().filter(|t| t.ident().is_some()));
            i = close + 1;
        } else if next.is("<") {
            let mut depth = 0usize;
            let mut j = i + 1;
            while let Some(t) = toks.get(j) {
                depth += t.code().matches('<').count();
                depth = depth.saturating_sub(t.code().matches('>').count());
                j += 1;
                if depth == 0 {
                    break;
                }
            }
            i = j;
        } else {
            break;
        }
    }
    out
}

/// (b) A second sparse product: in one function, a CSR row access (a row window
/// `p[r]..p[r + 1]` / `w[0]..w[1]`, or a `(columns, values)` row of a CSR accessor), a product
/// with an indexed operand (`v * x[c]`, `x[cols[k]] * vals[k]`) and an accumulation (`+=`,
/// `sum`, `fold`). Building CSR arrays (no product) and dense rows (`m.row(i).iter()`) pass.
fn product_kernels(path: &str, toks: &[Token]) -> Vec<Found> {
    if path == KERNEL_FILE {
        return Vec::new();
    }
    let mut found = Vec::new();
    for region in fn_regions(toks) {
        let r = &toks[region];
        let accumulates = r
            .iter()
            .any(|t| t.is("+=") || matches!(t.ident(), Some("sum" | "sum_pairs" | "fold")));
        if !accumulates || !has_csr_row_access(r) {
            continue;
        }
        if let Some(k) = (1..r.len()).find(|&k| is_indexed_product(r, k)) {
            found.push((r[k].line, "a hand-written sparse row product".into()));
        }
    }
    found
}

fn has_csr_row_access(r: &[Token]) -> bool {
    (0..r.len()).any(|k| is_row_window(r, k) || is_csr_row(r, k))
}

/// `r[k]` is the `..` of `a[e]..a[e + 1]` (also `self.a[..]` on the right) or of `w[j]..w[j + 1]`
/// with literal `j`.
fn is_row_window(r: &[Token], k: usize) -> bool {
    if !r[k].is("..") || k < 2 || !r[k - 1].is("]") {
        return false;
    }
    let Some(open) = (0..k - 1)
        .rev()
        .find(|&j| r[j].is("[") && matching(r, j) == k - 1)
    else {
        return false;
    };
    let Some(name) = open.checked_sub(1).and_then(|j| r[j].ident()) else {
        return false;
    };
    let left: Vec<&str> = r[open + 1..k - 1].iter().map(Token::code).collect();
    let mut m = k + 1;
    while r.get(m).is_some_and(|t| t.ident().is_some()) && r.get(m + 1).is_some_and(|t| t.is(".")) {
        m += 2;
    }
    if r.get(m).and_then(Token::ident) != Some(name) || !r.get(m + 1).is_some_and(|t| t.is("[")) {
        return false;
    }
    let close = matching(r, m + 1);
    let right: Vec<&str> = r[m + 2..close].iter().map(Token::code).collect();
    let plus_one = right.len() == left.len() + 2
        && right[..left.len()] == left[..]
        && right[left.len()..] == ["+", "1"];
    let next_literal = match (&r[open + 1..k - 1], &r[m + 2..close]) {
        ([a], [b]) => {
            matches!((a.kind, b.kind), (Kind::Int(Some(x)), Kind::Int(Some(y))) if y == x + 1)
        }
        _ => false,
    };
    plus_one || next_literal
}

/// `r[k]` is the `.` of a `.row(..)` call whose result is a `(columns, values)` pair: taken apart
/// by `let (a, b) =` or `for (a, b) in`, indexed by `.0` / `.1`, or mapped by `|(a, b)|`.
fn is_csr_row(r: &[Token], k: usize) -> bool {
    if !(r[k].is(".")
        && r.get(k + 1).is_some_and(|t| t.is_ident("row"))
        && r.get(k + 2).is_some_and(|t| t.is("(")))
    {
        return false;
    }
    let close = matching(r, k + 2);
    let after: Vec<&Token> = r.iter().skip(close + 1).take(5).collect();
    let field =
        after.len() >= 2 && after[0].is(".") && matches!(after[1].kind, Kind::Int(Some(0 | 1)));
    let tuple_closure = after.len() >= 5
        && after[0].is(".")
        && after[1].ident().is_some()
        && after[2].is("(")
        && after[3].is("|")
        && after[4].is("(");
    let start = (0..k)
        .rev()
        .find(|&j| matches!(r[j].code(), ";" | "{" | "}"))
        .map_or(0, |j| j + 1);
    let destructured = r[start].ident().is_some_and(|w| w == "let" || w == "for")
        && r.get(start + 1).is_some_and(|t| t.is("("))
        && {
            let end = matching(r, start + 1);
            let mut depth = 0i32;
            let mut commas = 0;
            for t in &r[start + 2..end] {
                match t.code() {
                    "(" | "[" | "{" => depth += 1,
                    ")" | "]" | "}" => depth -= 1,
                    "," if depth == 0 => commas += 1,
                    _ => {}
                }
            }
            commas == 1
        };
    field || tuple_closure || destructured
}

/// `r[k]` is a binary `*` with an indexed operand on either side.
fn is_indexed_product(r: &[Token], k: usize) -> bool {
    let binary = matches!(r[k - 1].kind, Kind::Ident | Kind::Int(_) | Kind::Float)
        || r[k - 1].is(")")
        || r[k - 1].is("]");
    let indexed_right = r.get(k + 1).is_some_and(|t| t.ident().is_some())
        && r.get(k + 2).is_some_and(|t| t.is("["));
    r[k].is("*") && binary && (r[k - 1].is("]") || indexed_right)
}

/// The token ranges from one `fn` to the next (the first from the start of the file): small
/// enough to stand for "the same function", and no parsing needed.
fn fn_regions(toks: &[Token]) -> Vec<std::ops::Range<usize>> {
    let mut starts: Vec<usize> = vec![0];
    starts.extend((1..toks.len()).filter(|&i| toks[i].is_ident("fn")));
    let ends = starts.iter().skip(1).copied().chain([toks.len()]);
    starts.iter().zip(ends).map(|(&s, e)| s..e).collect()
}

/// (d) `#[path = ..]` or `#![path = ..]`, or `include!` of a `.rs` file, in `crates/`.
fn path_attributes(path: &str, toks: &[Token]) -> Vec<Found> {
    if !path.starts_with("crates/") {
        return Vec::new();
    }
    let mut found = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        let at = |k: usize| toks.get(i + k).map_or("", Token::code);
        if t.is("#") {
            let skip = usize::from(at(1) == "!");
            if at(1 + skip) == "[" && at(2 + skip) == "path" && at(3 + skip) == "=" {
                found.push((t.line, "`#[path]` attribute".into()));
            }
        }
        if t.is_ident("include")
            && at(1) == "!"
            && at(2) == "("
            && toks
                .get(i + 3)
                .is_some_and(|s| s.kind == Kind::Str && s.text.ends_with(".rs"))
        {
            found.push((t.line, "`include!` of a Rust file".into()));
        }
    }
    found
}

/// Constants of well-known generators (hexadecimal; literals are compared by value): SplitMix64's
/// increment and finalizer, Knuth's MMIX / PCG LCG, xorshift64*, wyrand, Lehmer64, PCG32's
/// defaults, drand48, Numerical Recipes, C's `rand` and MINSTD.
const PRNG_CONSTANTS: &[&str] = &[
    "9E3779B97F4A7C15",
    "BF58476D1CE4E5B9",
    "94D049BB133111EB",
    "5851F42D4C957F2D",
    "14057B7EF767814F",
    "2545F4914F6CDD1D",
    "A0761D6478BD642F",
    "E7037ED1A0B428DB",
    "DA942042E4DD58B5",
    "853C49E6748FEA9B",
    "DA3E39CB94B95BDB",
    "5DEECE66D",
    "19660D",
    "3C6EF35F",
    "41C64E6D",
    "41A7",
    "BC8F",
];

/// PRNG crates (a second generator by dependency).
const PRNG_CRATES: &[&str] = &[
    "rand",
    "rand_core",
    "rand_chacha",
    "rand_pcg",
    "rand_xoshiro",
    "rand_distr",
    "fastrand",
    "oorandom",
    "nanorand",
    "tinyrand",
];

fn prng_name(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    ["Rng", "RNG", "Prng", "PRNG", "Lcg", "LCG"]
        .iter()
        .any(|p| name.contains(p))
        || [
            "xorshift",
            "xoshiro",
            "xoroshiro",
            "splitmix",
            "pcg",
            "wyrand",
            "mersenne",
            "mt19937",
        ]
        .iter()
        .any(|p| lower.contains(p))
}

/// (e) A PRNG outside `rng.rs`: a generator constant, a type named like one that does not wrap
/// `Rng`, xorshift steps or xoshiro rotations, a function stepping a bare `&mut u64` state, or a
/// PRNG crate.
/// (h) The type `(Engine, String)` (an engine with the reason it was chosen) outside
/// [`RULES_FILE`].
fn engine_rules(path: &str, toks: &[Token]) -> Vec<Found> {
    if path == RULES_FILE {
        return Vec::new();
    }
    let pattern = ["(", "Engine", ",", "String", ")"];
    (0..toks.len().saturating_sub(pattern.len() - 1))
        .filter(|&i| pattern.iter().enumerate().all(|(k, p)| toks[i + k].is(p)))
        .map(|i| {
            (
                toks[i].line,
                "an engine choice outside the pipeline's rules.rs".into(),
            )
        })
        .collect()
}

/// Rayon's entry points into a parallel iterator.
const PARALLEL_SOURCES: &[&str] = &[
    "par_iter",
    "par_iter_mut",
    "into_par_iter",
    "par_chunks",
    "par_chunks_mut",
    "par_chunks_exact",
    "par_windows",
    "par_bridge",
];
/// Parallel-iterator methods that combine items along rayon's splitting tree.
const TREE_REDUCTIONS: &[&str] = &[
    "sum",
    "product",
    "reduce",
    "reduce_with",
    "try_reduce",
    "try_reduce_with",
    "fold",
    "fold_with",
    "try_fold",
    "fold_chunks",
];
/// Methods that end the parallel chain without combining its items.
const CHAIN_ENDS: &[&str] = &[
    "collect",
    "collect_into_vec",
    "unzip",
    "for_each",
    "for_each_with",
    "for_each_init",
    "try_for_each",
    "count",
    "any",
    "all",
];

/// (h) From a rayon entry point ([`PARALLEL_SOURCES`]), the method chain at its own bracket
/// depth, up to the end of the statement or a method that ends it ([`CHAIN_ENDS`]): a
/// [`TREE_REDUCTIONS`] method on it. Reductions inside closures (`.map(|c| c.iter().sum())`)
/// are serial and pass, and so does `collect` followed by a serial sum.
fn parallel_reductions(toks: &[Token]) -> Vec<Found> {
    let mut found = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        if !t
            .ident()
            .is_some_and(|name| PARALLEL_SOURCES.contains(&name))
            || !toks.get(i + 1).is_some_and(|t| t.is("("))
        {
            continue;
        }
        let mut depth = 0i64;
        for k in i + 1..toks.len() {
            match toks[k].code() {
                "(" | "[" | "{" => depth += 1,
                ")" | "]" | "}" => depth -= 1,
                ";" | "," if depth == 0 => break,
                _ => {}
            }
            if depth < 0 {
                break;
            }
            if depth > 0 || !toks[k].is(".") {
                continue;
            }
            let Some(name) = toks.get(k + 1).and_then(Token::ident) else {
                continue;
            };
            if CHAIN_ENDS.contains(&name) {
                break;
            }
            if TREE_REDUCTIONS.contains(&name) {
                found.push((
                    toks[k + 1].line,
                    format!("rayon's `.{name}(..)` combines in a stealing-dependent order"),
                ));
                break;
            }
        }
    }
    found
}

fn prngs(path: &str, toks: &[Token]) -> Vec<Found> {
    if path == RNG_FILE {
        return Vec::new();
    }
    let constants: Vec<u128> = PRNG_CONSTANTS
        .iter()
        .map(|c| u128::from_str_radix(c, 16).expect("hexadecimal"))
        .collect();
    let mut found = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        let at = |k: usize| toks.get(i + k).map_or("", Token::code);
        if let Kind::Int(Some(v)) = t.kind
            && constants.contains(&v)
        {
            found.push((t.line, format!("PRNG constant `{}`", t.text)));
        }
        if matches!(t.ident(), Some("struct" | "enum" | "union" | "type"))
            && let Some(name) = toks.get(i + 1).and_then(Token::ident)
            && prng_name(name)
        {
            let body = item_body(toks, i + 2);
            if !body.iter().any(|b| b.is_ident("Rng")) {
                found.push((
                    t.line,
                    format!("PRNG type `{name}` (it holds no `obsblock_graph::Rng`)"),
                ));
            }
        }
        if let Some(name) = t.ident()
            && PRNG_CRATES.contains(&name)
            && at(1) == "::"
            && (i == 0 || !matches!(toks[i - 1].code(), "::" | "."))
        {
            found.push((t.line, format!("PRNG crate `{name}`")));
        }
    }
    for region in fn_regions(toks) {
        let r = &toks[region];
        let shifts: Vec<usize> = (0..r.len()).filter(|&k| is_xor_shift(r, k)).collect();
        if shifts.len() >= 2 {
            found.push((r[shifts[0]].line, "xorshift steps (`x ^= x << k`)".into()));
        }
        let rotation = (0..r.len()).find(|&k| {
            matches!(r[k].ident(), Some("rotate_left" | "rotate_right"))
                && r.get(k + 1).is_some_and(|t| t.is("("))
                && r.get(k + 2).is_some_and(|t| matches!(t.kind, Kind::Int(_)))
        });
        if let Some(k) = rotation
            && r.iter().any(|t| t.is("^="))
            && r.iter().any(|t| t.is("<<") || t.is(">>"))
        {
            found.push((r[k].line, "xoshiro-style rotations and shifts".into()));
        }
        if r.first().is_some_and(|t| t.is_ident("fn"))
            && let Some(open) = (0..r.len()).find(|&k| r[k].is("("))
        {
            let params = &r[open..matching(r, open)];
            let bare_state = params
                .windows(3)
                .any(|w| w[0].is("&") && w[1].is_ident("mut") && w[2].is_ident("u64"));
            let steps = r
                .iter()
                .any(|t| t.is("^=") || matches!(t.ident(), Some("wrapping_mul" | "wrapping_add")));
            if bare_state && steps {
                found.push((
                    r[0].line,
                    "a generator stepping a bare `&mut u64` state".into(),
                ));
            }
        }
    }
    found.sort_by_key(|f| f.0);
    found
}

/// `x ^= x << k`, `x ^= x >> k` or `x ^ (x >> k)` at `r[k]`.
fn is_xor_shift(r: &[Token], k: usize) -> bool {
    let Some(x) = r[k].ident() else { return false };
    let code = |j: usize| r.get(k + j).map_or("", Token::code);
    let shift = |j: usize| {
        code(j) == x
            && matches!(code(j + 1), "<<" | ">>")
            && r.get(k + j + 2)
                .is_some_and(|t| matches!(t.kind, Kind::Int(_)))
    };
    (code(1) == "^=" && shift(2)) || (code(1) == "^" && code(2) == "(" && shift(3))
}

/// The tokens of an item's body from `toks[i]`: a `(..)` or `{..}` group, or up to the `;`.
fn item_body(toks: &[Token], i: usize) -> &[Token] {
    let Some(start) = (i..toks.len()).find(|&j| matches!(toks[j].code(), "(" | "{" | ";" | "="))
    else {
        return &[];
    };
    if matches!(toks[start].code(), "(" | "{") {
        &toks[start..=matching(toks, start)]
    } else {
        let end = (start..toks.len())
            .find(|&j| toks[j].is(";"))
            .unwrap_or(toks.len());
        &toks[start..end]
    }
}

mod lexer;
mod samples;

use lexer::{Kind, Token, matching, tokenize};
