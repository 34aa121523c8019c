//! The matrix exponential by scaling and squaring with Padé approximants.
//!
//! N. J. Higham, "The scaling and squaring method for the matrix exponential revisited",
//! SIAM J. Matrix Anal. Appl. 26(4), 2005: the [m/m] Padé approximant `r_m`, m in
//! {3, 5, 7, 9, 13}, has relative backward error at most the unit roundoff `u = 2^-53`,
//! `r_m(A) = exp(A + E)` with `||E|| <= u ||A||`, as long as the argument is below `theta_m`
//! (the table below); larger arguments are scaled by `2^-s`, approximated with `r_13` and squared
//! `s` times.
//!
//! The choice of m and s follows the refinement of A. H. Al-Mohy and N. J. Higham, "A new
//! scaling and squaring algorithm for the matrix exponential", SIAM J. Matrix Anal. Appl. 31(3),
//! 2009 (Algorithm 5.1, the method behind MATLAB's and SciPy's `expm`): the backward error
//! depends on `||A^k||^(1/k)` rather than `||A||`, which for non-normal matrices (the closed loops
//! here, with large feedback and observer gains coupling small eigenvalues) can be orders of
//! magnitude smaller. Scaling by `||A||` alone would then square tens of times more than needed and
//! lose digits to every squaring (a 2 x 2 triangular test with coupling 1e8 loses 9 digits that
//! way); the correction `ell(A, m)` adds squarings back only where the leading backward-error term
//! says they are needed. The norms `||A^k||_1` are computed exactly from the powers that the Padé
//! evaluation forms anyway (two more products for degree 13), and `|| |A|^(2m+1) ||_1` from
//! `2m + 1` vector products with the nonnegative matrix `|A|`.
//!
//! The Padé denominator is solved through the [`Backend`]'s LU factorization.

use nalgebra::{DMatrix, DVector};
use obsblock_linalg::Backend;

use crate::SimError;

/// `theta_m` for m = 3, 5, 7, 9, 13 (Higham 2005, Table 2.3).
const THETA: [(usize, f64); 5] = [
    (3, 1.495_585_217_958_292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504_178_996_162_932e-1),
    (9, 2.097_847_961_257_068e0),
    (13, 5.371_920_351_148_152e0),
];

/// Coefficients `b_0..b_m` of the [m/m] Padé approximant of `exp`, as in Higham 2005 (2.12):
/// `p_m(x) = sum b_j x^j`, `q_m(x) = p_m(-x)`.
fn pade_coefficients(m: usize) -> &'static [f64] {
    match m {
        3 => &[120.0, 60.0, 12.0, 1.0],
        5 => &[30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0],
        7 => &[
            17_297_280.0,
            8_648_640.0,
            1_995_840.0,
            277_200.0,
            25_200.0,
            1512.0,
            56.0,
            1.0,
        ],
        9 => &[
            17_643_225_600.0,
            8_821_612_800.0,
            2_075_673_600.0,
            302_702_400.0,
            30_270_240.0,
            2_162_160.0,
            110_880.0,
            3960.0,
            90.0,
            1.0,
        ],
        _ => &[
            64_764_752_532_480_000.0,
            32_382_376_266_240_000.0,
            7_771_770_303_897_600.0,
            1_187_353_796_428_800.0,
            129_060_195_264_000.0,
            10_559_470_521_600.0,
            670_442_572_800.0,
            33_522_128_640.0,
            1_323_241_920.0,
            40_840_800.0,
            960_960.0,
            16_380.0,
            182.0,
            1.0,
        ],
    }
}

/// How an exponential was computed: the Padé degree and the number of squarings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExpmInfo {
    /// Padé degree m (3, 5, 7, 9 or 13).
    pub degree: usize,
    /// Number of squarings s (the argument was scaled by `2^-s`).
    pub squarings: u32,
}

