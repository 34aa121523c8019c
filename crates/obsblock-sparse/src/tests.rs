//! Unit tests: each Krylov building block against a dense reference.

#![allow(clippy::unwrap_used)]

use nalgebra::DVector;
use obsblock_assign::Modes;
use obsblock_graph::Rng;
use obsblock_graph::generate::{erdos_renyi, watts_strogatz};
use obsblock_linalg::{Backend, C64, EigenVectors, Faer};

use crate::null_space::input_basis;
use crate::{EigenParams, LanczosParams, ModeWindow, SparseModes, SparsePlant, smallest_symmetric};

fn ws_plant(n: usize, seed: u64) -> SparsePlant {
    let net = watts_strogatz(&mut Rng::seed_from_u64(seed), n, 6, 0.1).unwrap();
    SparsePlant::from_network(&net, &[0, n / 2, n - 1], &[], &[n / 4]).unwrap()
}

#[test]
fn the_plant_gives_back_the_laplacian_it_was_built_from() {
    // Unweighted (the CSR is rebuilt from the kernel on demand), weighted and directed.
    let mut rng = Rng::seed_from_u64(5);
    let ws = watts_strogatz(&mut rng, 300, 6, 0.1).unwrap();
    let er = erdos_renyi(&mut rng, 300, 900, true, true).unwrap();
    let weighted = obsblock_graph::Network::from_edges(
        3,
        false,
        [
            obsblock_graph::Edge::new(0, 1, 2.0),
            obsblock_graph::Edge::new(1, 2, 0.5),
        ],
    )
    .unwrap();
    for net in [ws, er, weighted] {
        let want = net.laplacian_csr();
        let plant = SparsePlant::new(want.clone(), vec![0], vec![], vec![1]).unwrap();
        assert_eq!(plant.nnz(), want.nnz());
        assert_eq!(plant.laplacian(), &want);
        assert_eq!(plant.node_count(), want.nrows());
        assert_eq!(plant.is_symmetric(), !net.is_directed());
        let from_network = SparsePlant::from_network(&net, &[0], &[], &[1]).unwrap();
        assert_eq!(from_network.is_symmetric(), plant.is_symmetric());
        assert_eq!(from_network.scale(), plant.scale());
    }
    // A row without a stored diagonal (an isolated node): the uniform kernel would give it an
    // explicit zero, so the plant keeps the CSR it was given.
    let offsets = vec![0, 2, 4, 4];
    let cols = vec![0, 1, 0, 1];
    let values = vec![1.0, -1.0, -1.0, 1.0];
    let want = obsblock_graph::CsrMatrix::from_parts(3, 3, offsets, cols, values).unwrap();
    let plant = SparsePlant::new(want.clone(), vec![0], vec![], vec![1]).unwrap();
    assert_eq!(plant.laplacian(), &want);
    assert_eq!(
        plant.nnz(),
        5,
        "the kernel's entries, the implied diagonal of node 3 among them"
    );
}

#[test]
fn lanczos_plain_and_filtered_match_the_dense_spectrum() {
    let plant = ws_plant(600, 2);
    let dense = Faer
        .symmetric_eigen(&plant.laplacian().to_dense(), false)
        .unwrap()
        .values;
    for filter_min_nodes in [usize::MAX, 100] {
        let params = LanczosParams {
            filter_min_nodes,
            ..Default::default()
        };
        let modes = smallest_symmetric(&plant, 8, &params).unwrap();
        for (i, &x) in modes.values.iter().enumerate() {
            assert!(
                (x - dense[i]).abs() < 1e-11,
                "mode {i}: {x} vs {}",
                dense[i]
            );
            assert!(modes.residuals[i] < 1e-12);
        }
        let gram = modes.vectors.transpose() * &modes.vectors;
        assert!((gram - nalgebra::DMatrix::identity(8, 8)).norm() < 1e-12);
    }
}

