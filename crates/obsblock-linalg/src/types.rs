//! Result types of the decompositions, shared by every backend, and the backend-independent parts
//! of using them (triangular solves, null-space extraction).

use nalgebra::{ComplexField, DMatrix, DVector};

use crate::{C64, LinalgError};

/// Which eigenvectors a general eigendecomposition should compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EigenVectors {
    /// Eigenvalues only (cheapest).
    None,
    /// Right eigenvectors `A v = lambda v`.
    #[default]
    Right,
    /// Right and left eigenvectors (`w^T A = lambda w^T`).
    Both,
}

/// Eigendecomposition of a general real matrix.
#[derive(Debug, Clone)]
pub struct Eigen {
    /// Eigenvalues; conjugate pairs adjacent, positive imaginary part first.
    pub values: DVector<C64>,
    /// Right eigenvectors as unit-norm columns (when asked for).
    pub right: Option<DMatrix<C64>>,
    /// Left eigenvectors as unit-norm columns, `w_i^T A = lambda_i w_i^T` (when asked for).
    pub left: Option<DMatrix<C64>>,
}

/// Eigendecomposition of a real symmetric matrix.
#[derive(Debug, Clone)]
pub struct SymmetricEigen {
    /// Eigenvalues, ascending.
    pub values: DVector<f64>,
    /// Orthonormal eigenvectors as columns (when asked for).
    pub vectors: Option<DMatrix<f64>>,
}

/// Full singular value decomposition `A = U diag(s) V^H`.
#[derive(Debug, Clone)]
pub struct Svd<T: nalgebra::Scalar> {
    /// Left singular vectors, m x m unitary.
    pub u: DMatrix<T>,
    /// Singular values, descending, length min(m, n).
    pub s: DVector<f64>,
    /// Right singular vectors, n x n unitary (columns are the `v_i`, not `V^H`).
    pub v: DMatrix<T>,
}

/// Householder QR `A = Q R` with full square `Q`.
#[derive(Debug, Clone)]
pub struct Qr<T: nalgebra::Scalar> {
    /// m x m unitary.
    pub q: DMatrix<T>,
    /// m x n upper triangular (trapezoidal).
    pub r: DMatrix<T>,
}

/// Real Schur form `A = Q T Q^T`.
#[derive(Debug, Clone)]
pub struct RealSchur {
    /// Orthogonal Schur vectors.
    pub q: DMatrix<f64>,
    /// Quasi upper triangular factor with 1x1 and standardised 2x2 diagonal blocks.
    pub t: DMatrix<f64>,
}

/// How small a singular value must be to count as zero in a rank decision.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RankTolerance {
    /// `max(m, n) * f64::EPSILON * sigma_max`, the LAPACK / NumPy / MATLAB default.
    #[default]
    Default,
    /// `factor * sigma_max`.
    Relative(f64),
    /// A fixed threshold.
    Absolute(f64),
}

impl RankTolerance {
    /// The threshold for a matrix of shape `rows x cols` with largest singular value `sigma_max`.
    pub fn threshold(self, rows: usize, cols: usize, sigma_max: f64) -> f64 {
        match self {
            Self::Default => rows.max(cols) as f64 * f64::EPSILON * sigma_max,
            Self::Relative(f) => f * sigma_max,
            Self::Absolute(t) => t,
        }
    }
}

/// An orthonormal basis of a null space, with what the rank decision was based on.
#[derive(Debug, Clone)]
pub struct NullSpace<T: nalgebra::Scalar> {
    /// Orthonormal basis vectors as columns (n x k, possibly k = 0).
    pub basis: DMatrix<T>,
    /// The numerical rank of the matrix.
    pub rank: usize,
    /// The threshold singular values were compared against.
    pub threshold: f64,
    /// All singular values, descending.
    pub singular_values: DVector<f64>,
}

impl<T: ComplexField<RealField = f64> + Copy> NullSpace<T> {
    /// The null space from a full SVD of a `rows x cols` matrix: the columns of `V` past the rank.
    pub fn from_svd(svd: &Svd<T>, rows: usize, cols: usize, tol: RankTolerance) -> Self {
        Self::from_values_and_v(svd.s.clone(), &svd.v, rows, cols, tol)
    }

