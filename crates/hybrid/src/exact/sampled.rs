//! The sampled fast path: a chunk of a recurring length (the sample period of a sampled
//! controller) in a kept phase, certified root-free by a bound that costs a few sparse dot
//! products per guard, with its quadratures from rows cached per (phase, length).
//!
//! For a guard factor `g(s) = c . z(t_a + s)` on `[0, h]` the engine knows both ends exactly
//! as the general path does: `g0 = c . z(t_a)` and `g1 = c . z(t_a + h)` (the propagated end).
//! The linear interpolant `L` of the ends is within `G2 s (h - s) / 2 <= G2 h^2 / 8` of `g`,
//! with `G2` any bound on `|g''| = |c M^2 z(t_a + s)|` over the chunk, and since
//! `c M^2 z(t_a + s) = c M^2 z(t_a) + int_0^s c M^3 z`,
//!
//! ```text
//! G2 = |c M^2 z(t_a)| + h |c M^3|_1 Z,   Z = exp(|M|_inf h) |z(t_a)|_inf >= max_s |z(t_a + s)|_inf
//! ```
//!
//! (`|expm(M s)|_inf <= exp(|M|_inf s)`). So where `g0` and `g1` have the same sign and
//! `min(|g0|, |g1|) - G2 h^2 / 8 - A > 0`, with the rounding allowance
//! `A = 2^-40 |c|_1 Z` (about twenty times the general path's for these sizes), the factor
//! has no root on the chunk: the general path's certified isolation would find none either,
//! and the loop's readings of the guard at both ends (the model's own guard, which decides
//! the boundary pieces there) must have that same sign too, beyond the guard's band. A
//! product of two factors is excluded where the product of the lower bounds exceeds the band.
//! Rows that read only held inputs (`c M = 0`, the thruster commands of a sampled loop) have
//! `G2 = 0`. Whenever one guard is not excluded, the chunk takes the general path, whose
//! behaviour is then exactly as without the fast path.
//!
//! The quadratures' integrand terms `(a . z)(b . z)` are integrated over the chunk by
//! Gauss–Legendre with [`NODES`] points on the exact trajectory, `z(t_a + s_i) =
//! expm(M s_i) z(t_a)`, through the rows `a expm(M s_i)` cached per (phase, length): one dot
//! product per distinct row and node. The integrand is entire, its `k`-th derivative at most
//! `|a|_1 |b|_1 (2 |M|_inf)^k Z^2`, so the rule's error is at most
//! `h (2 |M|_inf h)^12 (6!)^4 / (13 (12!)^3) |a|_1 |b|_1 Z^2`; the fast path is taken only where
//! this is below `2^-60 h |a|_1 |b|_1 Z^2` (`|M|_inf h` below about 0.32), the expansion's own
//! tail target. The rows are summed from `a M^k / k!` to a tail below the same target. Chunk
//! lengths that differ only in their low [`KEY_DROPPED_BITS`] mantissa bits share one set of
//! rows (the sample periods `t_{k+1} - t_k`), and the rest `d = h - h_key` adds
//! `d (a . z(t_a + h))(b . z(t_a + h))`, off by `|f'| d^2 / 2` with `d < 2^-28 h`.

use super::phase::{Phase, SlotRows, SparseRow, SparseTerm};
use super::propagator::{norm_inf, Sparse};

/// Largest `|M|_inf h` of a chunk on the fast path.
const MAX_NORM_LENGTH: f64 = 0.32;
/// Rounding allowance of the certificate, relative to `|c|_1 Z` (2^-40).
const ALLOWANCE: f64 = 9.094_947_017_729_282e-13;
/// Relative target of the truncations (the rule's error, the rows' series): 2^-60.
const TARGET: f64 = f64::EPSILON / 256.0;
/// Low mantissa bits of a chunk length dropped in the key of its rows.
const KEY_DROPPED_BITS: u32 = 24;
/// Every length sharing a key is below `h_key` times this (`1 + 2^-28` and a margin).
const KEY_SPREAD: f64 = 1.0 + 1e-8;
/// Largest degree of the rows' series `a M^k / k!`.
const MAX_DEGREE: usize = 40;
/// Largest number of lengths kept per phase (the oldest is dropped past it).
const MAX_LENGTHS: usize = 8;