#[test]
fn lanczos_window_modes_meet_their_looser_tolerance_only() {
    let plant = ws_plant(6000, 3);
    let params = LanczosParams {
        accurate: Some(2),
        ..Default::default()
    };
    let modes = smallest_symmetric(&plant, 5, &params).unwrap();
    // The two asked for, and any window mode that met the full tolerance anyway; not all five.
    assert!((2..5).contains(&modes.accurate), "{}", modes.accurate);
    for (i, &r) in modes.residuals.iter().enumerate() {
        let goal = if i < modes.accurate { 1e-12 } else { 1e-5 };
        assert!(r < goal, "mode {i}: residual {r:e}");
    }
    // Each Ritz value is within its residual bound of an eigenvalue, so the window still
    // brackets lambda_2 from above.
    assert!(modes.values[2] - modes.residuals[2] * plant.scale() > modes.values[1]);
    let all = smallest_symmetric(&plant, 5, &LanczosParams::default()).unwrap();
    assert_eq!(all.accurate, 5);
    assert!(all.matvecs > modes.matvecs);
    for i in 0..5 {
        let bound = (modes.residuals[i] + all.residuals[i]) * plant.scale();
        assert!((modes.values[i] - all.values[i]).abs() <= bound + 1e-12);
    }
}

#[test]
fn a_window_mode_too_loose_for_the_gap_check_is_recomputed_not_refused() {
    use crate::{EigenMethod, SparseDesign, SparseModeChoice, SparseParams};
    let plant = ws_plant(6000, 3);
    let scale = plant.scale();
    // The design's first pass for lambda_2 (index 1): modes 0 and 1 to full accuracy, mode 2
    // only to a loose window tolerance.
    let mut params = SparseParams {
        mode: SparseModeChoice::Index(1),
        ..Default::default()
    };
    params.eigen.lanczos.window_tolerance = 1e-2;
    let mut first = params.eigen;
    first.method = EigenMethod::Lanczos;
    first.lanczos.accurate = Some(2);
    let modes = SparseModes::compute(&plant, ModeWindow::Slowest(3), &first).unwrap();
    assert_eq!(
        modes.accurate, 2,
        "precondition: the window mode stayed loose"
    );
    let (gap, separation) = (modes.gap(1), modes.separation(1, scale));
    assert!(
        separation < gap,
        "precondition: the loose bound shrinks the separation"
    );
    // A gap tolerance between the two: the loose bound alone fails the check.
    params.gap_tolerance = 0.5 * (gap + separation) / scale;
    let design = SparseDesign::new(plant, &params).unwrap();
    assert_eq!(design.modes.accurate, design.modes.len());
    assert!(design.modes.separation(1, scale) >= params.gap_tolerance * scale);
    let e = (design.lambda.re - modes.values[1].re).abs();
    assert!(e <= (modes.residuals[1] + design.modes.residuals[1]) * scale + 1e-14);
}

#[test]
fn shift_invert_finds_left_and_right_vectors_of_a_directed_laplacian() {
    let net = erdos_renyi(&mut Rng::seed_from_u64(5), 150, 450, true, true).unwrap();
    let plant = SparsePlant::from_network(&net, &[0, 1], &[], &[2]).unwrap();
    let modes =
        SparseModes::compute(&plant, ModeWindow::Slowest(6), &EigenParams::default()).unwrap();
    let l = plant.laplacian().to_dense().map(|x| C64::new(x, 0.0));
    let dense = Faer
        .eigen(&plant.laplacian().to_dense(), EigenVectors::None)
        .unwrap();
    for i in 0..modes.len() {
        let z = modes.values[i];
        let v = modes.right_vector(i);
        let w = modes.left_vector(i);
        assert!((&l * &v - &v * z).norm() < 1e-11 * plant.scale());
        assert!((l.transpose() * &w - &w * z).norm() < 1e-11 * plant.scale());
        let d = dense
            .values
            .iter()
            .map(|y| (y - z).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-10, "{z} is not an eigenvalue ({d:e})");
    }
}

/// A directed Erdős–Rényi network of 2000 nodes, mean degree 6 with the generator's cycle, and
/// the eigensolver settings of Arnoldi by products.
fn directed_er_by_products() -> (SparsePlant, EigenParams) {
    let n = 2000;
    let net = erdos_renyi(&mut Rng::seed_from_u64(7), n, 6 * n, true, true).unwrap();
    let plant = SparsePlant::from_network(&net, &[0, 1], &[], &[2]).unwrap();
    let params = EigenParams {
        method: crate::EigenMethod::Arnoldi,
        ..Default::default()
    };
    (plant, params)
}

