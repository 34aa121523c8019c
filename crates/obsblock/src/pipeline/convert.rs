//! Conversions from the layers' types to the report's plain data: 1-based node ids, `[re, im]`
//! complex numbers, matrices as rows, and the two engines' verifications in one form.

use nalgebra::DMatrix;
use obsblock_assign::{BlockingKind, BlockingSet, Verification};
use obsblock_linalg::C64;
use obsblock_sparse::Certificate;

use super::report::{Complex, CutsetReport, KeptReport, ModeMargin, Rows, VerificationReport};

/// A complex number.
pub(crate) fn complex(z: C64) -> Complex {
    Complex(z.re, z.im)
}

/// Complex numbers.
pub(crate) fn complex_vec<'a>(zs: impl IntoIterator<Item = &'a C64>) -> Vec<Complex> {
    zs.into_iter().map(|&z| complex(z)).collect()
}

/// An eigenvector as the report gives it: scaled by the unit number that makes its first entry
/// of largest modulus (within `1e-6` relative, so that rounding cannot pick another) real and
/// positive. An eigensolver's sign or phase is its own choice; this one is the same on both
/// engines.
pub(crate) fn eigenvector(zs: impl IntoIterator<Item = C64>) -> Vec<Complex> {
    let v: Vec<C64> = zs.into_iter().collect();
    let largest = v.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let phase = v
        .iter()
        .find(|z| z.norm() >= (1.0 - 1e-6) * largest && largest > 0.0)
        .map_or(C64::new(1.0, 0.0), |z| z.conj() / z.norm());
    // `+ 0.0` turns the -0.0 of a sign flip into 0.
    v.iter()
        .map(|&z| {
            let z = z * phase;
            complex(C64::new(z.re + 0.0, z.im + 0.0))
        })
        .collect()
}

/// 0-based nodes as 1-based ids.
pub(crate) fn nodes(ns: &[usize]) -> Vec<usize> {
    ns.iter().map(|k| k + 1).collect()
}

/// A matrix as rows.
pub(crate) fn rows(m: &DMatrix<f64>) -> Rows {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// Rows back into a matrix (for consumers of a report, such as the simulator).
pub fn matrix(rows: &Rows) -> DMatrix<f64> {
    let cols = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j])
}

/// The report form of the dense verification.
pub(crate) fn verification_report(v: &Verification) -> VerificationReport {
    let mut report = VerificationReport {
        passed: false,
        tolerance: v.tolerance,
        max_kept_residual: v.max_kept_residual,
        max_eigenvalue_error: v.max_eigenvalue_error,
        kept: v
            .kept
            .iter()
            .map(|k| KeptReport {
                lambda: complex(k.lambda),
                residual: k.residual,
                eigenvalue_error: k.eigenvalue_error,
            })
            .collect(),
        blocked_residual: v.blocked_residual,
        adversary_residual: v.adversary_residual,
        open_loop_adversary_margin: v.open_loop_adversary_margin,
        pbh_certificate: v.pbh_certificate,
        pbh_blocked: v.pbh_blocked,
        pbh_other_modes_min: v.pbh_other_modes.map(|(margin, z)| ModeMargin {
            margin,
            lambda: complex(z),
        }),
        blocked_multiplicity: v.blocked_multiplicity,
        stable: v.stability.map(|s| s.stable),
        stability: v.stability.map(|s| s.verdict().into()),
        max_mode_real_part: v.stability.map(|s| s.max_mode_real_part),
        gain_norm: v.gain_norm,
    };
    report.passed = report.failure().is_none();
    report
}

/// The report form of the sparse engine's `O(nnz)` certificate: the same residuals, judged by
/// the same tolerance; the dense-only extras are `null`.
pub(crate) fn certificate_report(c: &Certificate, n: usize, scale: f64) -> VerificationReport {
    let mut report = VerificationReport {
        passed: false,
        tolerance: obsblock_assign::certificate_tolerance(n, scale, c.gain_norm),
        max_kept_residual: c.max_kept_residual,
        max_eigenvalue_error: None,
        kept: c
            .kept
            .iter()
            .map(|&(z, residual)| KeptReport {
                lambda: complex(z),
                residual,
                eigenvalue_error: None,
            })
            .collect(),
        blocked_residual: c.blocked_residual,
        adversary_residual: c.adversary_residual,
        open_loop_adversary_margin: c.open_loop_adversary_margin,
        pbh_certificate: c.pbh_certificate,
        pbh_blocked: None,
        pbh_other_modes_min: None,
        blocked_multiplicity: None,
        stable: None,
        stability: None,
        max_mode_real_part: None,
        gain_norm: c.gain_norm,
    };
    report.passed = report.failure().is_none();
    report
}

/// `compromised` or `cutset`.
pub(crate) fn blocking_name(set: &BlockingSet) -> &'static str {
    match set.kind {
        BlockingKind::Compromised => "compromised",
        BlockingKind::Cutset { .. } => "cutset",
    }
}

/// The cutset and its sides, when blocking there.
pub(crate) fn cutset_report(set: &BlockingSet) -> Option<CutsetReport> {
    match &set.kind {
        BlockingKind::Compromised => None,
        BlockingKind::Cutset {
            cut,
            actuator_side,
            compromised_side,
            spectral_distance,
        } => Some(CutsetReport {
            cut: nodes(cut),
            v1: nodes(actuator_side),
            v2: nodes(compromised_side),
            distance_to_spectrum_of_l_v2: *spectral_distance,
        }),
    }
}

/// The report's `direction` and `gain_by_direction` of a null-space step.
pub(crate) fn direction_report(
    request: &super::options::Request,
    gains: Option<obsblock_assign::RuleGains>,
) -> (String, Option<super::report::DirectionGains>) {
    (
        request.direction.name().into(),
        gains.map(|g| super::report::DirectionGains {
            closest_to_v_p: g.closest_to_mode,
            least_gain: g.least_gain,
        }),
    )
}
