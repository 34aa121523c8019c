//! Shared test helpers: seeded matrix generators (random dense, Laplacians, hard cases) on the
//! graph crate's PRNG, and property checks scaled by norm, size and machine epsilon.

#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
pub use obsblock_graph::Rng;
use obsblock_linalg::{Backend, C64, Eigen, EigenVectors, NullSpace, Qr, RankTolerance, Svd};

pub const EPS: f64 = f64::EPSILON;

/// Residual bound factor: a backward-stable algorithm stays well below `SLACK * n * eps * ||A||`.
pub const SLACK: f64 = 50.0;

/// Seeded random matrices, drawn from the graph crate's [`Rng`] (xoshiro256**, the workspace's
/// one PRNG: identical on every platform).
pub trait RandomMatrices {
    /// Uniform in [-1, 1).
    fn signed(&mut self) -> f64;

    fn real(&mut self, m: usize, n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(m, n, |_, _| self.signed())
    }

    fn complex(&mut self, m: usize, n: usize) -> DMatrix<C64> {
        DMatrix::from_fn(m, n, |_, _| C64::new(self.signed(), self.signed()))
    }

    fn symmetric(&mut self, n: usize) -> DMatrix<f64> {
        let a = self.real(n, n);
        (&a + a.transpose()) * 0.5
    }

    /// Laplacian of a seeded random graph, edge probability `p`, weights in [0.5, 1.5).
    fn laplacian(&mut self, n: usize, p: f64, directed: bool) -> DMatrix<f64>;
}

impl RandomMatrices for Rng {
    fn signed(&mut self) -> f64 {
        self.uniform(-1.0, 1.0)
    }

    fn laplacian(&mut self, n: usize, p: f64, directed: bool) -> DMatrix<f64> {
        let mut l = DMatrix::zeros(n, n);
        for i in 0..n {
            for k in 0..n {
                if i == k || (!directed && k < i) {
                    continue;
                }
                if self.chance(p) {
                    let w = self.uniform(0.5, 1.5);
                    l[(k, i)] -= w;
                    l[(k, k)] += w;
                    if !directed {
                        l[(i, k)] -= w;
                        l[(i, i)] += w;
                    }
                }
            }
        }
        l
    }
}

pub fn complexify(a: &DMatrix<f64>) -> DMatrix<C64> {
    a.map(|x| C64::new(x, 0.0))
}

/// Frobenius norm, at least 1e-300 so ratios stay finite.
pub fn fro(a: &DMatrix<C64>) -> f64 {
    a.norm().max(1e-300)
}

/// `||Q^H Q - I||_F` for a complex matrix with orthonormal columns.
pub fn orthogonality(q: &DMatrix<C64>) -> f64 {
    (q.adjoint() * q - DMatrix::identity(q.ncols(), q.ncols())).norm()
}

pub fn orthogonality_real(q: &DMatrix<f64>) -> f64 {
    (q.transpose() * q - DMatrix::identity(q.ncols(), q.ncols())).norm()
}

/// Assert `value <= SLACK * n * eps * scale`, with a message naming the property.
pub fn assert_small(what: &str, value: f64, n: usize, scale: f64) {
    let bound = SLACK * n.max(1) as f64 * EPS * scale.max(1e-300);
    assert!(
        value <= bound,
        "{what}: {value:.3e} exceeds {bound:.3e} (n = {n})"
    );
}

/// Every property of a general eigendecomposition with both vector sets.
pub fn check_eigen(a: &DMatrix<f64>, eig: &Eigen) {
    let n = a.nrows();
    let ac = complexify(a);
    let norm = fro(&ac);
    let lambda = DMatrix::from_diagonal(&eig.values);
    assert_eq!(eig.values.len(), n);
    // Conjugate pairs adjacent, positive imaginary part first.
    let mut k = 0;
    while k < n {
        let z = eig.values[k];
        if z.im != 0.0 {
            assert!(
                z.im > 0.0,
                "pair at {k} starts with negative imaginary part: {z}"
            );
            assert!(k + 1 < n, "unpaired complex eigenvalue {z}");
            assert_eq!(eig.values[k + 1], z.conj(), "pair at {k} not conjugate");
            k += 2;
        } else {
            k += 1;
        }
    }
    if let Some(v) = &eig.right {
        assert_eq!(v.shape(), (n, n));
        let r = (&ac * v - v * &lambda).norm();
        assert_small("||A V - V Lambda||", r, n, norm);
        check_unit_columns(v, &eig.values);
    }
    if let Some(w) = &eig.left {
        assert_eq!(w.shape(), (n, n));
        let r = (w.transpose() * &ac - &lambda * w.transpose()).norm();
        assert_small("||W^T A - Lambda W^T||", r, n, norm);
        check_unit_columns(w, &eig.values);
    }
}