#[test]
fn arnoldi_by_products_finds_the_slowest_modes_of_a_directed_laplacian_in_order() {
    use crate::EigenMethod;
    // Mean degree 6 with the generator's cycle, as `obsblock generate --family er --directed
    // --connected`: the slowest nontrivial modes crowd near 1 (nodes of in-degree 1).
    let (plant, params) = directed_er_by_products();
    let k = 8;
    let modes = SparseModes::compute(&plant, ModeWindow::Slowest(k), &params).unwrap();
    assert_eq!(modes.method, EigenMethod::Arnoldi);
    // Only the consensus mode, at the left edge of Gershgorin's discs, is proven slowest.
    assert_eq!(modes.ordered, 1);
    assert!(modes.work > 0);
    let mut dense: Vec<C64> = Faer
        .eigen(&plant.laplacian().to_dense(), EigenVectors::None)
        .unwrap()
        .values
        .iter()
        .copied()
        .collect();
    dense.sort_by(|x, y| x.re.total_cmp(&y.re).then(y.im.total_cmp(&x.im)));
    let l = plant.laplacian().to_dense().map(|x| C64::new(x, 0.0));
    let scale = plant.scale();
    // The window may drop a pair split at its edge; what it keeps is the dense spectrum's head.
    assert!(
        modes.len() >= k - 1 && modes.len() <= k + 1,
        "{}",
        modes.len()
    );
    for (i, (&z, &exact)) in modes.values.iter().zip(&dense).enumerate() {
        assert!(
            (z - exact).norm() < 1e-9 * scale,
            "mode {i}: {z} vs {exact}"
        );
        let (v, w) = (modes.right_vector(i), modes.left_vector(i));
        assert!((&l * &v - &v * z).norm() < 1e-11 * scale);
        assert!((l.transpose() * &w - &w * z).norm() < 1e-11 * scale);
        assert!(modes.residuals[i].max(modes.left_residuals[i]) < 1e-11);
        if z.im != 0.0 {
            assert!(
                modes.conjugate_of(i).is_some(),
                "mode {i} lost its conjugate"
            );
        }
    }
    // A target value is shift-invert's job, not this method's.
    let nearest = ModeWindow::Nearest {
        target: C64::new(1.0, 0.0),
        count: 3,
    };
    let err = SparseModes::compute(&plant, nearest, &params).unwrap_err();
    assert!(err.to_string().contains("slowest modes only"), "{err}");
}

#[test]
fn arnoldi_by_products_takes_a_window_above_the_accurate_modes_to_its_own_tolerance() {
    let (plant, all) = directed_er_by_products();
    let mut window = all;
    window.lanczos.accurate = Some(2);
    let k = 5;
    let exact = SparseModes::compute(&plant, ModeWindow::Slowest(k), &all).unwrap();
    let modes = SparseModes::compute(&plant, ModeWindow::Slowest(k), &window).unwrap();
    assert!(modes.work < exact.work, "{} vs {}", modes.work, exact.work);
    assert!(modes.accurate >= 2 && modes.accurate <= modes.len());
    assert_eq!(modes.len(), exact.len());
    let tolerance = all.lanczos.window_tolerance;
    for i in 0..modes.len() {
        let r = modes.residuals[i].max(modes.left_residuals[i]);
        let bound = if i < modes.accurate {
            all.arnoldi.tolerance
        } else {
            tolerance
        };
        assert!(r <= bound, "mode {i}: residual {r:e} above {bound:e}");
        let e = (modes.values[i] - exact.values[i]).norm() / plant.scale();
        assert!(e < if i < 2 { 1e-11 } else { 1e-5 }, "mode {i}: {e:e}");
    }
}