/// Gauss–Legendre points per chunk.
pub(crate) const NODES: usize = 6;
/// The 6-point Gauss–Legendre nodes on `[-1, 1]` and their weights.
const GL_X: [f64; NODES] = [
    -0.932_469_514_203_152_1,
    -0.661_209_386_466_264_5,
    -0.238_619_186_083_196_9,
    0.238_619_186_083_196_9,
    0.661_209_386_466_264_5,
    0.932_469_514_203_152_1,
];
const GL_W: [f64; NODES] = [
    0.171_324_492_379_170_3,
    0.360_761_573_048_138_6,
    0.467_913_934_572_691_0,
    0.467_913_934_572_691_0,
    0.360_761_573_048_138_6,
    0.171_324_492_379_170_3,
];
/// `(6!)^4 / (13 (12!)^3)`: the constant of the 6-point rule's error.
const GL_ERROR: f64 = 1.880_548_2e-16;

/// What the fast path keeps of one guard factor in one phase (units: the guard factor's,
/// per second squared for `cm2`).
#[derive(Debug, Clone)]
struct FactorCert {
    c: SparseRow,
    c_norm: f64,
    cm2: SparseRow,
    cm3_norm: f64,
}

/// The quadrature rows of one (phase, length).
#[derive(Debug, Clone)]
struct QuadRows {
    /// `a expm(M s_i)` for each distinct term row `a` and node `i` (dense, `N` each), row
    /// by row.
    at_nodes: Vec<f64>,
    /// The quadrature weights times `h_key / 2` (s).
    weights: [f64; NODES],
}

/// One chunk length of a phase.
#[derive(Debug, Clone)]
struct Length {
    bits: u64,
    h_key: f64,
    /// `exp(|M|_inf h)` for the longest `h` sharing the key.
    growth: f64,
    /// The quadrature rows, built on first use; `Some(None)` where they cannot serve (the rule
    /// or the series would not reach the target).
    quad: Option<Option<QuadRows>>,
}

/// What the fast path keeps of one phase.
#[derive(Debug, Clone, Default)]
struct FastPhase {
    /// `M^T` (for row-times-matrix products) and `|M|_inf`, `|M|_1`.
    mt: Option<Sparse>,
    rho: f64,
    rho1: f64,
    /// Factor certificates by model guard index (built on first use).
    guards: Vec<Option<Vec<FactorCert>>>,
    /// The distinct rows of the quadrature terms, and each term as (component, row, row).
    rows: Vec<SparseRow>,
    terms: Vec<(usize, usize, usize)>,
    terms_ready: bool,
    lengths: Vec<Length>,
}

/// The fast path's caches (per phase index of the engine's phase cache) and scratch.
#[derive(Debug, Clone, Default)]
pub(crate) struct Fast {
    phases: Vec<FastPhase>,
    /// The phase list's length when last seen (a shorter list: the phase cache was cleared).
    seen: usize,
    /// Projections `(a expm(M s_i)) . z0`, row by row.
    proj: Vec<f64>,
    /// The end values of the distinct rows at `z1` (for the length correction).
    at_end: Vec<f64>,
}

fn sparse_of(v: &[f64]) -> SparseRow {
    v.iter()
        .enumerate()
        .filter(|(_, c)| **c != 0.0)
        .map(|(i, c)| (i, *c))
        .collect()
}

fn dense_of(r: &SparseRow, n: usize, out: &mut Vec<f64>) {
    out.clear();
    out.resize(n, 0.0);
    for &(i, c) in r {
        out[i] = c;
    }
}

#[inline]
fn dot(r: &SparseRow, z: &[f64]) -> f64 {
    r.iter().map(|&(i, c)| c * z[i]).sum()
}

fn norm1(v: &[f64]) -> f64 {
    v.iter().map(|a| a.abs()).sum()
}