/// The 1-norm (largest absolute column sum) of a matrix.
pub fn norm1(a: &DMatrix<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The leading coefficient `c_{2m+1} = (m!)^2 / ((2m)! (2m+1)!)` of the backward error series
/// of `r_m`.
fn backward_error_coefficient(m: usize) -> f64 {
    let fact = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
    fact(m).powi(2) / (fact(2 * m) * fact(2 * m + 1))
}

/// `|| |A|^k ||_1` exactly: for a nonnegative matrix the 1-norm is the largest entry of
/// `1^T |A|^k`, a chain of k vector-matrix products.
fn abs_power_norm1(a: &DMatrix<f64>, k: usize) -> f64 {
    let abs = a.abs();
    let mut v = DVector::from_element(a.nrows(), 1.0).transpose();
    for _ in 0..k {
        v = &v * &abs;
    }
    v.iter().copied().fold(0.0, f64::max)
}

/// Al-Mohy–Higham's `ell(A, m)`: extra squarings needed so that the leading backward-error term
/// `|c_{2m+1}| || |A|^(2m+1) || / ||A||` is at most the unit roundoff.
fn ell(a: &DMatrix<f64>, m: usize) -> u32 {
    let n1 = norm1(a);
    if n1 == 0.0 {
        return 0;
    }
    let alpha = backward_error_coefficient(m) * abs_power_norm1(a, 2 * m + 1) / n1;
    let u = f64::EPSILON / 2.0;
    ((alpha / u).log2() / (2 * m) as f64).ceil().max(0.0) as u32
}

/// `exp(A)` for a real square matrix; see the module docs for the method.
/// `exp(A)` for a real square matrix; see the module docs for the method.
///
/// ```
/// use nalgebra::DMatrix;
/// use obsblock_linalg::Nalgebra;
/// use obsblock_sim::expm;
///
/// // A rotation generator: exp([[0, -t], [t, 0]]) = [[cos t, -sin t], [sin t, cos t]].
/// let t = 2.0_f64;
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, -t, t, 0.0]);
/// let e = expm(&Nalgebra, &a).unwrap();
/// assert!((e[(0, 0)] - t.cos()).abs() < 1e-14 && (e[(1, 0)] - t.sin()).abs() < 1e-14);
/// ```
pub fn expm<B: Backend>(backend: &B, a: &DMatrix<f64>) -> Result<DMatrix<f64>, SimError> {
    expm_with_info(backend, a).map(|(e, _)| e)
}

/// `exp(A)` together with how it was computed.
pub fn expm_with_info<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, ExpmInfo), SimError> {
    if a.nrows() != a.ncols() {
        return Err(SimError::DimensionMismatch {
            what: "matrix exponential".into(),
            expected: "a square matrix".into(),
            found: format!("{} x {}", a.nrows(), a.ncols()),
        });
    }
    crate::error::check_finite_matrix("the matrix to exponentiate", a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok((
            DMatrix::zeros(0, 0),
            ExpmInfo {
                degree: 3,
                squarings: 0,
            },
        ));
    }
    let a2 = a * a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let d = |m: &DMatrix<f64>, k: i32| norm1(m).powf(1.0 / k as f64);
    let (d4, d6) = (d(&a4, 4), d(&a6, 6));
    let eta1 = d4.max(d6);
    for &(m, theta) in &THETA[..2] {
        if eta1 <= theta && ell(a, m) == 0 {
            let r = pade_low(backend, a, &[&a2, &a4], m)?;
            return Ok((
                r,
                ExpmInfo {
                    degree: m,
                    squarings: 0,
                },
            ));
        }
    }
    let a8 = &a4 * &a4;
    let d8 = d(&a8, 8);
    let eta3 = d6.max(d8);
    for &(m, theta) in &THETA[2..4] {
        if eta3 <= theta && ell(a, m) == 0 {
            let r = pade_low(backend, a, &[&a2, &a4, &a6, &a8], m)?;
            return Ok((
                r,
                ExpmInfo {
                    degree: m,
                    squarings: 0,
                },
            ));
        }
    }
    let d10 = d(&(&a4 * &a6), 10);
    let eta5 = eta3.min(d8.max(d10));
    let theta13 = THETA[4].1;
    let mut s = if eta5 <= theta13 {
        0
    } else {
        (eta5 / theta13).log2().ceil().max(0.0) as u32
    };
    s += ell(&(a * 2f64.powi(-(s as i32))), 13);
    // For strongly non-normal matrices eta can be far below ||A||, and the scaled argument may
    // still be large in norm; should its Padé denominator then look singular to the LU solve,
    // scale further, up to Higham 2005's norm-based s (where q_13 is provably well conditioned).
    let norm = norm1(a);
    let s_max = if norm <= theta13 {
        0
    } else {
        (norm / theta13).log2().ceil() as u32
    };
    let mut r = loop {
        let sc = 2f64.powi(-(s as i32));
        let (a1, a2s, a4s, a6s) = (a * sc, &a2 * sc.powi(2), &a4 * sc.powi(4), &a6 * sc.powi(6));
        match pade13(backend, &a1, &a2s, &a4s, &a6s) {
            Err(SimError::Linalg(obsblock_linalg::LinalgError::Singular { .. })) if s < s_max => {
                s += 1
            }
            other => break other?,
        }
    };
    for _ in 0..s {
        r = &r * &r;
    }
    if r.iter().any(|x| !x.is_finite()) {
        return Err(SimError::ExponentialOverflow { norm: norm1(a) });
    }
    Ok((
        r,
        ExpmInfo {
            degree: 13,
            squarings: s,
        },
    ))
}