#[test]
fn bordered_newton_refines_a_perturbed_eigenpair_to_rounding_level_by_lu_and_by_gmres() {
    use crate::bordered::BorderedSolver;
    let net = erdos_renyi(&mut Rng::seed_from_u64(5), 300, 900, true, true).unwrap();
    let plant = SparsePlant::from_network(&net, &[0, 1], &[], &[2]).unwrap();
    let exact =
        SparseModes::compute(&plant, ModeWindow::Slowest(8), &EigenParams::default()).unwrap();
    let complex = (1..exact.len()).find(|&i| !exact.is_real(i)).unwrap();
    let real = (1..exact.len()).find(|&i| exact.is_real(i)).unwrap();
    let mut rng = Rng::seed_from_u64(3);
    let jacobi = crate::GmresParams {
        preconditioner: crate::Preconditioner::Jacobi,
        ..crate::GmresParams::default()
    };
    let solvers = [None, Some(crate::GmresParams::default()), Some(jacobi)];
    for (p, gmres) in [complex, real]
        .into_iter()
        .flat_map(|p| solvers.map(|g| (p, g)))
    {
        // Spoil lambda_p and its vectors by 1e-7 (relative), keeping real modes real.
        let mut modes = exact.clone();
        let noise = |rng: &mut Rng, real: bool| {
            C64::new(
                rng.uniform(-1e-7, 1e-7),
                if real { 0.0 } else { rng.uniform(-1e-7, 1e-7) },
            )
        };
        let is_real = modes.is_real(p);
        let size = modes.values[p].norm();
        modes.values[p] += noise(&mut rng, is_real) * size;
        for i in 0..plant.node_count() {
            modes.right[(i, p)] += noise(&mut rng, is_real) * 0.1;
            modes.left[(i, p)] += noise(&mut rng, is_real) * 0.1;
        }
        modes.residuals[p] = 1.0;
        modes.left_residuals[p] = 1.0;
        let (v, w) = (modes.right_vector(p), modes.left_vector(p));
        let solver = BorderedSolver::new(&plant, modes.values[p], (&v, &w), gmres).unwrap();
        solver.refine_mode(&mut modes, p).unwrap();
        let e = (modes.values[p] - exact.values[p]).norm() / exact.values[p].norm();
        assert!(
            e < 1e-13,
            "mode {p} ({gmres:?}): refined lambda off by {e:e}"
        );
        assert!(
            modes.residuals[p] < 1e-14 && modes.left_residuals[p] < 1e-14,
            "mode {p} ({gmres:?}): residuals {:e}, {:e}",
            modes.residuals[p],
            modes.left_residuals[p]
        );
        assert_eq!(solver.iterations() > 0, gmres.is_some());
        assert_eq!(modes.values[p].im == 0.0, is_real);
        // The stored residuals are the true ones, and the conjugate follows.
        let l = plant.laplacian().to_dense().map(|x| C64::new(x, 0.0));
        let v = modes.right_vector(p);
        let r = (&l * &v - &v * modes.values[p]).norm() / plant.scale();
        assert!((r - modes.residuals[p]).abs() < 1e-15);
        if let Some(c) = modes.conjugate_of(p) {
            assert_eq!(modes.values[c], modes.values[p].conj());
            assert_eq!(modes.right_vector(c), v.map(|z| z.conj()));
        }
    }
}

#[test]
fn input_basis_is_orthonormal_and_annihilated_by_the_left_vector() {
    let plant = ws_plant(50, 1);
    let w = DVector::from_fn(50, |i, _| C64::new((i as f64).sin(), (i as f64).cos()));
    let u = input_basis(&plant, &w);
    assert_eq!(u.shape(), (3, 2));
    let c = DVector::from_iterator(3, plant.actuators().iter().map(|&r| w[r]));
    assert!((u.transpose() * c).norm() < 1e-14);
    assert!((u.adjoint() * &u - nalgebra::DMatrix::identity(2, 2)).norm() < 1e-14);
}

