//! The rows of the sampled fast path (`sampled.rs`): `a expm(M s_i)` of a row `a` at given
//! times of a chunk, summed from the series `a M^k / k!` with a bound on what it leaves out,
//! and the 6-point Gauss–Legendre rule the quadratures use at those times.

use super::phase::SparseRow;
use super::propagator::Sparse;

/// Relative target of the truncations (the rule's error, the rows' series): 2^-60.
pub(super) const TARGET: f64 = f64::EPSILON / 256.0;
/// Largest degree of the rows' series `a M^k / k!`.
pub(super) const MAX_DEGREE: usize = 40;
/// Gauss–Legendre points per chunk.
pub(crate) const NODES: usize = 6;
/// The 6-point Gauss–Legendre nodes on `[-1, 1]` and their weights.
pub(super) const GL_X: [f64; NODES] = [
    -0.932_469_514_203_152,
    -0.661_209_386_466_264_5,
    -0.238_619_186_083_196_9,
    0.238_619_186_083_196_9,
    0.661_209_386_466_264_5,
    0.932_469_514_203_152,
];
pub(super) const GL_W: [f64; NODES] = [
    0.171_324_492_379_170_3,
    0.360_761_573_048_138_6,
    0.467_913_934_572_691,
    0.467_913_934_572_691,
    0.360_761_573_048_138_6,
    0.171_324_492_379_170_3,
];
/// `(6!)^4 / (13 (12!)^3)`: the constant of the 6-point rule's error.
pub(super) const GL_ERROR: f64 = 1.880_943_5e-16;

/// The rows `a expm(M s_i)` of one term row `a` at the nodes.
#[derive(Debug, Clone)]
pub(super) enum NodeRows {
    /// `a = 0`.
    Zero,
    /// `a M = 0` (a held input, the constant): `a expm(M s) = a`.
    Constant,
    /// Otherwise: the columns `idx` where some node's row is nonzero, and the rows' entries
    /// there, node by node (`NODES * idx.len()`).
    Moving { idx: Vec<usize>, val: Vec<f64> },
}

pub(super) fn dense_of(r: &SparseRow, n: usize, out: &mut Vec<f64>) {
    out.clear();
    out.resize(n, 0.0);
    for &(i, c) in r {
        out[i] = c;
    }
}

#[inline]
pub(super) fn dot(r: &[(usize, f64)], z: &[f64]) -> f64 {
    r.iter().map(|&(i, c)| c * z[i]).sum()
}

pub(super) fn norm1(v: &[f64]) -> f64 {
    v.iter().map(|a| a.abs()).sum()
}

/// The rows `a expm(M s_i)` of the dense row `a` (overwritten) at the times `s` (s, at most
/// `h_top`), from `M^T` and `|M|_1 = rho1` (1/s): `a expm(M s) = sum_k (a M^k / k!) s^k`, and
/// `|a M^k / k!|_1 s^k` falls like `(|M|_1 s)^k / k!`, so the tail after degree `K` is below
/// `n_K r / (1 - r)` (`n_K = |a M^K / K!|_1 h_top^K`, `r = |M|_1 h_top / (K + 1)`); summed to
/// a tail below `2^-60 |a|_1`. `None` where that takes more than [`MAX_DEGREE`] terms.
pub(super) fn node_rows(
    mt: &Sparse,
    rho1: f64,
    h_top: f64,
    a: &mut [f64],
    s: &[f64],
) -> Option<NodeRows> {
    let n = a.len();
    let a_norm = norm1(a);
    if a_norm == 0.0 {
        return Some(NodeRows::Zero);
    }
    let mut next = vec![0.0; n];
    mt.mat_vec(a, &mut next);
    if next.iter().all(|v| *v == 0.0) {
        return Some(NodeRows::Constant);
    }
    let m = s.len();
    let mut out = vec![0.0; m * n];
    let mut pow = vec![1.0; m];
    let mut done = false;
    for k in 0..=MAX_DEGREE {
        if k > 0 {
            mt.mat_vec(a, &mut next);
            let inv = 1.0 / k as f64;
            for (x, y) in a.iter_mut().zip(&next) {
                *x = y * inv;
            }
            for (p, si) in pow.iter_mut().zip(s) {
                *p *= si;
            }
        }
        for (i, p) in pow.iter().enumerate() {
            for (o, x) in out[i * n..(i + 1) * n].iter_mut().zip(a.iter()) {
                *o += x * p;
            }
        }
        let nk = norm1(a) * h_top.powi(k as i32);
        let ratio = rho1 * h_top / (k as f64 + 1.0);
        if nk == 0.0 || (k >= 2 && ratio < 1.0 && nk * ratio / (1.0 - ratio) <= TARGET * a_norm) {
            done = true;
            break;
        }
    }
    if !done {
        return None;
    }
    let idx: Vec<usize> = (0..n)
        .filter(|&j| (0..m).any(|i| out[i * n + j] != 0.0))
        .collect();
    let out = &out;
    let val = (0..m)
        .flat_map(|i| idx.iter().map(move |&j| out[i * n + j]))
        .collect();
    Some(NodeRows::Moving { idx, val })
}

impl NodeRows {
    /// `(a expm(M s_i)) . z0` for each time `s_i` of the rows into `out` (`a` the sparse row
    /// itself, for a constant one).
    pub(super) fn project(&self, a: &[(usize, f64)], z0: &[f64], out: &mut [f64]) {
        match self {
            NodeRows::Zero => out.fill(0.0),
            NodeRows::Constant => out.fill(dot(a, z0)),
            NodeRows::Moving { idx, val } if idx.len() == z0.len() => {
                for (o, v) in out.iter_mut().zip(val.chunks(idx.len())) {
                    *o = v.iter().zip(z0).map(|(x, z)| x * z).sum();
                }
            }
            NodeRows::Moving { idx, val } => {
                for (o, v) in out.iter_mut().zip(val.chunks(idx.len())) {
                    *o = v.iter().zip(idx).map(|(x, &j)| x * z0[j]).sum();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gauss_legendre_rule_is_exact_to_degree_11_and_its_error_constant_is_an_upper_bound() {
        for p in 0..=11 {
            let sum: f64 = GL_X.iter().zip(&GL_W).map(|(x, w)| w * x.powi(p)).sum();
            let exact = if p % 2 == 0 {
                2.0 / (p as f64 + 1.0)
            } else {
                0.0
            };
            assert!((sum - exact).abs() < 4e-16, "x^{p}: {sum} vs {exact}");
        }
        let sum: f64 = GL_X.iter().zip(&GL_W).map(|(x, w)| w * x.powi(12)).sum();
        assert!((sum - 2.0 / 13.0).abs() > 1e-6, "not exact at degree 12");
        // (6!)^4 / (13 (12!)^3), from the factorials.
        let fact = |n: u32| (1..=n).map(f64::from).product::<f64>();
        let c = fact(6).powi(4) / (13.0 * fact(12).powi(3));
        assert!(
            GL_ERROR >= c && GL_ERROR < c * (1.0 + 1e-6),
            "{GL_ERROR:e} vs {c:e}"
        );
        // On [0, h] the rule's error for s^12 is that constant times h^13 12!.
        let h = 0.5;
        let rule: f64 = GL_X
            .iter()
            .zip(&GL_W)
            .map(|(x, w)| 0.5 * h * w * (0.5 * h * (1.0 + x)).powi(12))
            .sum();
        let err = h.powi(13) / 13.0 - rule;
        assert!(
            (err / (c * h.powi(13) * fact(12)) - 1.0).abs() < 1e-9,
            "{err:e}"
        );
    }
}
