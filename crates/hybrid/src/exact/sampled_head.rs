//! The sampled fast path's answers to observers (`sampled.rs`): the leading components of
//! `z` at uniform times of a certified chunk from cached rows, and a certificate that one
//! leading component has no zero on the chunk (so the component whose rate it is moves
//! monotonically), from the same bound as the guards' certificate.
//!
//! The certificate: for `g(s) = e_i . z(t_a + s)` on `[0, h]` the ends `g0 = z(t_a)_i` and
//! `g1 = z(t_a + h)_i` are the engine's, and `|g - L| <= G2 h^2 / 8` with `L` their linear
//! interpolant and `G2 = |e_i M^2 z(t_a)| + h |e_i M^3|_1 Z` (see `sampled.rs`); so where
//! `g0` and `g1` have the same sign and `min(|g0|, |g1|) - G2 h^2 / 8 - A > 0` (`A` the
//! guards' rounding allowance), `g` keeps its sign over the whole chunk.

use super::super::sampled_rows::{node_rows, NodeRows};
use super::{factor_margin, state_bound, Chunk, Fast, MatrixData, KEY_SPREAD};
use crate::chord::same_strict_sign;

/// The leading `n` components of `z` at the `points` interior times `s_k = h_key k /
/// (points + 1)` of a chunk: the rows `e_c expm(M s_k)` and `e_c M expm(M s_k)` (the
/// derivative, for the rest `tau_k - s_k` of the actual times), component by component.
#[derive(Debug, Clone)]
pub(super) struct HeadRows {
    points: usize,
    n: usize,
    s: Vec<f64>,
    /// `Some` where the series reached the target.
    rows: Option<Vec<(NodeRows, NodeRows)>>,
}

impl MatrixData {
    /// The head rows of length entry `p` for `points` interior times and `n` components.
    fn head(&mut self, p: usize, points: usize, n: usize) -> &HeadRows {
        let nz = self.m_dim();
        let fits = |h: &HeadRows| h.points == points && h.n == n;
        if !self.lengths[p].head.as_ref().is_some_and(fits) {
            let h_key = self.lengths[p].h_key;
            let s: Vec<f64> = (1..=points)
                .map(|k| h_key * k as f64 / (points + 1) as f64)
                .collect();
            let mt = &self.mt;
            let (mut a, mut d) = (vec![0.0; nz], vec![0.0; nz]);
            let rows = (0..n)
                .map(|c| {
                    a.fill(0.0);
                    a[c] = 1.0;
                    mt.mat_vec(&a, &mut d);
                    let value = node_rows(mt, self.rho1, h_key * KEY_SPREAD, &mut a, &s)?;
                    let rate = node_rows(mt, self.rho1, h_key * KEY_SPREAD, &mut d, &s)?;
                    Some((value, rate))
                })
                .collect();
            self.lengths[p].head = Some(HeadRows { points, n, s, rows });
        }
        self.lengths[p].head.as_ref().expect("just built")
    }
}

impl Fast {
    /// The leading components of `z` at the times `t0 + (t1 - t0) k / (points + 1)` (s),
    /// `k = 0..=points + 1`, of a certified chunk `[t0, t1]` into `out`
    /// (`out.len() / (points + 2)` components each, time by time): `z(t0)`, the propagated end `z(t1)`, and between
    /// them the cached rows, `(e_c expm(M s_k)) . z0 + (tau_k - s_k) (e_c M expm(M s_k)) . z0`
    /// (off by `|z''| (tau_k - s_k)^2 / 2`, `|tau_k - s_k| < 2^-28 h`). `false` (nothing
    /// written) where the rows cannot serve.
    pub fn head_uniform(
        &mut self,
        ch: &Chunk<'_>,
        (t0, t1): (f64, f64),
        points: usize,
        out: &mut [f64],
    ) -> bool {
        let nz = ch.z0.len();
        let n = out.len() / (points + 2);
        if n == 0 || n > nz || n * (points + 2) != out.len() {
            return false;
        }
        let k = self.entry(ch);
        let md = &mut self.matrices[k];
        let p = md.length(ch.h);
        let head = md.head(p, points, n);
        let Some(rows) = head.rows.as_ref() else {
            return false;
        };
        out[..n].copy_from_slice(&ch.z0[..n]);
        out[(points + 1) * n..].copy_from_slice(&ch.z1[..n]);
        self.proj.resize(2 * points, 0.0);
        let (vals, rates) = self.proj.split_at_mut(points);
        for (c, (value, rate)) in rows.iter().enumerate() {
            value.project(&[(c, 1.0)], ch.z0, vals);
            rate.project(&[], ch.z0, rates);
            for k in 1..=points {
                let tau = t0 + (t1 - t0) * (k as f64) / ((points + 1) as f64) - t0;
                let delta = tau - head.s[k - 1];
                out[k * n + c] = vals[k - 1] + delta * rates[k - 1];
            }
        }
        true
    }

    /// Whether component `i` of `z` (a leading one, `e_i . z`) is certified to keep its sign
    /// (no zero) over the whole chunk `ch` (the bound of the module's doc); `false` where it
    /// may have a zero, or the chunk is degenerate. Costs one sparse dot product once the
    /// row's certificate is cached (per matrix, shared with the guards').
    pub fn root_free(&mut self, ch: &Chunk<'_>, i: usize) -> bool {
        let h = ch.h;
        if h.is_nan() || h <= 0.0 || i >= ch.z0.len() {
            return false;
        }
        let (g0, g1) = (ch.z0[i], ch.z1[i]);
        if !same_strict_sign(g0, g1) {
            return false;
        }
        let k = self.entry(ch);
        let md = &mut self.matrices[k];
        let p = md.length(h);
        let growth = md.lengths[p].growth;
        let unit = [(i, 1.0)];
        let c = match md.certs.iter().position(|f| f.c.as_slice() == unit) {
            Some(c) => c,
            None => md.cert(&unit.to_vec()),
        };
        let f = &md.certs[c];
        let curvature = super::dot(&f.cm2, ch.z0);
        let z_big = state_bound(growth, ch.z0);
        factor_margin((g0, g1), curvature, (f.c_norm, f.cm3_norm), h, z_big) > 0.0
    }
}
