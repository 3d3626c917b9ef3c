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
/// read once per matrix. The exponentials stay with each phase: shared, a chunk length met
/// once by each of two siblings gets a cached exponential where each sibling evaluated it on
/// the chunk's expansion, which is the more accurate of the two (the paper trapezoid's
/// switchings moved from 2.5e-12 s to 8.2e-12 s from the double-double replay).
#[derive(Debug, Clone)]
pub(crate) struct PhaseCache {
    pub list: Vec<Phase>,
    index: KeyMap,
    /// Per matrix key: the index in `list` of the phase holding the shared rows.
    holder: KeyMap,
    /// The keys (phase, matrix) of the latest keyed selection and its index in `list`: a
    /// sampled loop selects the same phase at most of its samples, which then costs two key
    /// compares instead of two hash-map look-ups (the holder of its matrix key is already it).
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
        let Some(key) = model.phase_key(t, mode) else {
            self.list[0] = Phase::read(model, t, mode, scratch);
            return 0;
        };
        let matrix = model.matrix_key(t, mode);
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
mod tests {
    use std::cell::Cell;

    use super::*;
    use crate::model::{Direction, GuardKind, HybridModel, Jump, JumpAction};

    /// `x' = k` on `z = [x, 1]`, where the mode's matrix number `k` is its matrix key (or
    /// keyless); its one guard is `x + k`. Counts the model's reads.
    #[derive(Default)]
    struct Counted {
        matrices: Cell<usize>,
        rows: Cell<usize>,
    }

    /// A phase number (its key) and a matrix number (its matrix key, if `keyed`).
    #[derive(Debug, Clone, Copy)]
    struct Mode {
        phase: u8,
        matrix: u8,
        keyed: bool,
    }

    impl HybridModel for Counted {
        type Mode = Mode;
        fn dim(&self) -> usize {
            1
        }
        fn flow(&self, _t: f64, _x: &[f64], mode: &Mode, dx: &mut [f64]) {
            dx[0] = f64::from(mode.matrix);
        }
        fn guard_count(&self) -> usize {
            2
        }
        fn jump(&mut self, _c: Jump, _t: f64, _x: &mut [f64], _m: &mut Mode) -> JumpAction {
            JumpAction::Continue
        }
    }

    impl AffineModel for Counted {
        fn augmented_dim(&self) -> usize {
            2
        }
        fn lift(&self, _t: f64, x: &[f64], _mode: &Mode, z: &mut [f64]) {
            z.copy_from_slice(&[x[0], 1.0]);
        }
        fn flow_matrix(&self, _t: f64, mode: &Mode, m: &mut [f64]) {
            self.matrices.set(self.matrices.get() + 1);
            m.copy_from_slice(&[0.0, f64::from(mode.matrix), 0.0, 0.0]);
        }
        fn guard_rows(&self, i: usize, _t: f64, mode: &Mode, out: &mut GuardRows) {
            self.rows.set(self.rows.get() + 1);
            out.factors = 1;
            out.rows[0].copy_from_slice(&[1.0 + i as f64, f64::from(mode.matrix)]);
        }
        fn phase_key(&self, _t: f64, mode: &Mode) -> Option<u128> {
            Some(u128::from(mode.phase))
        }
        fn matrix_key(&self, _t: f64, mode: &Mode) -> Option<u128> {
            mode.keyed.then_some(u128::from(mode.matrix))
        }
    }

    fn active(guards: &[usize]) -> Vec<Active> {
        let slot = |i| Active {
            slot: Slot::Model(i),
            direction: Direction::Either,
            kind: GuardKind::Jump,
            name: "g",
        };
        guards.iter().map(|&i| slot(i)).collect()
    }

    /// Selects the phase of `mode` and reads guard 0's rows in it, as the engine does.
    fn start(
        c: &mut PhaseCache,
        m: &Counted,
        mode: Mode,
        scratch: &mut Vec<QuadratureTerm>,
    ) -> (usize, f64) {
        let i = c.select(m, 0.0, &mode, scratch);
        let rows = c.list[i].guard_rows(m, (0, 0.0, &mode), &mut GuardRows::new(2));
        (i, rows.factors[0].last().map_or(0.0, |e| e.1))
    }

