//! Output feedback `u = -F1 y_O` on the sparse path (the paper's Algorithm 1):
//! `F1 = (Z - L1 V_h) (C_O V_h)^{-1}` needs only the rows of `V_h` at the sensors and at the
//! actuators' in-neighbourhoods, and `L1 V_h` (the actuator rows of `L` times `V_h`): `O(q d h)`
//! work for mean degree `d` once the `h` eigenpairs of `Lambda_D` are known. `Lambda_D` is given
//! (each value matched to the nearest computed mode) or chosen by the rule both engines share (`obsblock_assign::search_lambda_d` over
//! the `obsblock_assign::lambda_d_window` slowest modes). Every blocked mode of the design is in
//! `Lambda_D` (with its conjugate), its `vhat_i` in place of `v_i`, and gets its own certificate.

use nalgebra::{DMatrix, DVector};
use obsblock_assign::Modes;
use obsblock_linalg::{C64, Faer};

use crate::certificate::ClosedLoopOperator;
use crate::{SparseDesign, SparseError, SparseOutputFeedback};

/// Algorithm 1 for the design's blocked modes (one or several, all in `Lambda_D`).
pub(crate) fn design(
    design: &SparseDesign,
    lambda_d: Option<&[C64]>,
    singular_tolerance: f64,
) -> Result<SparseOutputFeedback, SparseError> {
    let plant = &design.plant;
    let modes = &design.modes;
    let sensors = plant.sensors();
    let h = sensors.len();
    let vhats: Vec<(usize, &DVector<C64>)> = design
        .blocked()
        .map(|(i, _, step)| (i, &step.vhat))
        .collect();
    let core = obsblock_assign::forced_members(modes, &vhats);
    if h < core.len() {
        return Err(SparseError::InvalidPlant {
            reason: format!(
                "output feedback needs at least {} sensor(s) for the blocked mode(s), one per blocked \
                 eigenvalue and conjugate; {h} given",
                core.len()
            ),
        });
    }
    let column = |i: usize| -> Vec<C64> {
        match obsblock_assign::blocked_column(modes, &vhats, i) {
            Some(v) => v.iter().copied().collect(),
            None => modes.right.column(i).iter().copied().collect(),
        }
    };
    // Rows of V_h at the sensors for a candidate set, conditioned as the dense engine does.
    let rcond = |set: &[usize]| -> Result<f64, SparseError> {
        let x = DMatrix::from_fn(h, set.len(), |r, c| column(set[c])[sensors[r]]);
        Ok(obsblock_assign::sensing_condition(&Faer, x)?)
    };
    let set: Vec<usize> = match lambda_d {
        Some(given) => {
            let mut set = Vec::new();
            for &z in given {
                let i = modes.nearest(z);
                if set.contains(&i) {
                    return Err(SparseError::InvalidPlant {
                        reason: format!(
                            "Lambda_D repeats the computed mode {}",
                            crate::error::fmt_c(modes.values[i])
                        ),
                    });
                }
                set.push(i);
            }
            if set.len() != h || core.iter().any(|c| !set.contains(c)) {
                return Err(SparseError::InvalidPlant {
                    reason: format!(
                        "Lambda_D must have {h} values (one per sensor) and contain every blocked eigenvalue \
                         (and its conjugate)"
                    ),
                });
            }
            set
        }
        None => {
            let top = vhats.iter().map(|&(i, _)| i).max().unwrap_or(0);
            let window = obsblock_assign::lambda_d_window(top, h);
            // The dense engine's tolerances, so both engines admit the same candidates.
            let defaults = obsblock_assign::OutputFeedbackParams::default();
            let tolerance = defaults.gap_tolerance * plant.scale();
            let units =
                obsblock_assign::candidate_units(modes, &core, window, tolerance, plant.scale());
            let search = obsblock_assign::search_lambda_d(
                &core,
                &units,
                h,
                defaults.exhaustive_limit,
                &mut |set: &[usize]| rcond(set),
            )?;
            match search.ranked.into_iter().next() {
                Some((set, _)) => set,
                None => {
                    return Err(SparseError::InvalidPlant {
                        reason: format!(
                            "the {} slowest modes hold no self-conjugate Lambda_D of {h} values (one per sensor) \
                             around lambda_p; give Lambda_D",
                            window.min(modes.len())
                        ),
                    });
                }
            }
        }
    };
    let rc = rcond(&set)?;
    if rc < singular_tolerance {
        return Err(SparseError::SingularSensing {
            reciprocal_condition: rc,
        });
    }
    let values: Vec<C64> = set.iter().map(|&i| modes.values[i]).collect();
    let cols: Vec<Vec<C64>> = set.iter().map(|&i| column(i)).collect();
    // rhs = Z - L1 V_h (q x h), X = C_O V_h (h x h); F1 = rhs X^{-1}.
    let l = plant.laplacian();
    let q = plant.actuators().len();
    let mut rhs = DMatrix::<C64>::zeros(q, h);
    for (j, &r) in plant.actuators().iter().enumerate() {
        let (nbrs, vals) = l.row(r);
        for c in 0..h {
            let lv: C64 = nbrs.iter().zip(vals).map(|(&k, &a)| cols[c][k] * a).sum();
            rhs[(j, c)] = values[c] * cols[c][r] - lv;
        }
    }
    let x = DMatrix::from_fn(h, h, |r, c| cols[c][sensors[r]]);
    let (f1, imaginary_residual) =
        obsblock_assign::real_gain(&obsblock_assign::solve_f1(&Faer, &x, &rhs)?);
    let f1c_real = f1.map(|v| C64::new(v, 0.0));
    let apply = |x: &[C64]| {
        let y = nalgebra::DVector::from_iterator(h, sensors.iter().map(|&s| x[s]));
        &f1c_real * y
    };
    let op = ClosedLoopOperator {
        plant,
        state_gain: &apply,
    };
    let kept: Vec<usize> = (0..set.len())
        .filter(|&c| !core.contains(&set[c]))
        .collect();
    let kept_values: Vec<C64> = kept.iter().map(|&c| values[c]).collect();
    let kept_vectors = DMatrix::from_fn(plant.node_count(), kept.len(), |r, c| cols[kept[c]][r]);
    let norm = f1.norm();
    let mut certificates = design.certify_blocked(&op, &kept_values, &kept_vectors, norm);
    let certificate = certificates.remove(0);
    Ok(SparseOutputFeedback {
        lambda_d: values,
        lambda_d_indices: set,
        f1,
        condition: 1.0 / rc,
        imaginary_residual,
        certificate,
        also_certificates: certificates,
    })
}
