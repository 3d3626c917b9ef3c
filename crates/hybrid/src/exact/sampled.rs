//! The sampled fast path: a chunk of a recurring length (the sample period of a sampled
//! controller) in a kept phase, certified root-free by a bound that costs a few sparse dot
//! products per guard, with its quadratures from rows cached per (matrix, length): the phases
//! of a closed loop are many, their matrices few, and every row here depends on `M` alone.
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
//! expm(M s_i) z(t_a)`, through the rows `a expm(M s_i)` cached per (matrix, length, row): one
//! dot product per distinct row and node (none for a row with `a M = 0`). The integrand is entire, its `k`-th derivative at most
//! `|a|_1 |b|_1 (2 |M|_inf)^k Z^2`, so the rule's error is at most
//! `h (2 |M|_inf h)^12 (6!)^4 / (13 (12!)^3) |a|_1 |b|_1 Z^2`; the fast path is taken only where
//! this is below `2^-60 h |a|_1 |b|_1 Z^2` (`|M|_inf h` below about 0.32), the expansion's own
//! tail target. The rows are summed from `a M^k / k!` to a tail below the same target. Chunk
//! lengths that differ only in their low [`KEY_DROPPED_BITS`] mantissa bits share one set of
//! rows (the sample periods `t_{k+1} - t_k`), and the rest `d = h - h_key` adds
//! `d (a . z(t_a + h))(b . z(t_a + h))`, off by `|f'| d^2 / 2` with `d < 2^-28 h`.

use super::phase::{sparse, Phase, Products, SlotRows, SparseRow};
use super::propagator::{norm_inf, Sparse};
use super::sampled_plan::{GuardStack, QuadPlan};
use super::sampled_rows::{
    dense_of, dot, node_rows, norm1, NodeRows, GL_ERROR, GL_W, GL_X, NODES, TARGET,
};
use crate::chord::{chord_margin, ROUNDING_ALLOWANCE};

// The leading components at uniform times, and the observers' monotonicity certificate.
#[path = "sampled_head.rs"]
mod head;

