//! What the exact engine reads from the model per phase, and its reuse: the matrix `M` (with
//! its hash and `|M|_inf`), the active guards' rows and the quadratures' integrands as sums of
//! products of affine forms, kept per [`AffineModel::phase_key`] for the rest of the run. A
//! 100 Hz sampled loop starts a segment at every sample, but its phases are a handful (valves,
//! saturation branches, reference piece): each is read from the model once.

use std::collections::HashMap;
use std::sync::Arc;

use crate::affine::{AffineModel, GuardRows, QuadratureTerm};
use crate::events::{Active, Slot};

use super::chunk::{longest_chunk, scaled_norm};
use super::propagator::{matrix_hash, norm_inf, Sparse};

/// Largest number of phases kept (the cache is cleared past it).
const MAX_PHASES: usize = 1024;

/// The rows of one active slot in the current phase (sparse), and its noise band.
#[derive(Debug, Clone, Default)]
pub(crate) struct SlotRows {
    pub factors: Vec<SparseRow>,
    pub band: f64,
}

impl SlotRows {
    /// The model's rows `g` with `band`.
    pub fn new(g: &GuardRows, band: f64) -> Self {
        let k = g.factors.clamp(1, 2);
        Self {
            factors: g.rows[..k].iter().map(|r| sparse(r)).collect(),
            band,
        }
    }

    /// The single row `c` without band (a sliding phase's exit).
    pub fn single(c: &[f64]) -> Self {
        Self {
            factors: vec![sparse(c)],
            band: 0.0,
        }
    }
}

/// A row as its nonzero entries `(index, coefficient)`.
pub(crate) type SparseRow = Vec<(usize, f64)>;

/// One integrand term `(a . z)(b . z)` of quadrature `component` (from `q`), rows sparse.
#[cfg(test)]
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SparseTerm {
    pub component: usize,
    pub a: SparseRow,
    pub b: SparseRow,
}

/// The nonzero entries of `row`.
pub(crate) fn sparse(row: &[f64]) -> SparseRow {
    let mut out = SparseRow::new();
    sparse_into(row, &mut out);
    out
}

/// The nonzero entries of `row` into `out` (cleared first).
fn sparse_into(row: &[f64], out: &mut SparseRow) {
    out.clear();
    out.extend(
        row.iter()
            .enumerate()
            .filter(|(_, c)| **c != 0.0)
            .map(|(i, c)| (i, *c)),
    );
}

/// The distinct products `(a . z)(b . z)` of a phase's integrand terms, each with the
/// quadrature components it is added to (a product that two components integrate, the
/// manipulators' power with and without recuperation, is formed once).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Products {
    pub list: Vec<Product>,
}

/// One distinct product of [`Products`].
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Product {
    pub a: SparseRow,
    pub b: SparseRow,
    /// The quadrature components (from `q`) whose integrand has this term, once per term.
    pub components: Vec<usize>,
}

impl Products {
    /// The distinct products of `terms` (`(a, b)` and `(b, a)` are one), in the order of
    /// their first term.
    #[cfg(test)]
    pub fn new(terms: &[SparseTerm]) -> Self {
        let mut products = Self::default();
        for t in terms {
            products.add(t.component, &t.a, &t.b);
        }
        products
    }

    /// Adds the term `(a . z)(b . z)` of quadrature `component`: to the product it repeats
    /// (`(a, b)` or `(b, a)`), or as a new one.
    fn add(&mut self, component: usize, a: &[(usize, f64)], b: &[(usize, f64)]) {
        let same = |p: &Product| (p.a == a && p.b == b) || (p.a == b && p.b == a);
        match self.list.iter_mut().find(|p| same(p)) {
            Some(p) => p.components.push(component),
            None => self.list.push(Product {
                a: a.to_vec(),
                b: b.to_vec(),
                components: vec![component],
            }),
        }
    }
}

/// The quadrature terms of `mode` at `t` as distinct sparse products, or `None` (adaptive
/// quadrature).
fn read_terms<M: AffineModel>(
    model: &M,
    t: f64,
    mode: &M::Mode,
    scratch: &mut Vec<QuadratureTerm>,
) -> Option<Products> {
    model.quadrature_terms(t, mode, scratch).then(|| {
        // Each term's rows made sparse in two buffers, copied only into a new product.
        let mut products = Products::default();
        let (mut a, mut b) = (SparseRow::new(), SparseRow::new());
        for q in scratch.iter() {
            sparse_into(&q.factors[0], &mut a);
            sparse_into(&q.factors[1], &mut b);
            products.add(q.component, &a, &b);
        }
        products
    })
}