#[test]
fn lockstep_bordered_solves_match_one_at_a_time_and_solve_the_system() {
    use crate::deflated::{CgParams, Deflation};
    // Above the parallel chunk, where the right-hand sides run in lockstep lanes.
    let plant = ws_plant(crate::kernel::PAR_CHUNK + 3000, 4);
    let modes = smallest_symmetric(&plant, 4, &LanczosParams::default()).unwrap();
    let p = 1;
    let deflation = Deflation::new(&plant, &modes.values, modes.vectors.columns(0, 4), p).unwrap();
    let n = plant.node_count();
    let vp: Vec<f64> = modes.vectors.column(p).iter().copied().collect();
    let mut rng = Rng::seed_from_u64(9);
    // Seven right-hand sides (blocks of four and three), each orthogonal to v_p.
    let rhs: Vec<Vec<f64>> = (0..7)
        .map(|_| {
            let mut b: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let c: f64 = b.iter().zip(&vp).map(|(x, y)| x * y).sum();
            b.iter_mut().zip(&vp).for_each(|(x, y)| *x -= c * y);
            b
        })
        .collect();
    let together = deflation.solve_all(&rhs, &CgParams::default()).unwrap();
    let lambda = modes.values[p];
    let mut lx = vec![0.0; n];
    for (j, (b, s)) in rhs.iter().zip(&together).enumerate() {
        let alone = deflation
            .solve_all(std::slice::from_ref(b), &CgParams::default())
            .unwrap();
        let diff = alone[0]
            .x
            .iter()
            .zip(&s.x)
            .map(|(a, c)| (a - c).powi(2))
            .sum::<f64>()
            .sqrt();
        let xn = s.x.iter().map(|a| a * a).sum::<f64>().sqrt();
        assert!(
            diff <= 1e-11 * xn,
            "rhs {j}: lockstep and single solves differ by {diff:e}"
        );
        // (L - lambda I) x - b is along v_p, and v_p^T x = 0.
        plant.apply(&s.x, &mut lx);
        let mut r: Vec<f64> = lx
            .iter()
            .zip(&s.x)
            .zip(b)
            .map(|((a, x), c)| a - lambda * x - c)
            .collect();
        let mu: f64 = r.iter().zip(&vp).map(|(a, v)| a * v).sum();
        r.iter_mut().zip(&vp).for_each(|(a, v)| *a -= mu * v);
        let rn = r.iter().map(|a| a * a).sum::<f64>().sqrt();
        assert!(rn <= 1e-11 * plant.scale() * xn, "rhs {j}: residual {rn:e}");
        let orth: f64 = s.x.iter().zip(&vp).map(|(a, v)| a * v).sum();
        assert!(orth.abs() <= 1e-12 * xn);
        assert!(s.iterations > 10);
    }
}

#[test]
fn further_modes_are_blocked_with_one_gain_and_bad_lists_are_refused() {
    use crate::{SparseDesign, SparseError, SparseModeChoice, SparseParams};
    use obsblock_assign::DesignError;
    let params = |mode, also_block: Vec<usize>| SparseParams {
        mode,
        also_block,
        ..SparseParams::default()
    };
    let n = 3000;
    let design = SparseDesign::new(
        ws_plant(n, 4),
        &params(SparseModeChoice::Index(1), vec![2, 3]),
    )
    .unwrap();
    assert_eq!(design.also.len(), 2);
    let sf = design.state_feedback().unwrap();
    assert_eq!(sf.gain.rank(), 3);
    assert!(sf.coupling_condition.unwrap() >= 1.0);
    for c in std::iter::once(&sf.certificate).chain(&sf.also_certificates) {
        assert!(c.passes(1e-10), "{c:?}");
        // Only the consensus mode is computed accurately besides the blocked ones.
        assert_eq!(c.kept.len(), 1);
    }
    for (_, _, step) in design.blocked() {
        assert!(step.vhat[n / 4].norm() < 1e-12);
    }
    let nearest = SparseModeChoice::Nearest(C64::new(0.1, 0.0));
    let refused = |mode, also| SparseDesign::new(ws_plant(n, 4), &params(mode, also)).unwrap_err();
    assert!(matches!(
        refused(nearest, vec![2]),
        SparseError::Unsupported { .. }
    ));
    assert!(matches!(
        refused(SparseModeChoice::Index(1), vec![n]),
        SparseError::NoSuchMode { .. }
    ));
    let twice = refused(SparseModeChoice::Index(1), vec![1]);
    assert!(
        matches!(twice, SparseError::Design(DesignError::InvalidModes { .. })),
        "{twice}"
    );
}