impl FastPhase {
    fn matrix(&mut self, ph: &Phase, n: usize) -> &Sparse {
        if self.mt.is_none() {
            let mut t = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    t[j * n + i] = ph.m[i * n + j];
                }
            }
            self.rho = ph.rho;
            self.rho1 = norm_inf(&t, n);
            self.mt = Some(Sparse::from_dense(&t, n));
        }
        self.mt.as_ref().expect("just built")
    }

    /// The certificates of the factors `rows` of model guard `i`.
    fn guard(&mut self, ph: &Phase, i: usize, rows: &SlotRows, n: usize) -> &[FactorCert] {
        if self.guards.len() <= i {
            self.guards.resize(i + 1, None);
        }
        if self.guards[i].is_none() {
            let mt = self.matrix(ph, n).clone();
            let (mut a, mut b) = (Vec::new(), vec![0.0; n]);
            let certs = rows
                .factors
                .iter()
                .map(|c| {
                    dense_of(c, n, &mut a);
                    let c_norm = norm1(&a);
                    // c M = M^T c, twice, then |c M^3|_1.
                    mt.mat_vec(&a, &mut b);
                    mt.mat_vec(&b, &mut a);
                    let cm2 = sparse_of(&a);
                    mt.mat_vec(&a, &mut b);
                    FactorCert {
                        c: c.clone(),
                        c_norm,
                        cm2,
                        cm3_norm: norm1(&b),
                    }
                })
                .collect();
            self.guards[i] = Some(certs);
        }
        self.guards[i].as_deref().expect("just built")
    }

    fn terms(&mut self, terms: &[SparseTerm]) {
        if self.terms_ready {
            return;
        }
        let index = |r: &SparseRow, rows: &mut Vec<SparseRow>| match rows
            .iter()
            .position(|x| x == r)
        {
            Some(p) => p,
            None => {
                rows.push(r.clone());
                rows.len() - 1
            }
        };
        for t in terms {
            let a = index(&t.a, &mut self.rows);
            let b = index(&t.b, &mut self.rows);
            self.terms.push((t.component, a, b));
        }
        self.terms_ready = true;
    }

    /// The index in `lengths` of the entry of `h`, built on first use.
    fn length(&mut self, ph: &Phase, h: f64, n: usize) -> usize {
        let bits = h.to_bits() & !((1u64 << KEY_DROPPED_BITS) - 1);
        if let Some(p) = self.lengths.iter().position(|l| l.bits == bits) {
            return p;
        }
        let h_key = f64::from_bits(bits);
        self.matrix(ph, n);
        if self.lengths.len() >= MAX_LENGTHS {
            self.lengths.remove(0);
        }
        self.lengths.push(Length {
            bits,
            h_key,
            growth: (self.rho * h_key * KEY_SPREAD).exp(),
            quad: None,
        });
        self.lengths.len() - 1
    }

    /// The index in `lengths` of the entry of `h` if its quadrature rows serve (built on
    /// first use).
    fn quad(&mut self, ph: &Phase, h: f64, n: usize) -> Option<usize> {
        let p = self.length(ph, h, n);
        if self.lengths[p].quad.is_none() {
            let h_key = self.lengths[p].h_key;
            let rows = self.quad_rows(h_key, h_key * KEY_SPREAD, n);
            self.lengths[p].quad = Some(rows);
        }
        matches!(self.lengths[p].quad, Some(Some(_))).then_some(p)
    }

    /// `a expm(M s_i)` at the nodes `s_i` of `[0, h_key]` for every distinct row `a`.
    fn quad_rows(&self, h_key: f64, h_top: f64, n: usize) -> Option<QuadRows> {
        let mt = self.mt.as_ref()?;
        // The rule's error bound against the target (relative to h |a|_1 |b|_1 Z^2).
        if GL_ERROR * (2.0 * self.rho * h_top).powi(2 * NODES as i32) > TARGET {
            return None;
        }
        let s: Vec<f64> = GL_X.iter().map(|x| 0.5 * h_key * (1.0 + x)).collect();
        let mut weights = [0.0; NODES];
        for (w, gw) in weights.iter_mut().zip(&GL_W) {
            *w = 0.5 * h_key * gw;
        }
        let mut at_nodes = vec![0.0; self.rows.len() * NODES * n];
        let (mut alpha, mut next) = (Vec::new(), vec![0.0; n]);
        for (r, row) in self.rows.iter().enumerate() {
            dense_of(row, n, &mut alpha);
            let a_norm = norm1(&alpha);
            let out = &mut at_nodes[r * NODES * n..(r + 1) * NODES * n];
            // a expm(M s) = sum_k (a M^k / k!) s^k; |a M^k / k!|_1 s^k falls like
            // (|M|_1 s)^k / k!, so the tail after degree K is below n_K r / (1 - r).
            let mut pow = [1.0; NODES];
            let mut done = false;
            for k in 0..=MAX_DEGREE {
                if k > 0 {
                    mt.mat_vec(&alpha, &mut next);
                    let inv = 1.0 / k as f64;
                    for (a, b) in alpha.iter_mut().zip(&next) {
                        *a = b * inv;
                    }
                    for (p, si) in pow.iter_mut().zip(&s) {
                        *p *= si;
                    }
                }
                for (i, p) in pow.iter().enumerate() {
                    for (o, a) in out[i * n..(i + 1) * n].iter_mut().zip(&alpha) {
                        *o += a * p;
                    }
                }
                let nk = norm1(&alpha) * h_top.powi(k as i32);
                let ratio = self.rho1 * h_top / (k as f64 + 1.0);
                if nk == 0.0 || (k >= 2 && ratio < 1.0 && nk * ratio / (1.0 - ratio) <= TARGET * a_norm)
                {
                    done = true;
                    break;
                }
            }
            if !done {
                return None;
            }
        }
        Some(QuadRows { at_nodes, weights })
    }
}