/// `Z = exp(|M|_inf h) |z(t_a)|_inf`, a bound on `|z|_inf` over the chunk (`growth` is
/// `exp(|M|_inf h)` of the chunk's length entry; the units of `z`).
#[inline]
fn state_bound(growth: f64, z0: &[f64]) -> f64 {
    growth * z0.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

/// The certificate's lower bound on `|g|` over a chunk of length `h` (s) for a guard factor
/// `g = c . z` with ends `(g0, g1)`, `c M^2 z(t_a)` = `curvature` and norms `(|c|_1,
/// |c M^3|_1)` (the module's doc: `G2 = |c M^2 z(t_a)| + h |c M^3|_1 Z`, allowance
/// `2^-40 |c|_1 Z`), for ends of one strict sign (the caller's test). The units of `g`.
#[inline]
fn factor_margin(
    (g0, g1): (f64, f64),
    curvature: f64,
    (c_norm, cm3_norm): (f64, f64),
    h: f64,
    z_big: f64,
) -> f64 {
    let g2 = curvature.abs() + h * cm3_norm * z_big;
    chord_margin(g0, g1, g2, h, ROUNDING_ALLOWANCE * c_norm * z_big)
}

/// Largest `|M|_inf h` of a chunk on the fast path.
const MAX_NORM_LENGTH: f64 = 0.32;
/// Low mantissa bits of a chunk length dropped in the key of its rows.
const KEY_DROPPED_BITS: u32 = 24;
/// Every length sharing a key is below `h_key` times this (`1 + 2^-28` and a margin).
const KEY_SPREAD: f64 = 1.0 + 1e-8;
/// Largest number of lengths kept per matrix (the oldest is dropped past it).
const MAX_LENGTHS: usize = 8;
/// Largest number of matrices kept (all are forgotten past it).
const MAX_MATRICES: usize = 256;

/// What the fast path keeps of one guard factor in one phase (units: the guard factor's,
/// per second squared for `cm2`).
#[derive(Debug, Clone)]
struct FactorCert {
    c: SparseRow,
    c_norm: f64,
    cm2: SparseRow,
    cm3_norm: f64,
}

/// One chunk length of a matrix.
#[derive(Debug, Clone)]
struct Length {
    /// A number no other length of the run has (what a phase's [`FastPhase::plans`] refer to).
    id: u64,
    bits: u64,
    h_key: f64,
    /// `exp(|M|_inf h)` for the longest `h` sharing the key.
    growth: f64,
    /// Whether the quadrature rule's error bound meets the target at this length.
    rule_ok: bool,
    /// The rows `a expm(M s_i)` at the quadrature nodes of each row `a` met so far (`None`
    /// where the series did not reach the target).
    at_nodes: Vec<(SparseRow, Option<NodeRows>)>,
    /// The leading components at uniform times, built on first use.
    head: Option<head::HeadRows>,
}

/// What the fast path keeps of one matrix `M` (shared by the phases that have it: the phase
/// key also tells integrand branches apart, which leave `M` as it is).
#[derive(Debug, Clone)]
struct MatrixData {
    m: Vec<f64>,
    m_key: u64,
    /// `M^T` (for row-times-matrix products), `|M|_inf`, `|M|_1` (1/s).
    mt: Sparse,
    rho: f64,
    rho1: f64,
    lengths: Vec<Length>,
    /// The id of the last length added.
    next_id: u64,
    /// The certificates of the guard factors met so far.
    certs: Vec<FactorCert>,
}

/// What the fast path keeps of one phase.
#[derive(Debug, Clone, Default)]
struct FastPhase {
    /// Its matrix in [`Fast::matrices`].
    matrix: Option<usize>,
    /// Factor certificates by model guard index (built on first use).
    guards: Vec<Option<Vec<usize>>>,
    /// The certificate rows of the active slots met last, stacked (slot `j` is valid while
    /// it is of the same model guard).
    stack: GuardStack,
    /// The distinct rows of the quadrature terms, and each term as (component, row, row).
    rows: Vec<SparseRow>,
    terms: Vec<(usize, usize, usize)>,
    terms_ready: bool,
    /// The rows at the nodes of `rows` stacked per length met (by length id; the most
    /// recent [`MAX_LENGTHS`]; `None` where the rows cannot serve the length).
    plans: Vec<(u64, Option<QuadPlan>)>,
}

/// The fast path's caches (per phase index of the engine's phase cache, and per matrix) and
/// scratch.
#[derive(Debug, Clone, Default)]
pub(crate) struct Fast {
    phases: Vec<FastPhase>,
    matrices: Vec<MatrixData>,
    /// The phase list's length when last seen (a shorter list: the phase cache was cleared),
    /// and how many times it was seen cleared ([`Fast::epoch`]).
    seen: usize,
    epoch: u64,
    /// Projections `(a expm(M s_i)) . z0`, row by row.
    proj: Vec<f64>,
    /// The end values of the distinct rows at `z1` (for the length correction).
    at_end: Vec<f64>,
}

impl MatrixData {
    fn new(ph: &Phase, n: usize) -> Self {
        let mut t = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                t[j * n + i] = ph.m[i * n + j];
            }
        }
        Self {
            m: ph.m.clone(),
            m_key: ph.m_key,
            rho: ph.rho,
            rho1: norm_inf(&t, n),
            mt: Sparse::from_dense(&t, n),
            lengths: Vec::new(),
            next_id: 0,
            certs: Vec::new(),
        }
    }

    /// The index in `certs` of the factor `c`, built on first use.
    fn cert(&mut self, c: &SparseRow) -> usize {
        if let Some(i) = self.certs.iter().position(|f| &f.c == c) {
            return i;
        }
        let n = self.m_dim();
        let (mut a, mut b) = (Vec::new(), vec![0.0; n]);
        dense_of(c, n, &mut a);
        let c_norm = norm1(&a);
        // c M = M^T c, twice, then |c M^3|_1.
        self.mt.mat_vec(&a, &mut b);
        self.mt.mat_vec(&b, &mut a);
        let cm2 = sparse(&a);
        self.mt.mat_vec(&a, &mut b);
        self.certs.push(FactorCert {
            c: c.clone(),
            c_norm,
            cm2,
            cm3_norm: norm1(&b),
        });
        self.certs.len() - 1
    }

    /// The index in `lengths` of the entry of `h`, built on first use.
    fn length(&mut self, h: f64) -> usize {
        let bits = h.to_bits() & !((1u64 << KEY_DROPPED_BITS) - 1);
        match self.lengths.iter().position(|l| l.bits == bits) {
            Some(p) => p,
            None => self.add_length(bits),
        }
    }

    /// [`MatrixData::length`] of a length met for the first time (out of line, as
    /// [`Fast::entry`]'s).
    #[cold]
    #[inline(never)]
    fn add_length(&mut self, bits: u64) -> usize {
        let h_key = f64::from_bits(bits);
        if self.lengths.len() >= MAX_LENGTHS {
            self.lengths.remove(0);
        }
        let h_top = h_key * KEY_SPREAD;
        self.next_id += 1;
        self.lengths.push(Length {
            id: self.next_id,
            bits,
            h_key,
            growth: (self.rho * h_top).exp(),
            // The rule's error bound against the target (relative to h |a|_1 |b|_1 Z^2).
            rule_ok: GL_ERROR * (2.0 * self.rho * h_top).powi(2 * NODES as i32) <= TARGET,
            at_nodes: Vec::new(),
            head: None,
        });
        self.lengths.len() - 1
    }

    /// The index in `lengths[p].at_nodes` of row `a` (its rows at the quadrature nodes built
    /// on first use).
    fn node_rows_of(&mut self, p: usize, a: &SparseRow) -> usize {
        let n = self.m_dim();
        let l = &mut self.lengths[p];
        if let Some(i) = l.at_nodes.iter().position(|(r, _)| r == a) {
            return i;
        }
        let s: Vec<f64> = GL_X.iter().map(|x| 0.5 * l.h_key * (1.0 + x)).collect();
        let mut alpha = Vec::new();
        dense_of(a, n, &mut alpha);
        let rows = node_rows(&self.mt, self.rho1, l.h_key * KEY_SPREAD, &mut alpha, &s);
        l.at_nodes.push((a.clone(), rows));
        l.at_nodes.len() - 1
    }

    fn m_dim(&self) -> usize {
        (self.m.len() as f64).sqrt().round() as usize
    }
}

