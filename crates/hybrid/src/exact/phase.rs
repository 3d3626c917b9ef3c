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
    /// The quadratures' integrand terms, or `None` (adaptive quadrature).
    pub terms: Option<Vec<SparseTerm>>,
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
        let terms = model.quadrature_terms(t, mode, scratch).then(|| {
            scratch
                .iter()
                .map(|q| SparseTerm {
                    component: q.component,
                    a: sparse(&q.factors[0]),
                    b: sparse(&q.factors[1]),
                })
                .collect()
        });
        Self {
            terms,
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
/// others are found by [`AffineModel::phase_key`].
#[derive(Debug, Clone)]
pub(crate) struct PhaseCache {
    pub list: Vec<Phase>,
    index: HashMap<u128, usize>,
}

impl Default for PhaseCache {
    fn default() -> Self {
        Self {
            list: vec![Phase::default()],
            index: HashMap::new(),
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
        if let Some(&i) = self.index.get(&key) {
            return i;
        }
        if self.list.len() > MAX_PHASES {
            self.list.truncate(1);
            self.index.clear();
        }
        self.list.push(Phase::read(model, t, mode, scratch));
        self.index.insert(key, self.list.len() - 1);
        self.list.len() - 1
    }
}