#[test]
fn a_mode_without_a_left_vector_gets_it_from_one_transposed_solve() {
    use crate::bordered::BorderedSolver;
    let (plant, params) = directed_er_by_products();
    let window = ModeWindow::Slowest(6);
    let both = SparseModes::compute(&plant, window, &params).unwrap();
    let right = SparseModes::compute_sides(&plant, window, &params, false).unwrap();
    // The same run on L, without the one on L^T.
    assert_eq!(right.values, both.values);
    assert!(right.work < both.work, "{} vs {}", right.work, both.work);
    assert!((0..right.len()).all(|i| !right.has_left(i)));
    assert_eq!(right.worst_residual(1), right.residuals[1]);
    let complex = (1..right.len()).find(|&i| !right.is_real(i)).unwrap();
    let real = (1..right.len()).find(|&i| right.is_real(i)).unwrap();
    let solvers = [None, Some(crate::GmresParams::default())];
    for (p, gmres) in [complex, real]
        .into_iter()
        .flat_map(|p| solvers.map(|g| (p, g)))
    {
        let mut modes = right.clone();
        let v = modes.right_vector(p);
        let border = v.map(|z| z.conj());
        let solver = BorderedSolver::new(&plant, modes.values[p], (&v, &border), gmres).unwrap();
        solver.refine_mode(&mut modes, p).unwrap();
        assert!(modes.has_left(p));
        assert!(
            modes.worst_residual(p) < 1e-14,
            "mode {p} ({gmres:?}): residuals {:e}, {:e}",
            modes.residuals[p],
            modes.left_residuals[p]
        );
        // The left vector of the run on L^T, up to a unit factor.
        let (w, exact) = (modes.left_vector(p), both.left_vector(p));
        let along = exact.dotc(&w).norm();
        assert!((along - 1.0).abs() < 1e-10, "mode {p} ({gmres:?}): {along}");
        if let Some(c) = modes.conjugate_of(p) {
            assert_eq!(modes.left_vector(c), w.map(|z| z.conj()));
        }
    }
}

#[test]
fn a_directed_design_by_products_computes_left_vectors_of_its_blocked_modes_only() {
    use crate::{SolverPath, SparseDesign, SparseModeChoice, SparseParams};
    let n = 2000;
    let net = erdos_renyi(&mut Rng::seed_from_u64(7), n, 6 * n, true, true).unwrap();
    // Mode 2 is complex: three actuators.
    let plant = SparsePlant::from_network(&net, &[0, 1, 3], &[], &[2]).unwrap();
    let params = SparseParams {
        mode: SparseModeChoice::Index(1),
        path: SolverPath::Krylov,
        ..SparseParams::default()
    };
    let design = SparseDesign::new(plant, &params).unwrap();
    let modes = &design.modes;
    assert!(modes.has_left(1) && modes.worst_residual(1) <= params.eigen.arnoldi.tolerance);
    let blocked = |i: usize| i == 1 || modes.conjugate_of(1) == Some(i);
    assert!((0..modes.len()).all(|i| modes.has_left(i) == blocked(i)));
    let sf = design.state_feedback().unwrap();
    assert!(sf.certificate.passes(1e-9), "{:?}", sf.certificate);
}

#[test]
fn newton_steps_that_leave_their_mode_or_miss_the_tolerance_are_refused() {
    use crate::SparseError;
    use crate::design::refined_within;
    let (plant, params) = directed_er_by_products();
    let modes = SparseModes::compute(&plant, ModeWindow::Slowest(4), &params).unwrap();
    let (p, tolerance) = (1, params.arnoldi.tolerance);
    let (lambda, gap) = (modes.values[p], modes.gap(p));
    assert!(refined_within(&modes, p, (lambda, gap), tolerance).is_ok());
    let far = lambda + C64::new(0.3 * gap, 0.0);
    let err = refined_within(&modes, p, (far, gap), tolerance).unwrap_err();
    assert!(matches!(err, SparseError::RefinementFailed { .. }), "{err}");
    assert!(err.to_string().contains("a quarter of it"), "{err}");
    let strict = 0.1 * modes.worst_residual(p);
    let err = refined_within(&modes, p, (lambda, gap), strict).unwrap_err();
    assert!(err.to_string().contains("Newton steps"), "{err}");
}