/// The indices in `md.certs` of the factors `rows` of model guard `i`, by guard index in
/// `guards` (built on first use, shared by the phases of the matrix).
fn guard_certs<'g>(
    guards: &'g mut Vec<Option<Vec<usize>>>,
    md: &mut MatrixData,
    i: usize,
    rows: &SlotRows,
) -> &'g [usize] {
    if guards.len() <= i {
        guards.resize(i + 1, None);
    }
    guards[i]
        .get_or_insert_with(|| rows.factors.iter().map(|c| md.cert(c)).collect())
        .as_slice()
}

impl FastPhase {
    fn terms(&mut self, terms: &Products) {
        if self.terms_ready {
            return;
        }
        let index =
            |r: &SparseRow, rows: &mut Vec<SparseRow>| match rows.iter().position(|x| x == r) {
                Some(p) => p,
                None => {
                    rows.push(r.clone());
                    rows.len() - 1
                }
            };
        for t in &terms.list {
            let a = index(&t.a, &mut self.rows);
            let b = index(&t.b, &mut self.rows);
            for &component in &t.components {
                self.terms.push((component, a, b));
            }
        }
        self.terms_ready = true;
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
            self.epoch += 1;
        }
        self.seen = phases;
    }

    /// How many times the engine's phase list was seen cleared ([`Fast::track`], called at
    /// every phase selection): a phase index of one epoch is one phase.
    pub fn epoch(&self) -> u64 {
        self.epoch
    }

    /// The phase entry of the chunk and the index of its matrix (found by hash and compared,
    /// or added), built on first use.
    fn entry(&mut self, ch: &Chunk<'_>) -> usize {
        if self.phases.len() <= ch.index {
            self.phases.resize_with(ch.index + 1, FastPhase::default);
        }
        match self.phases[ch.index].matrix {
            Some(k) => k,
            None => self.add_entry(ch),
        }
    }

    /// [`Fast::entry`] of a phase met for the first time (out of line: the look-up of a
    /// known phase runs at every chunk).
    #[cold]
    #[inline(never)]
    fn add_entry(&mut self, ch: &Chunk<'_>) -> usize {
        let ph = ch.phase;
        let k = match self
            .matrices
            .iter()
            .position(|d| d.m_key == ph.m_key && d.m == ph.m)
        {
            Some(k) => k,
            None => {
                if self.matrices.len() >= MAX_MATRICES {
                    self.matrices.clear();
                    // Every phase's indices into them go too.
                    for p in &mut self.phases {
                        *p = FastPhase::default();
                    }
                }
                self.matrices.push(MatrixData::new(ph, ch.z0.len()));
                self.matrices.len() - 1
            }
        };
        self.phases[ch.index].matrix = Some(k);
        k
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
        if ch.phase.rho * ch.h > MAX_NORM_LENGTH || ch.h.is_nan() || ch.h <= 0.0 {
            return false;
        }
        let k = self.entry(ch);
        let md = &mut self.matrices[k];
        let p = md.length(ch.h);
        let growth = md.lengths[p].growth;
        let fp = &mut self.phases[ch.index];
        let z_big = state_bound(growth, ch.z0);
        let h = ch.h;
        for (j, (i, rows)) in slots.enumerate() {
            let st = &mut fp.stack;
            if st.guards.get(j) != Some(&i) {
                st.truncate(j);
                for &c in guard_certs(&mut fp.guards, md, i, rows) {
                    let f = &md.certs[c];
                    st.push_factor(&f.c, &f.cm2, f.c_norm, f.cm3_norm);
                }
                st.end_slot(i);
            }
            let (mut lower, mut sign) = (1.0, 1.0);
            for f in st.slot(j) {
                let (g0, g1) = st.ends(f, ch.z0, ch.z1);
                if g0 == 0.0 || (g0 < 0.0) != (g1 < 0.0) || g1 == 0.0 {
                    return false;
                }
                let curvature = st.curvature(f, ch.z0);
                let lo = factor_margin((g0, g1), curvature, (f.c_norm, f.cm3_norm), h, z_big);
                if lo.is_nan() || lo <= 0.0 {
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
    pub fn integrate(&mut self, ch: &Chunk<'_>, terms: &Products, out: &mut [f64]) -> bool {
        let k = self.entry(ch);
        let md = &mut self.matrices[k];
        let p = md.length(ch.h);
        if !md.lengths[p].rule_ok {
            return false;
        }
        let fp = &mut self.phases[ch.index];
        fp.terms(terms);
        let id = md.lengths[p].id;
        let e = match fp.plans.iter().position(|(i, _)| *i == id) {
            Some(e) => e,
            None => {
                let slots: Vec<usize> = fp.rows.iter().map(|r| md.node_rows_of(p, r)).collect();
                let at = &md.lengths[p].at_nodes;
                let plan = QuadPlan::new(slots.iter().map(|&i| (&at[i].0, &at[i].1)));
                if fp.plans.len() >= MAX_LENGTHS {
                    fp.plans.remove(0);
                }
                fp.plans.push((id, plan));
                fp.plans.len() - 1
            }
        };
        let Some(plan) = &fp.plans[e].1 else {
            return false;
        };
        let len = &md.lengths[p];
        let d = ch.h - len.h_key;
        self.proj.clear();
        self.proj.resize(fp.rows.len() * NODES, 0.0);
        plan.project(ch.z0, &mut self.proj);
        self.at_end.clear();
        if d != 0.0 {
            self.at_end.extend(fp.rows.iter().map(|r| dot(r, ch.z1)));
        }
        let weights = GL_W.map(|w| 0.5 * len.h_key * w);
        for &(comp, a, b) in &fp.terms {
            let (pa, pb) = (
                &self.proj[a * NODES..(a + 1) * NODES],
                &self.proj[b * NODES..(b + 1) * NODES],
            );
            let mut sum = 0.0;
            for ((w, x), y) in weights.iter().zip(pa).zip(pb) {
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
