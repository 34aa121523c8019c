//! Empirical growth exponents: the least-squares slope `k` of `log t` against `log n`, so that
//! `t ≈ c · n^k` over the sizes measured.

/// A fitted power law `t ≈ c · n^k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    /// The exponent `k`.
    pub exponent: f64,
    /// The prefactor `c` (same unit as the times).
    pub prefactor: f64,
    /// Coefficient of determination of the log-log fit (1 = exact power law).
    pub r_squared: f64,
    /// Number of (size, time) points used.
    pub points: usize,
}

/// Fits `t ≈ c · n^k` by least squares on `(ln n, ln t)`.
///
/// Returns `None` with fewer than two distinct sizes, or if any size or time is not finite and
/// positive (a log-log fit has no meaning there).
pub fn growth_exponent(points: &[(f64, f64)]) -> Option<PowerLaw> {
    if points
        .iter()
        .any(|&(n, t)| !(n.is_finite() && t.is_finite() && n > 0.0 && t > 0.0))
    {
        return None;
    }
    let logs: Vec<(f64, f64)> = points.iter().map(|&(n, t)| (n.ln(), t.ln())).collect();
    let count = logs.len() as f64;
    let mean_x = logs.iter().map(|p| p.0).sum::<f64>() / count;
    let mean_y = logs.iter().map(|p| p.1).sum::<f64>() / count;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    let syy: f64 = logs.iter().map(|p| (p.1 - mean_y).powi(2)).sum();
    // Distinct sizes: the spread of ln n must be resolvable against its magnitude.
    let scale = logs.iter().map(|p| p.0.abs()).fold(1.0, f64::max);
    if logs.len() < 2 || sxx <= (1e-12 * scale).powi(2) * count {
        return None;
    }
    let exponent = sxy / sxx;
    let intercept = mean_y - exponent * mean_x;
    let r_squared = if syy == 0.0 {
        1.0
    } else {
        (sxy * sxy / (sxx * syy)).clamp(0.0, 1.0)
    };
    Some(PowerLaw {
        exponent,
        prefactor: intercept.exp(),
        r_squared,
        points: logs.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_exact_cubic() {
        let pts: Vec<(f64, f64)> = [100.0, 500.0, 1000.0, 2000.0]
            .iter()
            .map(|&n: &f64| (n, 3e-9 * n.powi(3)))
            .collect();
        let fit = growth_exponent(&pts).unwrap();
        assert!((fit.exponent - 3.0).abs() < 1e-12, "{fit:?}");
        assert!((fit.prefactor / 3e-9 - 1.0).abs() < 1e-9, "{fit:?}");
        assert!((fit.r_squared - 1.0).abs() < 1e-12);
        assert_eq!(fit.points, 4);
    }

    #[test]
    fn noisy_quadratic_is_close_and_imperfect() {
        let noise = [1.05, 0.95, 1.02, 0.98, 1.01];
        let pts: Vec<(f64, f64)> = [10.0, 20.0, 40.0, 80.0, 160.0]
            .iter()
            .zip(noise)
            .map(|(&n, e): (&f64, f64)| (n, n * n * e))
            .collect();
        let fit = growth_exponent(&pts).unwrap();
        assert!((fit.exponent - 2.0).abs() < 0.05, "{fit:?}");
        assert!(fit.r_squared < 1.0 && fit.r_squared > 0.99);
    }

    #[test]
    fn constant_time_has_zero_exponent() {
        let fit = growth_exponent(&[(10.0, 5.0), (1000.0, 5.0)]).unwrap();
        assert!(fit.exponent.abs() < 1e-12);
    }

    #[test]
    fn degenerate_inputs_give_none() {
        assert!(growth_exponent(&[]).is_none());
        assert!(growth_exponent(&[(100.0, 1.0)]).is_none());
        assert!(growth_exponent(&[(100.0, 1.0), (100.0, 2.0)]).is_none());
        assert!(growth_exponent(&[(100.0, 0.0), (200.0, 1.0)]).is_none());
        assert!(growth_exponent(&[(100.0, f64::NAN), (200.0, 1.0)]).is_none());
    }
}
