//! Regression: a rank-deficient wide matrix whose tiny singular value came back from nalgebra's
//! own SVD with a wrong right singular vector (`||A v_2|| = 1e-3`, `sigma_2 = 4e-16`). Every
//! backend must return `A V = U Sigma` to rounding, so null spaces are exact.

#![allow(clippy::unwrap_used)]

use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, Nalgebra, RankTolerance};

const WIDE: [f64; 8] = [
    0.02021896743531781,
    -0.021269740141064798,
    -0.02736876794878829,
    0.02879111330062324,
    -0.026394468318993815,
    0.027766179657915724,
    -0.0006455374923794578,
    0.0006790858513497619,
];

fn check<B: Backend>(backend: B) {
    let a = DMatrix::from_column_slice(2, 4, &WIDE);
    for m in [a.clone(), a.transpose()] {
        let svd = backend.svd(&m).unwrap();
        let av = &m * &svd.v;
        for (i, &s) in svd.s.iter().enumerate() {
            let r = (av.column(i) - svd.u.column(i) * s).norm();
            assert!(r < 1e-15, "{}: ||A v_{i} - s_{i} u_{i}|| = {r:e}", B::NAME);
        }
        for i in svd.s.len()..m.ncols() {
            assert!(
                av.column(i).norm() < 1e-15,
                "{}: complement column {i} not null",
                B::NAME
            );
        }
        let null = backend
            .null_space(&m.map(|x| C64::new(x, 0.0)), RankTolerance::Relative(1e-10))
            .unwrap();
        let residual = (m.map(|x| C64::new(x, 0.0)) * &null.basis).norm();
        assert!(residual < 1e-15, "{}: ||A N|| = {residual:e}", B::NAME);
    }
}

#[test]
fn nalgebra_wide_rank_deficient() {
    check(Nalgebra);
}

#[cfg(feature = "faer")]
#[test]
fn faer_wide_rank_deficient() {
    check(obsblock_linalg::Faer);
}
