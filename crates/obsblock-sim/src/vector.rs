//! Long-vector kernels of the integrator and the low-rank gains: chunked over rayon's pool for
//! vectors of at least [`PARALLEL_LEN`] entries (the sparse products split their rows the same way), and reductions with independent partial sums
//! (a single running sum makes each addition wait for the previous one: at 10^5 entries that
//! cost as much as a sparse product).

use rayon::prelude::*;

/// Vectors at least this long are processed on rayon's pool, in chunks of [`CHUNK`] entries.
pub(crate) const PARALLEL_LEN: usize = 1 << 15;
/// Entries per parallel task.
pub(crate) const CHUNK: usize = 1 << 13;

/// `body(first, chunk)` over consecutive chunks of `dst`, in parallel for long vectors.
pub(crate) fn by_chunks(dst: &mut [f64], body: impl Fn(usize, &mut [f64]) + Sync) {
    if dst.len() >= PARALLEL_LEN {
        dst.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(b, chunk)| body(b * CHUNK, chunk));
    } else {
        body(0, dst);
    }
}

/// `sum_i a_i b_i` (`a` and `b` of equal length), serially: with four partial sums a dot of
/// 10^5 entries takes tens of microseconds, less than handing it to the pool.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    fn serial(a: &[f64], b: &[f64]) -> f64 {
        let mut s = [0.0; 4];
        let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
        let tail: f64 = ca
            .remainder()
            .iter()
            .zip(cb.remainder())
            .map(|(x, y)| x * y)
            .sum();
        for (x, y) in ca.zip(cb) {
            for l in 0..4 {
                s[l] += x[l] * y[l];
            }
        }
        (s[0] + s[1]) + (s[2] + s[3]) + tail
    }
    serial(a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_matches_the_plain_sum_at_every_length_class() {
        for n in [0, 1, 3, 4, 7, 1000, PARALLEL_LEN + 5] {
            let a: Vec<f64> = (0..n)
                .map(|i| ((i * 7919) % 101) as f64 / 101.0 - 0.5)
                .collect();
            let b: Vec<f64> = (0..n).map(|i| ((i * 104_729) % 97) as f64 / 97.0).collect();
            let plain: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            let scale: f64 = a.iter().zip(&b).map(|(x, y)| (x * y).abs()).sum();
            assert!(
                (dot(&a, &b) - plain).abs() <= 1e-13 * scale.max(1.0),
                "n = {n}"
            );
        }
    }
}
