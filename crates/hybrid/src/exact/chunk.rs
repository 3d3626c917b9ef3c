//! The length of the exact engine's chunks: a segment `z' = M z` is chained in chunks of at
//! most [`chunk_length`], each `z(t_a + h) = expm(M h) z(t_a)`, and each carries its Taylor
//! expansion (`propagator::Taylor`), whose degree grows with how fast `M^k z` grows over the
//! chunk.
//!
//! `|M|_inf` bounds that growth but can overstate it by far: in the closed loops here the
//! body's acceleration row sums gains times positions in metres and velocities in m/s
//! (`|M|_inf` of 13.3 1/s on the paper trapezoid, whose eigenvalues are at most 1.5 1/s in
//! modulus), so `2 / |M|_inf` made chunks of 0.15 s where the expansion converges as fast over
//! 0.8 s. The growth is measured instead in a diagonally scaled norm,
//! `rho_D = |D^-1 M D|_inf = max_i (|M| d)_i / d_i` for a positive `d` from a few power
//! iterations on `|M|` (an approximate Perron vector; the optimal diagonal scaling of the
//! infinity norm has `rho_D` the spectral radius of `|M|`): 2.48 1/s on the trapezoid. Any
//! positive `d` gives a norm, so `|M^k v|` is at most `max(d) / min(d) rho_D^k |v|` whatever
//! the iterations converged to; the chunk's expansion keeps its own rigorous tail bound from
//! `|M|_inf` (`propagator::Taylor::build`), and the length only has to keep `|M|_inf h`
//! within reach of the largest degree, which [`CHUNK_DEGREE_NORM`] does.

use super::propagator::{norm_inf, Sparse};

/// Longest chunk (s).
pub(crate) const CHUNK_MAX: f64 = 1.0;
/// Largest `rho_D h` of a chunk (`rho_D` the scaled norm of `M`, 1/s): the expansion's
/// radius in units of `1 / rho_D`.
pub(crate) const CHUNK_NORM: f64 = 1.0;
/// Largest `|M|_inf h` of a chunk: the tail bound `n_K r / (1 - r)` of the expansion needs
/// `r = |M|_inf h / (K + 1) < 1`, so this keeps it below 0.6 at the largest degree (40).
pub(crate) const CHUNK_DEGREE_NORM: f64 = 24.0;
/// Power iterations on `|M|` for the scaling `d`.
const SCALING_ITERATIONS: usize = 20;
/// Smallest entry of `d` (its largest is about 1): components that nothing feeds (the
/// constant, a held input) keep a positive weight.
const SCALING_FLOOR: f64 = 1e-3;

/// `rho_D = max_i (|M| d)_i / d_i` (1/s), the infinity norm of `D^-1 M D` for the scaling
/// `d` from [`SCALING_ITERATIONS`] power iterations on `I + |M| / rho` (`d` floored at
/// [`SCALING_FLOOR`] of its largest entry); at most `|M|_inf` (`d = 1`).
pub(crate) fn scaled_norm(m: &Sparse, n: usize) -> f64 {
    let mut d = vec![1.0; n];
    let mut y = vec![0.0; n];
    let ratio = |y: &[f64], d: &[f64]| y.iter().zip(d).map(|(a, b)| a / b).fold(0.0, f64::max);
    for _ in 0..SCALING_ITERATIONS {
        // One step of the power iteration on I + |M| / rho (the same Perron vector as |M|,
        // and the only eigenvalue of largest modulus, so it converges where |M| alone would
        // oscillate, as on [[0, a], [b, 0]]).
        m.abs_mat_vec(&d, &mut y);
        let rho = ratio(&y, &d);
        if rho == 0.0 || !rho.is_finite() {
            break;
        }
        for (di, yi) in d.iter_mut().zip(&y) {
            *di += yi / rho;
        }
        let top = d.iter().fold(0.0, |a: f64, v| a.max(*v));
        for di in d.iter_mut() {
            *di = *di / top + SCALING_FLOOR;
        }
    }
    m.abs_mat_vec(&d, &mut y);
    let scaled = ratio(&y, &d);
    let ones = vec![1.0; n];
    m.abs_mat_vec(&ones, &mut y);
    let plain = y.iter().fold(0.0, |a: f64, v| a.max(*v));
    scaled.min(plain)
}

/// The longest chunk (s) of `z' = M z` for a matrix with `|M|_inf = rho` and scaled norm
/// `rho_d` ([`scaled_norm`]): `min(1 s, 1 / rho_D, 24 / |M|_inf)`.
pub(crate) fn longest_chunk(rho: f64, rho_d: f64) -> f64 {
    let mut h = CHUNK_MAX;
    if rho_d > 0.0 {
        h = h.min(CHUNK_NORM / rho_d);
    }
    if rho > 0.0 {
        h = h.min(CHUNK_DEGREE_NORM / rho);
    }
    h
}

/// The exact engine's longest chunk (s) for the row-major `n` x `n` matrix `m` of a mode:
/// `min(1 s, 1 / rho_D, 24 / |M|_inf)`, with `rho_D` the infinity norm of `M` in a diagonal
/// scaling from power iterations on `|M|` (1/s). A segment of that mode is chained in chunks
/// of this length from its start (the last one shorter), so that tests can place roots on
/// the chunk ends.
pub fn chunk_length(m: &[f64], n: usize) -> f64 {
    longest_chunk(norm_inf(m, n), scaled_norm(&Sparse::from_dense(m, n), n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scaled_norm_is_the_perron_root_of_a_positive_matrix_and_bounds_the_spectrum() {
        // |M| = [[0, 10], [0.1, 0]] (M itself has signs): |M|_inf = 10, the Perron root of |M|
        // is 1 (d = [10, 1] makes D^-1 |M| D = [[0, 1], [1, 0]]), and M's eigenvalues are
        // -+ i (modulus 1).
        let m = [0.0, 10.0, -0.1, 0.0];
        let rho_d = scaled_norm(&Sparse::from_dense(&m, 2), 2);
        assert!((rho_d - 1.0).abs() < 1e-2, "{rho_d}");
        assert!(
            rho_d >= 1.0 - 1e-12,
            "no norm is below the spectral radius: {rho_d}"
        );
        assert_eq!(chunk_length(&m, 2), CHUNK_MAX.min(CHUNK_NORM / rho_d));
        // A diagonal matrix: the scaling changes nothing.
        let m = [-3.0, 0.0, 0.0, 2.0];
        let rho_d = scaled_norm(&Sparse::from_dense(&m, 2), 2);
        assert!(rho_d <= 3.0 && rho_d > 3.0 - 1e-14, "{rho_d}");
        // The zero matrix: chunks of the longest length.
        assert_eq!(chunk_length(&[0.0; 4], 2), CHUNK_MAX);
        // |M|_inf h stays within reach of the largest degree.
        assert_eq!(longest_chunk(1000.0, 1.0), 0.024);
    }
}