/// The matrix-side data of one phase.
#[derive(Debug, Clone, Default)]
pub(crate) struct Phase {
    /// `M` (row-major `N` x `N`), its hash and `|M|_inf`.
    pub m: Vec<f64>,
    /// `M`'s nonzero entries.
    pub sparse: Sparse,
    pub m_key: u64,
    pub rho: f64,
    /// The longest chunk of the phase (s, [`longest_chunk`]).
    pub h_max: f64,
    /// The quadratures' integrand terms as distinct products, or `None` (adaptive
    /// quadrature).
    pub terms: Option<Products>,
    /// Rows of model guard `i` (read on first use), by guard index.
    rows: Vec<Option<Arc<SlotRows>>>,
}

impl Phase {
    /// Reads `M` and the quadrature terms of `mode` at `t` from the model.
    pub fn read<M: AffineModel>(
        model: &M,
        t: f64,
        mode: &M::Mode,
        scratch: &mut Vec<QuadratureTerm>,
    ) -> Self {
        let n = model.augmented_dim();
        let mut m = vec![0.0; n * n];
        model.flow_matrix(t, mode, &mut m);
        Self {
            terms: read_terms(model, t, mode, scratch),
            ..Self::from_matrix(m, n)
        }
    }

    /// A phase of the matrix `m` (`n` x `n`) with no quadrature terms (a sliding phase).
    pub fn from_matrix(m: Vec<f64>, n: usize) -> Self {
        let sparse = Sparse::from_dense(&m, n);
        let rho = norm_inf(&m, n);
        Self {
            m_key: matrix_hash(&m),
            rho,
            h_max: longest_chunk(rho, scaled_norm(&sparse, n)),
            sparse,
            m,
            terms: None,
            rows: Vec::new(),
        }
    }

    /// A phase with this one's matrix (the same [`AffineModel::matrix_key`]) and the
    /// quadrature terms of `mode` at `t` read from the model; no rows (they move in from the
    /// holder, [`PhaseCache::select`]) and no exponentials yet.
    fn sibling<M: AffineModel>(
        &self,
        model: &M,
        t: f64,
        mode: &M::Mode,
        scratch: &mut Vec<QuadratureTerm>,
    ) -> Self {
        Self {
            m: self.m.clone(),
            sparse: self.sparse.clone(),
            m_key: self.m_key,
            rho: self.rho,
            h_max: self.h_max,
            terms: read_terms(model, t, mode, scratch),
            rows: Vec::new(),
        }
    }

    /// The rows of model guard `i`, read from the model on first use.
    pub fn guard_rows<M: AffineModel>(
        &mut self,
        model: &M,
        (i, t, mode): (usize, f64, &M::Mode),
        g: &mut GuardRows,
    ) -> Arc<SlotRows> {
        if self.rows.len() <= i {
            self.rows.resize(i + 1, None);
        }
        self.rows[i]
            .get_or_insert_with(|| {
                model.guard_rows(i, t, mode, g);
                Arc::new(SlotRows::new(g, model.guard_band(i)))
            })
            .clone()
    }
}

/// The phases of a run: `list[0]` holds a phase that is not kept (no key, or sliding), the
/// others are found by [`AffineModel::phase_key`]. Phases of one
/// [`AffineModel::matrix_key`] (the same `M` and guard rows, other integrands) share the
/// matrix side: a new one copies `M` and its norms from a sibling instead of reading them, and
/// the guard rows read so far move to whichever of them is selected (`holder`), so each is
/// read once per matrix. The exponentials are not kept here: `ExpmCache` (propagator.rs)
/// shares them per matrix, so a chunk length met once by each of two siblings gets a cached
/// exponential where each sibling alone would have evaluated it on the chunk's expansion, the
/// more accurate of the two (sharing moved the paper trapezoid's switchings from 2.5e-12 s to
/// 8.2e-12 s from the double-double replay: rounding, within the 1e-11 s bound).
#[derive(Debug, Clone)]
pub(crate) struct PhaseCache {
    pub list: Vec<Phase>,
    index: KeyMap,
    /// Per matrix key: the index in `list` of the phase holding the shared rows.
    holder: KeyMap,
    /// The keys (phase, matrix) of the latest keyed selection and its index in `list`: a
    /// segment start in the phase of the one before (a sample that changed only held values)
    /// then costs two key compares instead of two hash-map look-ups (the holder of its matrix
    /// key is already that phase).
    last: Option<(u128, Option<u128>, usize)>,
    /// Counts the clearings of `list` past [`MAX_PHASES`]: an index into `list` names the
    /// same phase as long as this is unchanged.
    generation: u64,
    /// Whose rows the engine's slot rows were last built from ([`PhaseCache::note_rows`]),
    /// with the generation, and for which active slots.
    rows_of: Option<(RowsOwner, u64)>,
    rows_slots: Vec<Slot>,
}