/// The state of one chunk the fast path is asked about.
pub(crate) struct Chunk<'a> {
    /// Phase index in the engine's phase cache, and the phase.
    pub index: usize,
    pub phase: &'a Phase,
    /// Chunk length (s) and the augmented states at its ends.
    pub h: f64,
    pub z0: &'a [f64],
    pub z1: &'a [f64],
}

impl Fast {
    /// Forgets every phase if the engine's phase list was cleared (it is now shorter than
    /// when last seen).
    pub fn track(&mut self, phases: usize) {
        if phases < self.seen {
            self.phases.clear();
        }
        self.seen = phases;
    }

    /// Whether every active guard is certified root-free on the chunk, given the rows of
    /// each active slot (`(model guard index, rows)`) and the loop's readings at the ends
    /// (`g_start`, `g_end`, units of each guard).
    pub fn certify<'r>(
        &mut self,
        ch: &Chunk<'_>,
        slots: impl Iterator<Item = (usize, &'r SlotRows)>,
        g_start: &[f64],
        g_end: &[f64],
    ) -> bool {
        let n = ch.z0.len();
        if self.phases.len() <= ch.index {
            self.phases.resize_with(ch.index + 1, FastPhase::default);
        }
        let fp = &mut self.phases[ch.index];
        if ch.phase.rho * ch.h > MAX_NORM_LENGTH || !(ch.h > 0.0) {
            return false;
        }
        let p = fp.length(ch.phase, ch.h, n);
        let growth = fp.lengths[p].growth;
        let z_big = growth * ch.z0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let h = ch.h;
        for (j, (i, rows)) in slots.enumerate() {
            let certs = fp.guard(ch.phase, i, rows, n);
            let (mut lower, mut sign) = (1.0, 1.0);
            for f in certs {
                let (g0, g1) = (dot(&f.c, ch.z0), dot(&f.c, ch.z1));
                if g0 == 0.0 || (g0 < 0.0) != (g1 < 0.0) || g1 == 0.0 {
                    return false;
                }
                let g2 = dot(&f.cm2, ch.z0).abs() + h * f.cm3_norm * z_big;
                let lo = g0.abs().min(g1.abs()) - g2 * h * h / 8.0 - ALLOWANCE * f.c_norm * z_big;
                if !(lo > 0.0) {
                    return false;
                }
                lower *= lo;
                if g0 < 0.0 {
                    sign = -sign;
                }
            }
            let band = rows.band;
            let beyond = |g: f64| g.abs() > band && (g < 0.0) == (sign < 0.0);
            if !(lower > band && beyond(g_start[j]) && beyond(g_end[j])) {
                return false;
            }
        }
        true
    }

    /// Adds the integrals of the phase's quadrature terms over the chunk to `out` (one entry
    /// per quadrature component), or returns `false` (nothing added) where the rows cannot
    /// serve this chunk.
    pub fn integrate(&mut self, ch: &Chunk<'_>, terms: &[SparseTerm], out: &mut [f64]) -> bool {
        let n = ch.z0.len();
        if self.phases.len() <= ch.index {
            self.phases.resize_with(ch.index + 1, FastPhase::default);
        }
        let fp = &mut self.phases[ch.index];
        fp.terms(terms);
        let Some(p) = fp.quad(ch.phase, ch.h, n) else {
            return false;
        };
        let fp = &self.phases[ch.index];
        let len = &fp.lengths[p];
        let Some(Some(quad)) = len.quad.as_ref() else {
            return false;
        };
        let d = ch.h - len.h_key;
        let nr = fp.rows.len();
        self.proj.clear();
        self.proj.extend(
            quad.at_nodes
                .chunks(n)
                .map(|row| row.iter().zip(ch.z0).map(|(a, b)| a * b).sum::<f64>()),
        );
        self.at_end.clear();
        if d != 0.0 {
            self.at_end.extend(fp.rows.iter().map(|r| dot(r, ch.z1)));
        }
        debug_assert_eq!(self.proj.len(), nr * NODES);
        for &(comp, a, b) in &fp.terms {
            let (pa, pb) = (
                &self.proj[a * NODES..(a + 1) * NODES],
                &self.proj[b * NODES..(b + 1) * NODES],
            );
            let mut sum = 0.0;
            for ((w, x), y) in quad.weights.iter().zip(pa).zip(pb) {
                sum += w * x * y;
            }
            if d != 0.0 {
                sum += d * self.at_end[a] * self.at_end[b];
            }
            out[comp] += sum;
        }
        true
    }
}
