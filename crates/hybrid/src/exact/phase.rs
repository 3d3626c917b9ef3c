//! What the exact engine reads from the model per phase, and its reuse: the matrix `M` (with
//! its hash and `|M|_inf`), the active guards' rows and the quadratures' integrands as sums of
//! products of affine forms, kept per [`AffineModel::phase_key`] for the rest of the run. A
//! 100 Hz sampled loop starts a segment at every sample, but its phases are a handful (valves,
//! saturation branches, reference piece): each is read from the model once.

use std::collections::HashMap;
use std::sync::Arc;

use crate::affine::{AffineModel, GuardRows, QuadratureTerm};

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
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SparseTerm {
    pub component: usize,
    pub a: SparseRow,
    pub b: SparseRow,
}

/// The nonzero entries of `row`.
pub(crate) fn sparse(row: &[f64]) -> SparseRow {
    row.iter()
        .enumerate()
        .filter(|(_, c)| **c != 0.0)
        .map(|(i, c)| (i, *c))
        .collect()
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
    pub fn new(terms: &[SparseTerm]) -> Self {
        let mut list: Vec<Product> = Vec::new();
        for t in terms {
            let same = |p: &Product| (p.a == t.a && p.b == t.b) || (p.a == t.b && p.b == t.a);
            match list.iter_mut().find(|p| same(p)) {
                Some(p) => p.components.push(t.component),
                None => list.push(Product {
                    a: t.a.clone(),
                    b: t.b.clone(),
                    components: vec![t.component],
                }),
            }
        }
        Self { list }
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
        let terms: Vec<SparseTerm> = scratch
            .iter()
            .map(|q| SparseTerm {
                component: q.component,
                a: sparse(&q.factors[0]),
                b: sparse(&q.factors[1]),
            })
            .collect();
        Products::new(&terms)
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
    index: HashMap<u128, usize>,
    /// Per matrix key: the index in `list` of the phase holding the shared rows.
    holder: HashMap<u128, usize>,
}

impl Default for PhaseCache {
    fn default() -> Self {
        Self {
            list: vec![Phase::default()],
            index: HashMap::new(),
            holder: HashMap::new(),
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
        if let Some(&i) = self.index.get(&key) {
            if let Some(mk) = matrix {
                self.take_shared(mk, i);
            }
            return i;
        }
        if self.list.len() > MAX_PHASES {
            self.list.truncate(1);
            self.index.clear();
            self.holder.clear();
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
        i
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