/// Unit columns; real eigenvalues have real columns.
fn check_unit_columns(v: &DMatrix<C64>, values: &DVector<C64>) {
    for (j, col) in v.column_iter().enumerate() {
        assert!(
            (col.norm() - 1.0).abs() < 1e-12,
            "column {j} has norm {}",
            col.norm()
        );
        if values[j].im == 0.0 {
            assert!(
                col.iter().all(|z| z.im == 0.0),
                "real eigenvalue {j} has a complex vector"
            );
        }
    }
}

pub fn check_svd<T>(a: &DMatrix<C64>, svd: &Svd<T>, to_c: impl Fn(&DMatrix<T>) -> DMatrix<C64>)
where
    T: nalgebra::Scalar,
{
    let (m, n) = a.shape();
    let (u, v) = (to_c(&svd.u), to_c(&svd.v));
    assert_eq!(u.shape(), (m, m), "U must be square");
    assert_eq!(v.shape(), (n, n), "V must be square");
    assert_eq!(svd.s.len(), m.min(n));
    for i in 1..svd.s.len() {
        assert!(
            svd.s[i - 1] >= svd.s[i],
            "singular values not descending: {}",
            svd.s
        );
    }
    assert!(svd.s.iter().all(|&s| s >= 0.0));
    let size = m.max(n);
    assert_small("||U^H U - I||", orthogonality(&u), size, 1.0);
    assert_small("||V^H V - I||", orthogonality(&v), size, 1.0);
    let mut sigma = DMatrix::<C64>::zeros(m, n);
    for (i, s) in svd.s.iter().enumerate() {
        sigma[(i, i)] = C64::new(*s, 0.0);
    }
    let r = (a - &u * sigma * v.adjoint()).norm();
    assert_small("||A - U S V^H||", r, size, fro(a));
}

pub fn check_null(a: &DMatrix<C64>, ns: &NullSpace<C64>, expected_dim: usize) {
    let (m, n) = a.shape();
    assert_eq!(
        ns.basis.shape(),
        (n, expected_dim),
        "null space dimension, values {}",
        ns.singular_values
    );
    assert_eq!(ns.rank, n - expected_dim);
    if expected_dim > 0 {
        assert_small("||A N||", (a * &ns.basis).norm(), m.max(n), fro(a));
        assert_small("||N^H N - I||", orthogonality(&ns.basis), n, 1.0);
    }
}

pub fn check_qr(a: &DMatrix<C64>, qr: &Qr<C64>) {
    let (m, n) = a.shape();
    assert_eq!(qr.q.shape(), (m, m));
    assert_eq!(qr.r.shape(), (m, n));
    for j in 0..n {
        for i in j + 1..m {
            assert!(
                qr.r[(i, j)].norm() == 0.0,
                "R not upper triangular at ({i}, {j})"
            );
        }
    }
    assert_small("||Q^H Q - I||", orthogonality(&qr.q), m, 1.0);
    assert_small("||A - Q R||", (a - &qr.q * &qr.r).norm(), m.max(n), fro(a));
}

/// `||A X - B|| / (||A|| ||X||)`, the backward error of a solve.
pub fn solve_backward_error(a: &DMatrix<C64>, x: &DMatrix<C64>, b: &DMatrix<C64>) -> f64 {
    (a * x - b).norm() / (fro(a) * fro(x) + fro(b))
}

/// Match eigenvalues of one decomposition to another's (greedy nearest), returning the largest gap.
pub fn eigenvalue_distance(a: &DVector<C64>, b: &DVector<C64>) -> f64 {
    let mut used = vec![false; b.len()];
    let mut worst = 0.0_f64;
    for z in a.iter() {
        let (mut best, mut best_d) = (usize::MAX, f64::INFINITY);
        for (j, w) in b.iter().enumerate() {
            if !used[j] && (z - w).norm() < best_d {
                best = j;
                best_d = (z - w).norm();
            }
        }
        used[best] = true;
        worst = worst.max(best_d);
    }
    worst
}

/// A general eigendecomposition with both vector sets, checked.
pub fn eigen_checked<B: Backend>(b: B, a: &DMatrix<f64>) -> Eigen {
    let eig = b.eigen(a, EigenVectors::Both).expect("eigen");
    check_eigen(a, &eig);
    eig
}

pub fn null_checked<B: Backend>(b: B, a: &DMatrix<C64>, dim: usize) {
    let ns = b.null_space(a, RankTolerance::Default).expect("null space");
    check_null(a, &ns, dim);
}