/// `r_m(A) = (V - U)^{-1} (V + U)` from the odd part `U = A * (...)` and the even part `V`.
fn pade_solve<B: Backend>(
    backend: &B,
    u: DMatrix<f64>,
    v: DMatrix<f64>,
) -> Result<DMatrix<f64>, SimError> {
    let numerator = &v + &u;
    let denominator = v - u;
    Ok(backend.solve(&denominator, &numerator)?)
}

/// `r_m` for m <= 9 from the even powers `A^2, A^4, ...` (at least (m - 1) / 2 of them).
fn pade_low<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    even: &[&DMatrix<f64>],
    m: usize,
) -> Result<DMatrix<f64>, SimError> {
    let n = a.nrows();
    let b = pade_coefficients(m);
    let mut u_poly = DMatrix::<f64>::identity(n, n) * b[1];
    let mut v = DMatrix::<f64>::identity(n, n) * b[0];
    for (j, p) in even.iter().take((m - 1) / 2).enumerate() {
        u_poly += *p * b[2 * j + 3];
        v += *p * b[2 * j + 2];
    }
    pade_solve(backend, a * u_poly, v)
}

/// `r_13` evaluated as in Higham 2005 (2.14) with six matrix products.
fn pade13<B: Backend>(
    backend: &B,
    a: &DMatrix<f64>,
    a2: &DMatrix<f64>,
    a4: &DMatrix<f64>,
    a6: &DMatrix<f64>,
) -> Result<DMatrix<f64>, SimError> {
    let b = pade_coefficients(13);
    let ident = DMatrix::<f64>::identity(a.nrows(), a.nrows());
    let inner_u = a6 * b[13] + a4 * b[11] + a2 * b[9];
    let u_poly = a6 * inner_u + a6 * b[7] + a4 * b[5] + a2 * b[3] + &ident * b[1];
    let inner_v = a6 * b[12] + a4 * b[10] + a2 * b[8];
    let v = a6 * inner_v + a6 * b[6] + a4 * b[4] + a2 * b[2] + &ident * b[0];
    pade_solve(backend, a * u_poly, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use obsblock_linalg::Nalgebra;

    fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
        (a - b).norm() / b.norm()
    }

    /// exp of a symmetric matrix from its eigendecomposition, an independent evaluation.
    fn expm_symmetric(a: &DMatrix<f64>) -> DMatrix<f64> {
        let eig = Nalgebra.symmetric_eigen(a, true).unwrap();
        let v = eig.vectors.unwrap();
        let d = DMatrix::from_diagonal(&eig.values.map(f64::exp));
        &v * d * v.transpose()
    }

    /// A deterministic symmetric test matrix with 1-norm exactly `norm`.
    fn symmetric_with_norm(n: usize, norm: f64) -> DMatrix<f64> {
        let mut rng = obsblock_graph::Rng::seed_from_u64(1);
        let r = DMatrix::from_fn(n, n, |_, _| rng.uniform(-0.5, 0.5));
        let a = &r + r.transpose();
        &a * (norm / norm1(&a))
    }

    #[test]
    fn diagonal_matrices_at_every_degree() {
        // Squaring s times multiplies an entry's relative rounding error by up to 2^s (the
        // normwise condition of exp grows like ||A||), so the entrywise bound is 2^s eps.
        for d in [
            [-1e-3, 1e-2, 0.0],
            [0.2, -0.1, 0.05],
            [0.9, -0.3, 0.1],
            [2.0, -1.5, 0.3],
            [5.0, -4.0, 1.0],
            [40.0, -30.0, 2.0],
            [-700.0, -1.0, 0.5],
        ] {
            let a = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&d));
            let (e, info) = expm_with_info(&Nalgebra, &a).unwrap();
            let tol = 8.0
                * f64::EPSILON
                * 2f64.powi(info.squarings as i32)
                * (1.0 + d.iter().map(|x| x.abs()).fold(0.0, f64::max));
            for i in 0..3 {
                let want = d[i].exp();
                assert!(
                    (e[(i, i)] - want).abs() <= tol * want,
                    "d = {d:?}, i = {i}: {} vs {want}",
                    e[(i, i)]
                );
            }
            assert!(e.iter().enumerate().all(|(k, x)| k % 4 == 0 || *x == 0.0));
        }
    }

    #[test]
    fn nilpotent_is_a_finite_series() {
        let (a, b, c) = (3.0, -7.0, 11.0);
        let n = DMatrix::from_row_slice(3, 3, &[0.0, a, b, 0.0, 0.0, c, 0.0, 0.0, 0.0]);
        let want = DMatrix::identity(3, 3) + &n + &n * &n * 0.5;
        assert!(rel_err(&expm(&Nalgebra, &n).unwrap(), &want) < 1e-14);
    }

    #[test]
    fn rotation_generator() {
        for t in [1e-4_f64, 0.1, 1.0, 3.0, 10.0, 100.0] {
            let a = DMatrix::from_row_slice(2, 2, &[0.0, -t, t, 0.0]);
            let want = DMatrix::from_row_slice(2, 2, &[t.cos(), -t.sin(), t.sin(), t.cos()]);
            // Squaring s times amplifies the rounding error of the scaled approximant ~ t.
            assert!(
                rel_err(&expm(&Nalgebra, &a).unwrap(), &want) < 1e-15 * (10.0 + t),
                "t = {t}"
            );
        }
    }

    #[test]
    fn non_normal_upper_triangular() {
        // exp([[a, b], [0, c]]) = [[e^a, b (e^a - e^c) / (a - c)], [0, e^c]]: normwise accurate
        // to rounding however large the coupling b.
        let (a, c) = (-1.0_f64, -3.0_f64);
        for b in [1.0, 1e4, 1e8] {
            let m = DMatrix::from_row_slice(2, 2, &[a, b, 0.0, c]);
            let want = DMatrix::from_row_slice(
                2,
                2,
                &[a.exp(), b * (a.exp() - c.exp()) / (a - c), 0.0, c.exp()],
            );
            let rel = rel_err(&expm(&Nalgebra, &m).unwrap(), &want);
            assert!(rel < 1e-13, "b = {b}: relative error {rel:e}");
        }
    }

    #[test]
    fn degree_boundaries() {
        // For a diagonal matrix ||A^k||^(1/k) = max |d_i|: the degree switches at theta_m.
        for (m, theta) in THETA {
            for factor in [0.999, 1.001] {
                let a = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[
                    theta * factor,
                    -0.5 * theta,
                    0.1 * theta,
                ]));
                let (e, info) = expm_with_info(&Nalgebra, &a).unwrap();
                let want_degree = if factor < 1.0 {
                    m
                } else {
                    THETA.iter().map(|t| t.0).find(|&d| d > m).unwrap_or(13)
                };
                assert_eq!(info.degree, want_degree, "theta_{m} x {factor}");
                assert_eq!(
                    info.squarings,
                    u32::from(m == 13 && factor > 1.0),
                    "theta_{m} x {factor}"
                );
                for i in 0..3 {
                    let rel = (e[(i, i)] / a[(i, i)].exp() - 1.0).abs();
                    // Evaluating q_m(A) = p_m(-A) sums terms of alternating sign, of total size
                    // about e^||A|| times the result: the rounding bound is eps e^theta.
                    assert!(
                        rel < 4.0 * f64::EPSILON * theta.exp(),
                        "theta_{m} x {factor}: entry {i} off by {rel:e}"
                    );
                }
                // The same norms on a full symmetric matrix, against its eigendecomposition.
                let b = symmetric_with_norm(8, theta * factor);
                let rel = rel_err(&expm(&Nalgebra, &b).unwrap(), &expm_symmetric(&b));
                assert!(
                    rel < 4.0 * f64::EPSILON * theta.exp().max(8.0),
                    "theta_{m} x {factor}: {rel:e}"
                );
            }
        }
    }

    #[test]
    fn large_symmetric_arguments() {
        for norm in [20.0, 300.0] {
            let a = symmetric_with_norm(10, norm);
            let rel = rel_err(&expm(&Nalgebra, &a).unwrap(), &expm_symmetric(&a));
            assert!(rel < 1e-14 * norm, "norm {norm}: {rel:e}");
        }
    }

    #[test]
    fn bad_input() {
        assert!(matches!(
            expm(&Nalgebra, &DMatrix::zeros(2, 3)),
            Err(SimError::DimensionMismatch { .. })
        ));
        let mut a = DMatrix::zeros(2, 2);
        a[(1, 0)] = f64::NAN;
        assert!(matches!(
            expm(&Nalgebra, &a),
            Err(SimError::NonFinite { .. })
        ));
        let big = DMatrix::from_element(1, 1, 1000.0);
        assert!(matches!(
            expm(&Nalgebra, &big),
            Err(SimError::ExponentialOverflow { .. })
        ));
    }
}