    /// The null space from descending singular values `s` and the full `V` of a `rows x cols`
    /// matrix (for backends that compute `V` without `U`).
    pub fn from_values_and_v(
        s: DVector<f64>,
        v: &DMatrix<T>,
        rows: usize,
        cols: usize,
        tol: RankTolerance,
    ) -> Self {
        let sigma_max = s.iter().copied().fold(0.0, f64::max);
        let threshold = tol.threshold(rows, cols, sigma_max);
        let rank = s.iter().filter(|&&x| x > threshold).count();
        let basis = v.columns(rank, cols - rank).into_owned();
        Self {
            basis,
            rank,
            threshold,
            singular_values: s,
        }
    }
}

/// LU factorization `P A = L U` with partial pivoting; solves reuse it.
#[derive(Debug, Clone)]
pub struct Lu<T: nalgebra::Scalar> {
    /// `L` (unit lower, diagonal not stored) and `U` packed in one square matrix.
    pub factors: DMatrix<T>,
    /// Row permutation: row `i` of `P A` is row `perm[i]` of `A`.
    pub perm: Vec<usize>,
}

impl<T: ComplexField<RealField = f64> + Copy> Lu<T> {
    /// Order of the factored matrix.
    pub fn dim(&self) -> usize {
        self.factors.nrows()
    }

