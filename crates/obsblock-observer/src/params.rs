//! Tuning knobs of pole placement, with defaults that suit network-sized problems.

/// Which eigenvector-selection method [`crate::place`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlaceMethod {
    /// Robust (KNV method 0) when `rank(B) > 1`, the direct eigenvector method for one input.
    #[default]
    Auto,
    /// Kautsky–Nichols–Van Dooren method 0: sweeps that rotate each eigenvector towards the
    /// orthogonal complement of the others, within its admissible subspace, to maximise
    /// `|det X|` of the unit-column eigenvector matrix (a proxy for its condition number).
    RobustKnv0,
    /// No optimisation: each eigenvector is a fixed pseudo-random element of its admissible
    /// subspace. For one input this is the unique answer (the eigenvectors are determined);
    /// for several inputs it is fast but not robust.
    Direct,
}

impl PlaceMethod {
    /// Name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::RobustKnv0 => "knv0",
            Self::Direct => "direct-eigenvector",
        }
    }
}

/// Parameters of [`crate::place`] and [`crate::place_partial`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaceParams {
    /// Method choice.
    pub method: PlaceMethod,
    /// Maximum number of KNV sweeps.
    pub max_iterations: usize,
    /// Sweeps stop when `log |det X|` changes by less than this between two sweeps (a relative
    /// change of `|det X|`; the last sweeps of KNV0 gain little, see the bench notes).
    pub convergence_tolerance: f64,
    /// Largest acceptable relative pole error; above it the result carries
    /// [`crate::PlaceWarning::PolesMissed`].
    pub accuracy: f64,
    /// A gain with spectral norm above `gain_ratio * max(norm(A), max |pole|)` carries
    /// [`crate::PlaceWarning::LargeGain`].
    pub gain_ratio: f64,
    /// PBH margin (`sigma_min([A - mu I, B]) / norm([A, B])`) below which a mode is uncontrollable.
    pub pbh_threshold: f64,
    /// Turn every warning into [`crate::PlaceError::Inaccurate`].
    pub strict: bool,
    /// Partial placement verifies the kept modes with a dense eigendecomposition of `A - B K` up to
    /// this many states; above it only the invariant-subspace residual is checked.
    pub full_check_limit: usize,
}

impl Default for PlaceParams {
    fn default() -> Self {
        Self {
            method: PlaceMethod::Auto,
            max_iterations: 50,
            convergence_tolerance: 1e-6,
            accuracy: 1e-6,
            gain_ratio: 1e3,
            pbh_threshold: crate::pbh::DEFAULT_PBH_THRESHOLD,
            strict: false,
            full_check_limit: 1000,
        }
    }
}
