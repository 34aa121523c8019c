//! Dense and CSR Laplacians: the paper's convention, zero row sums, agreement, blocks.

use nalgebra::DVector;

use super::{paper_network, random_network};
use crate::{CsrMatrix, Edge, Network};

#[test]
fn convention_row_k_holds_in_weights() {
    // Arc 1 -> 2 with weight 3: node 2's row has -3 in column 1 and 3 on the diagonal.
    let net = Network::from_edges(2, true, [Edge::new(0, 1, 3.0)]).unwrap();
    let l = net.laplacian();
    assert_eq!(l[(1, 0)], -3.0);
    assert_eq!(l[(1, 1)], 3.0);
    assert_eq!(l[(0, 0)], 0.0);
    assert_eq!(l[(0, 1)], 0.0);
}

#[test]
fn paper_laplacian_degrees() {
    let l = paper_network().laplacian();
    let degrees: Vec<f64> = (0..11).map(|k| l[(k, k)]).collect();
    assert_eq!(
        degrees,
        vec![1.0, 1.0, 3.0, 3.0, 2.0, 3.0, 4.0, 2.0, 3.0, 3.0, 1.0]
    );
    assert_eq!(l, l.transpose());
}

#[test]
fn csr_equals_dense_and_rows_sum_to_zero_over_many_seeds() {
    for seed in 0..60 {
        let n = 1 + (seed as usize % 23);
        let net = random_network(seed, n, 0.25, seed % 3 == 0);
        let dense = net.laplacian();
        let csr = net.laplacian_csr();
        assert_eq!(csr.to_dense(), dense);
        assert_eq!(csr.nnz(), n + net.arc_count());
        let scale = dense.abs().max().max(1.0);
        for k in 0..n {
            assert!(dense.row(k).sum().abs() <= 1e-14 * scale * n as f64);
            let (cols, _) = csr.row(k);
            assert!(cols.windows(2).all(|w| w[0] < w[1]));
        }
        let x = DVector::from_fn(n, |i, _| (i as f64 * 0.7).sin());
        let diff = (csr.mul_vec(&x) - &dense * &x).norm();
        assert!(diff <= 1e-13 * scale * n as f64, "seed {seed}: {diff}");
        assert_eq!(csr.transpose().to_dense(), dense.transpose());
        assert_eq!(csr.transpose().transpose(), csr);
    }
}

#[test]
fn symmetry_and_norms_agree_with_the_transpose_and_the_dense_matrix() {
    for seed in 0..60 {
        let n = 1 + (seed as usize % 23);
        let csr = random_network(seed, n, 0.25, seed % 2 == 0).laplacian_csr();
        let dense = csr.to_dense();
        assert_eq!(csr.is_symmetric(), csr.transpose() == csr, "seed {seed}");
        let column_sums = (0..n).map(|c| dense.column(c).abs().sum());
        let row_sums = (0..n).map(|r| dense.row(r).abs().sum());
        assert_eq!(csr.norm_one(), column_sums.fold(0.0, f64::max));
        assert_eq!(csr.norm_inf(), row_sums.fold(0.0, f64::max));
    }
    // Same pattern, one value off its mirror; and a mirror missing from the pattern.
    let skewed = CsrMatrix::from_parts(
        2,
        2,
        vec![0, 2, 4],
        vec![0, 1, 0, 1],
        vec![1.0, 2.0, 3.0, 1.0],
    );
    assert!(!skewed.unwrap().is_symmetric());
    let one_sided = CsrMatrix::from_parts(2, 2, vec![0, 2, 3], vec![0, 1, 1], vec![1.0, 2.0, 1.0]);
    assert!(!one_sided.unwrap().is_symmetric());
    // Every entry above the diagonal mirrored, one extra below.
    let extra_below = CsrMatrix::from_parts(
        3,
        3,
        vec![0, 1, 3, 6],
        vec![1, 0, 1, 0, 1, 2],
        vec![1.0, 1.0, 0.0, 4.0, 5.0, 0.0],
    );
    assert!(!extra_below.unwrap().is_symmetric());
    let undirected = random_network(3, 15, 0.3, false).laplacian_csr();
    assert!(undirected.is_symmetric());
}

#[test]
fn csr_get_and_from_parts() {
    let csr = paper_network().laplacian_csr();
    assert_eq!(csr.get(6, 6), 4.0);
    assert_eq!(csr.get(6, 5), -1.0);
    assert_eq!(csr.get(6, 0), 0.0);
    let rebuilt = CsrMatrix::from_parts(
        csr.nrows(),
        csr.ncols(),
        csr.row_offsets().to_vec(),
        csr.col_indices().to_vec(),
        csr.values().to_vec(),
    )
    .unwrap();
    assert_eq!(rebuilt, csr);
    assert!(CsrMatrix::from_parts(2, 2, vec![0, 2, 2], vec![1, 0], vec![1.0, 1.0]).is_err());
    assert!(CsrMatrix::from_parts(2, 2, vec![0, 1], vec![0], vec![1.0]).is_err());
    assert!(CsrMatrix::from_parts(1, 2, vec![0, 1], vec![2], vec![1.0]).is_err());
}

#[test]
fn induced_block_is_the_principal_submatrix() {
    for seed in 0..20 {
        let net = random_network(seed, 12, 0.3, seed % 2 == 1);
        let l = net.laplacian();
        let nodes = [7, 2, 9, 4];
        let block = net.induced_laplacian_block(&nodes);
        for (a, &r) in nodes.iter().enumerate() {
            for (b, &c) in nodes.iter().enumerate() {
                assert_eq!(block[(a, b)], l[(r, c)]);
            }
        }
    }
}