/// Where the guard rows of a kept phase come from: its matrix key (shared by the phases of
/// that key, [`AffineModel::matrix_key`]), or the phase itself if it has none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RowsOwner {
    Matrix(u128),
    Phase(usize),
}

/// A hasher for the engine's `u128` keys (a splitmix64 finaliser of the two halves): the keys
/// are the model's own, not adversarial, and the default SipHash cost more than the rest of a
/// phase look-up.
#[derive(Debug, Clone, Copy, Default)]
struct KeyHasher(u64);

impl std::hash::Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn write_u128(&mut self, v: u128) {
        let (hi, lo) = ((v >> 64) as u64, v as u64);
        self.0 ^= lo ^ hi.rotate_left(29).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

type KeyMap = HashMap<u128, usize, std::hash::BuildHasherDefault<KeyHasher>>;

impl Default for PhaseCache {
    fn default() -> Self {
        Self {
            list: vec![Phase::default()],
            index: KeyMap::default(),
            holder: KeyMap::default(),
            last: None,
            generation: 0,
            rows_of: None,
            rows_slots: Vec::new(),
        }
    }
}

impl PhaseCache {
    /// The index in `list` of the phase of `mode` at `t`: kept under its key, read from the
    /// model if it is not kept yet (or into `list[0]` if it has no key).
    pub fn select<M: AffineModel>(
        &mut self,
        model: &M,
        t: f64,
        mode: &M::Mode,
        scratch: &mut Vec<QuadratureTerm>,
    ) -> usize {
        let Some((key, matrix)) = model.phase_keys(t, mode) else {
            self.list[0] = Phase::read(model, t, mode, scratch);
            return 0;
        };
        if let Some((k, mk, i)) = self.last {
            if k == key && mk == matrix {
                return i;
            }
        }
        if let Some(&i) = self.index.get(&key) {
            if let Some(mk) = matrix {
                self.take_shared(mk, i);
            }
            self.last = Some((key, matrix, i));
            return i;
        }
        if self.list.len() > MAX_PHASES {
            self.list.truncate(1);
            self.index.clear();
            self.holder.clear();
            self.generation += 1;
        }
        let sibling = matrix.and_then(|mk| self.holder.get(&mk).copied());
        let phase = match sibling {
            Some(h) => self.list[h].sibling(model, t, mode, scratch),
            None => Phase::read(model, t, mode, scratch),
        };
        self.list.push(phase);
        let i = self.list.len() - 1;
        self.index.insert(key, i);
        if let Some(mk) = matrix {
            self.take_shared(mk, i);
        }
        self.last = Some((key, matrix, i));
        i
    }

    /// Where the rows of kept phase `i` (the latest selected) come from.
    fn owner(&self, i: usize) -> RowsOwner {
        match self.last {
            Some((_, Some(mk), j)) if j == i => RowsOwner::Matrix(mk),
            _ => RowsOwner::Phase(i),
        }
    }

    /// Whether the slot rows last built ([`PhaseCache::note_rows`]) are those of the kept
    /// phase `i` (the latest selected) for the slots of `active`, in order: the rows of a kept
    /// phase never change (read once, then only moved between the phases of its matrix key,
    /// which share them), so they can stay.
    pub fn rows_built_for(&self, i: usize, active: &[Active]) -> bool {
        self.rows_of == Some((self.owner(i), self.generation))
            && self.rows_slots.len() == active.len()
            && self
                .rows_slots
                .iter()
                .zip(active)
                .all(|(s, a)| *s == a.slot)
    }

    /// The engine built its slot rows for the slots of `active` in the kept phase `kept` (the
    /// latest selected; `None`: a phase that is not kept, whose rows are built at every start).
    pub fn note_rows(&mut self, kept: Option<usize>, active: &[Active]) {
        self.rows_of = kept.map(|i| (self.owner(i), self.generation));
        self.rows_slots.clear();
        self.rows_slots.extend(active.iter().map(|a| a.slot));
    }

    /// Phase `i` becomes the holder of matrix key `mk`'s rows (moved from the previous
    /// holder).
    fn take_shared(&mut self, mk: u128, i: usize) {
        match self.holder.insert(mk, i) {
            Some(h) if h != i => {
                let rows = std::mem::take(&mut self.list[h].rows);
                self.list[i].rows = rows;
            }
            _ => {}
        }
    }
}

#[cfg(test)]
#[path = "phase_tests.rs"]
mod tests;