    /// A cheap reciprocal condition estimate: smallest over largest pivot magnitude of `U`.
    pub fn pivot_ratio(&self) -> f64 {
        let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
        for i in 0..self.dim() {
            let p = self.factors[(i, i)].modulus();
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if hi == 0.0 { 0.0 } else { lo / hi }
    }

    /// Solve `A X = B`. Errors when the factorization is singular to working precision
    /// (pivot ratio below `n * eps`) or `B` has the wrong number of rows.
    pub fn solve(&self, b: &DMatrix<T>) -> Result<DMatrix<T>, LinalgError> {
        let n = self.dim();
        if b.nrows() != n {
            return Err(LinalgError::DimensionMismatch {
                operation: "LU solve",
                expected: format!("right-hand side with {n} rows"),
                found: format!("{} rows", b.nrows()),
            });
        }
        let rcond = self.pivot_ratio();
        if rcond.is_nan() || rcond <= n as f64 * f64::EPSILON {
            return Err(LinalgError::Singular {
                operation: "LU solve",
                rcond,
            });
        }
        let mut x = DMatrix::from_fn(n, b.ncols(), |i, j| b[(self.perm[i], j)]);
        for j in 0..x.ncols() {
            // Forward substitution with unit lower L.
            for k in 0..n {
                let xk = x[(k, j)];
                if xk != T::zero() {
                    for i in k + 1..n {
                        x[(i, j)] -= self.factors[(i, k)] * xk;
                    }
                }
            }
            // Back substitution with U.
            for k in (0..n).rev() {
                let xk = x[(k, j)] / self.factors[(k, k)];
                x[(k, j)] = xk;
                if xk != T::zero() {
                    for i in 0..k {
                        x[(i, j)] -= self.factors[(i, k)] * xk;
                    }
                }
            }
        }
        Ok(x)
    }

    /// Solve `A^T X = B` (transpose, not conjugate transpose).
    pub fn solve_transpose(&self, b: &DMatrix<T>) -> Result<DMatrix<T>, LinalgError> {
        let n = self.dim();
        if b.nrows() != n {
            return Err(LinalgError::DimensionMismatch {
                operation: "LU transpose solve",
                expected: format!("right-hand side with {n} rows"),
                found: format!("{} rows", b.nrows()),
            });
        }
        let rcond = self.pivot_ratio();
        if rcond.is_nan() || rcond <= n as f64 * f64::EPSILON {
            return Err(LinalgError::Singular {
                operation: "LU transpose solve",
                rcond,
            });
        }
        // A^T = U^T L^T P, so solve U^T y = b, L^T z = y, x = P^T z.
        let mut y = b.clone();
        for j in 0..y.ncols() {
            for k in 0..n {
                let mut s = y[(k, j)];
                for i in 0..k {
                    s -= self.factors[(i, k)] * y[(i, j)];
                }
                y[(k, j)] = s / self.factors[(k, k)];
            }
            for k in (0..n).rev() {
                let mut s = y[(k, j)];
                for i in k + 1..n {
                    s -= self.factors[(i, k)] * y[(i, j)];
                }
                y[(k, j)] = s;
            }
        }
        let mut x = DMatrix::zeros(n, b.ncols());
        for i in 0..n {
            for j in 0..b.ncols() {
                x[(self.perm[i], j)] = y[(i, j)];
            }
        }
        Ok(x)
    }
}

/// Check that a matrix is non-empty and finite; used by every backend before decomposing.
pub(crate) fn check_finite<T: ComplexField<RealField = f64> + Copy>(
    operation: &'static str,
    a: &DMatrix<T>,
) -> Result<(), LinalgError> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Err(LinalgError::Empty { operation });
    }
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let z = a[(i, j)];
            if !(z.real().is_finite() && z.imaginary().is_finite()) {
                return Err(LinalgError::NonFinite {
                    operation,
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// Check that a matrix is square (and non-empty, finite).
pub(crate) fn check_square<T: ComplexField<RealField = f64> + Copy>(
    operation: &'static str,
    a: &DMatrix<T>,
) -> Result<(), LinalgError> {
    if a.nrows() != a.ncols() {
        return Err(LinalgError::NotSquare {
            operation,
            rows: a.nrows(),
            cols: a.ncols(),
        });
    }
    check_finite(operation, a)
}

/// Indices that sort `s` descending (stable, NaN-free input assumed).
fn descending_order(s: &DVector<f64>) -> Vec<usize> {
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by(|&i, &j| s[j].total_cmp(&s[i]));
    order
}

fn all_finite<T: ComplexField<RealField = f64> + Copy>(a: &DMatrix<T>) -> bool {
    a.iter()
        .all(|z| z.real().is_finite() && z.imaginary().is_finite())
}

/// Singular values sorted descending; `fail` when one is not finite (a failed iteration).
pub(crate) fn sorted_singular_values(
    s: DVector<f64>,
    fail: LinalgError,
) -> Result<DVector<f64>, LinalgError> {
    if !all_finite(&DMatrix::from_column_slice(s.len(), 1, s.as_slice())) {
        return Err(fail);
    }
    let order = descending_order(&s);
    Ok(DVector::from_iterator(s.len(), order.iter().map(|&i| s[i])))
}

/// A full SVD from a backend's raw output: checked finite (else `fail`), values sorted descending
/// with the leading `min(m, n)` columns of `U` and `V` permuted alike (the complements stay).
pub(crate) fn sorted_svd<T: ComplexField<RealField = f64> + Copy>(
    u: DMatrix<T>,
    s: DVector<f64>,
    v: DMatrix<T>,
    fail: LinalgError,
) -> Result<Svd<T>, LinalgError> {
    if !(all_finite(&u) && all_finite(&v)) {
        return Err(fail);
    }
    let s_sorted = sorted_singular_values(s.clone(), fail)?;
    if s_sorted == s {
        return Ok(Svd { u, s, v });
    }
    let order = descending_order(&s);
    let permute = |x: &DMatrix<T>| {
        let mut y = x.clone();
        for (dst, &src) in order.iter().enumerate() {
            y.set_column(dst, &x.column(src));
        }
        y
    };
    Ok(Svd {
        u: permute(&u),
        s: s_sorted,
        v: permute(&v),
    })
}

/// A [`SymmetricEigen`] with values sorted ascending and the vector columns permuted alike;
/// `fail` when a value is not finite (a failed iteration).
pub(crate) fn sorted_symmetric(
    values: DVector<f64>,
    vectors: Option<DMatrix<f64>>,
    fail: LinalgError,
) -> Result<SymmetricEigen, LinalgError> {
    if !values.iter().all(|x| x.is_finite()) {
        return Err(fail);
    }
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
    Ok(SymmetricEigen {
        values: DVector::from_iterator(values.len(), order.iter().map(|&i| values[i])),
        vectors: vectors.map(|v| v.select_columns(&order)),
    })
}