    /// Phases alternating at every start (two integrand branches of one matrix, as at the
    /// samples of a noisy loop) keep their indices, read `M` and the rows once per matrix,
    /// and keep the slot rows built for either; another matrix, another slot list or a phase
    /// without a matrix key does not.
    #[test]
    fn alternating_siblings_share_rows_and_keep_the_slot_rows() {
        let m = Counted::default();
        let mut c = PhaseCache::default();
        let mut s = Vec::new();
        let mode = |phase, matrix| Mode {
            phase,
            matrix,
            keyed: true,
        };
        let (a, b) = (mode(1, 7), mode(2, 7));
        let slots = active(&[0, 1]);
        let (ia, ra) = start(&mut c, &m, a, &mut s);
        assert_eq!(ra, 7.0);
        assert!(!c.rows_built_for(ia, &slots), "nothing built yet");
        c.note_rows(Some(ia), &slots);
        assert!(c.rows_built_for(ia, &slots));
        let (ib, rb) = start(&mut c, &m, b, &mut s);
        assert_ne!(ia, ib);
        assert_eq!(rb, 7.0);
        assert!(c.rows_built_for(ib, &slots), "a sibling of one matrix key");
        assert!(!c.rows_built_for(ib, &active(&[1, 0])), "other slots");
        assert!(!c.rows_built_for(ib, &active(&[0])), "fewer slots");
        for _ in 0..5 {
            assert_eq!(start(&mut c, &m, a, &mut s), (ia, 7.0));
            assert!(c.rows_built_for(ia, &slots));
            assert_eq!(start(&mut c, &m, b, &mut s), (ib, 7.0));
            assert!(c.rows_built_for(ib, &slots));
        }
        assert_eq!(
            (m.matrices.get(), m.rows.get()),
            (1, 1),
            "read once per matrix"
        );
        // Another matrix: its own rows, and the slot rows are not those.
        let (ic, rc) = start(&mut c, &m, mode(3, 9), &mut s);
        assert_eq!(rc, 9.0);
        assert!(!c.rows_built_for(ic, &slots));
        c.note_rows(Some(ic), &slots);
        assert_eq!(start(&mut c, &m, a, &mut s), (ia, 7.0));
        assert!(!c.rows_built_for(ia, &slots), "built for matrix 9 last");
        assert_eq!((m.matrices.get(), m.rows.get()), (2, 2));
        // Without a matrix key, a phase owns its rows.
        let lone = |phase| Mode {
            phase,
            matrix: 7,
            keyed: false,
        };
        let (id, _) = start(&mut c, &m, lone(4), &mut s);
        c.note_rows(Some(id), &slots);
        assert!(c.rows_built_for(id, &slots));
        let (ie, _) = start(&mut c, &m, lone(5), &mut s);
        assert!(!c.rows_built_for(ie, &slots), "another keyless phase");
        // A phase that is not kept is never reused.
        c.note_rows(None, &slots);
        assert!(!c.rows_built_for(ie, &slots));
    }

    /// Past `MAX_PHASES` the list is cleared: the slot rows noted before name no phase.
    #[test]
    fn clearing_the_phases_forgets_the_slot_rows() {
        let m = Counted::default();
        let mut c = PhaseCache::default();
        let mut s = Vec::new();
        let slots = active(&[0]);
        let first = Mode {
            phase: 0,
            matrix: 1,
            keyed: false,
        };
        let (i0, _) = start(&mut c, &m, first, &mut s);
        c.note_rows(Some(i0), &slots);
        // Fill the cache past its bound (keys the model never gives).
        for k in 0..=MAX_PHASES {
            c.index.insert(1000 + k as u128, c.list.len());
            c.list.push(Phase::default());
        }
        let (again, _) = start(
            &mut c,
            &m,
            Mode {
                phase: 200,
                ..first
            },
            &mut s,
        );
        assert_eq!(again, 1, "cleared, then the first kept phase");
        assert!(!c.rows_built_for(again, &slots));
    }
}
