//! The exact propagator of affine segments ([`crate::Simulator::run_affine`]).
//!
//! Within a mode (and between two events) an [`AffineModel`] obeys `z' = M z` on its
//! augmented state, so a segment is `z(t_a + s) = expm(M s) z(t_a)`: nothing is
//! approximated but rounding. The propagator runs inside the same event loop as the
//! Dormand–Prince one; it differs in three things only.
//!
//! - **Propagation** (`propagator.rs`): at every segment start (after the initial jump, a jump
//!   group, a time event, a quadrature kink) the state is lifted, `z = lift(t, x, mode)`, and
//!   the segment is chained in chunks of at most `min(1 s, 1 / rho_D, 24 / |M|_inf)`
//!   (`chunk.rs`: `rho_D` is `M`'s infinity norm in a diagonal scaling), each
//!   `z(t_a + h) = expm(M h) z(t_a)` with `expm(M h)` from nalgebra, cached per `(M, h)`
//!   (a length met once is evaluated on the chunk's Taylor expansion instead). What the model
//!   gives per phase (`M`, guard rows, integrand terms) is read once per phase key
//!   (`phase.rs`).
//! - **Crossings** (`isolate.rs`): each chunk carries the Taylor expansion of `z`, and every
//!   guard factor `c . z` its polynomial with a rigorous remainder bound; intervals are
//!   certified root-free or monotone before they are skipped, so no crossing is missed. At
//!   a chunk's end the scan decides on the loop's own reading of the guards (`boundary.rs`),
//!   so a root exactly on a chunk end is reported once.
//! - **Quadratures** (`quadrature.rs`, `forms.rs`): the components from `quadrature_start`
//!   on are integrated along the exact `z(t)`: in closed form on the chunk's expansion where
//!   the model gives its integrands as products of affine forms, else by adaptive
//!   Gauss–Kronrod 7/15 between the kinks.
//!
//! Filippov sliding on a guard `c . z` whose two sides' matrices differ only in the constant
//! column (by `b`) is affine too: `M_s = M- - b (c M-) / (c b)`; other sliding phases fail with
//! [`crate::SimError::SlidingNotAffine`].

mod boundary;
mod chunk;
mod engine;
mod expansion_sign;
mod forms;
mod isolate;
mod lag;
mod phase;
mod propagator;
mod quadrature;
mod sampled;
mod sampled_plan;
mod sampled_rows;
mod sampled_view;
mod sparse;

use std::sync::Arc;

use crate::affine::{AffineModel, GuardRows, QuadratureTerm};
use crate::error::SimError;
use crate::events::{Crossing, Slot};
use crate::model::{Direction, GuardKind};
use crate::observer::{Observer, StepView};
use crate::simulator::engine::{Engine, Segment};
use crate::simulator::Core;
use crate::sliding::SlidingState;

use isolate::{scan, ScanCount, Scratch, SlotPoly};
use lag::Lags;
use phase::{Phase, PhaseCache, SlotRows};
use propagator::{row_mat, ExpmCache, Served, Taylor};
use quadrature::{Buffers, ChunkForms, ExactView, Integrand, Running, ATOL_FRACTION};

pub use chunk::chunk_length;
use chunk::CHUNK_MAX;

/// Settings of the exact engine ([`crate::Simulator::set_exact_settings`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExactSettings {
    /// The sampled fast path (`docs/exact_engine.md`, "The sampled fast path"): a chunk of a
    /// recurring length in a kept phase whose guards a cheap bound excludes is accepted
    /// without its expansion, its quadratures from cached rows (default: `true`). Off, every
    /// chunk takes the general path; the events and outputs are the same to rounding.
    pub sampled_fast_path: bool,
}

impl Default for ExactSettings {
    fn default() -> Self {
        Self {
            sampled_fast_path: true,
        }
    }
}

/// The exact propagator's state (allocated once per run).
#[derive(Debug, Clone)]
pub(crate) struct Exact {
    nz: usize,
    q: usize,
    cache: ExpmCache,
    /// The phases read from the model, and the current one's index in `phases.list`.
    phases: PhaseCache,
    cur: usize,
    /// Scratch for the model's quadrature terms.
    term_scratch: Vec<QuadratureTerm>,
    /// The current chunk's closed-form quadratures (valid with `taylor`), if the phase has
    /// quadrature terms.
    forms: ChunkForms,
    forms_ready: bool,
    /// Longest chunk of the phase (s).
    h_max: f64,
    rows: Vec<Arc<SlotRows>>,
    guard_rows: GuardRows,
    /// Start of the current chunk (s) and the augmented state there.
    t_a: f64,
    z_a: Vec<f64>,
    /// Start of the open quadrature piece (s) and the quadratures there.
    t_piece: f64,
    q_piece: Vec<f64>,
    /// The quadratures at the latest time they were evaluated in the open piece.
    running: Running,
    /// An accepted chunk not yet rolled over (its end state in `z1`, quadratures `q_next`).
    roll_pending: bool,
    q_next: Vec<f64>,
    /// Storage of the quadratures' integrand.
    ibuf: Buffers,
    /// The adaptive quadrature's absolute floor per quadrature component (units per s).
    floor: Vec<f64>,
    /// End of the current chunk (s) and the augmented state there.
    t1: f64,
    z1: Vec<f64>,
    /// Whether `z1` is `z(t1)` from the current start.
    z1_ready: bool,
    taylor: Taylor,
    taylor_ready: bool,
    polys: Vec<SlotPoly>,
    scratch: Vec<f64>,
    mp: Vec<f64>,
    mm: Vec<f64>,
    found: Vec<(f64, f64)>,
    scan_scratch: Scratch,
    /// Scratch for the model's guard on the exact state (`dim` and `N` long).
    xg: Vec<f64>,
    zg: Vec<f64>,
    /// The active slots' values at the chunk's end `t1` as the loop reads them
    /// (`boundary.rs`), valid if `g_end_ready`.
    g_end: Vec<f64>,
    g_end_ready: bool,
    /// The guard events' sub-ulp lags (`lag.rs`).
    lags: Lags,
    /// Whether the guards' polynomials on the current expansion are built.
    polys_ready: bool,
    /// How the current chunk's end was propagated.
    served: Served,
    /// The sampled fast path's caches, and whether the current chunk was certified by it.
    settings: ExactSettings,
    fast: sampled::Fast,
    fast_chunk: bool,
}

impl Exact {
    /// A propagator for `model`.
    pub(crate) fn new<M: AffineModel>(model: &M, settings: ExactSettings) -> Self {
        let nz = model.augmented_dim();
        let q = model.quadrature_start();
        Self {
            nz,
            q,
            cache: ExpmCache::default(),
            phases: PhaseCache::default(),
            cur: 0,
            term_scratch: Vec::new(),
            forms: ChunkForms::default(),
            forms_ready: false,
            h_max: CHUNK_MAX,
            rows: Vec::new(),
            guard_rows: GuardRows::new(nz),
            t_a: 0.0,
            z_a: vec![0.0; nz],
            t_piece: 0.0,
            q_piece: vec![0.0; model.dim() - q],
            running: Running::default(),
            roll_pending: false,
            q_next: Vec::new(),
            floor: Vec::new(),
            ibuf: Buffers::default(),
            t1: 0.0,
            z1: vec![0.0; nz],
            z1_ready: false,
            taylor: Taylor::default(),
            taylor_ready: false,
            polys: Vec::new(),
            scratch: vec![0.0; 2 * nz],
            mp: vec![0.0; nz * nz],
            mm: vec![0.0; nz * nz],
            found: Vec::new(),
            scan_scratch: Scratch::default(),
            xg: vec![0.0; model.dim()],
            zg: vec![0.0; nz],
            g_end: Vec::new(),
            g_end_ready: false,
            lags: Lags::default(),
            polys_ready: false,
            served: Served::Declined,
            settings,
            fast: sampled::Fast::default(),
            fast_chunk: false,
        }
    }

    /// The sliding matrix `M_s = M- - b (c M-) / (c b)` as the phase `phases.list[0]`, and
    /// the exit rows `c M+`, `c M-`.
    fn sliding_phase<M: AffineModel>(
        &mut self,
        model: &M,
        t: f64,
        s: &SlidingState<M::Mode>,
    ) -> Result<(Vec<f64>, Vec<f64>), SimError> {
        let n = self.nz;
        let fail = |reason| SimError::SlidingNotAffine {
            surface: s.name.to_string(),
            time: t,
            reason,
        };
        model.guard_rows(s.guard, t, &s.plus, &mut self.guard_rows);
        if self.guard_rows.factors != 1 {
            return Err(fail("the guard is a product of two factors"));
        }
        let c = self.guard_rows.rows[0].clone();
        model.flow_matrix(t, &s.plus, &mut self.mp);
        model.flow_matrix(t, &s.minus, &mut self.mm);
        let same = (0..n).all(|i| (0..n - 1).all(|j| self.mp[i * n + j] == self.mm[i * n + j]));
        if !same {
            return Err(fail(
                "the two sides' matrices differ beyond the constant column",
            ));
        }
        let b: Vec<f64> = (0..n)
            .map(|i| self.mp[i * n + n - 1] - self.mm[i * n + n - 1])
            .collect();
        let cb: f64 = c.iter().zip(&b).map(|(x, y)| x * y).sum();
        if cb == 0.0 || !cb.is_finite() {
            return Err(fail(
                "the constant-column difference is tangent to the surface",
            ));
        }
        let mut cm = vec![0.0; n];
        row_mat(&c, &self.mm, &mut cm);
        let mut cp = vec![0.0; n];
        row_mat(&c, &self.mp, &mut cp);
        let mut ms = vec![0.0; n * n];
        for ((row, minus), bi) in ms.chunks_mut(n).zip(self.mm.chunks(n)).zip(&b) {
            for ((o, mij), cmj) in row.iter_mut().zip(minus).zip(&cm) {
                *o = mij - bi * cmj / cb;
            }
        }
        self.phases.list[0] = Phase::from_matrix(ms, n);
        self.cur = 0;
        Ok((cp, cm))
    }

    /// The Taylor expansion of the current chunk and its closed-form quadratures.
    fn ensure_expansion(&mut self) {
        if self.taylor_ready {
            return;
        }
        let len = self.t1 - self.t_a;
        let ph = &self.phases.list[self.cur];
        let rho = ph.rho;
        self.taylor.build(&ph.sparse, rho, self.t_a, len, &self.z_a);
        self.forms_ready = match &ph.terms {
            Some(terms) => {
                self.forms.build(&self.taylor, terms, self.q_piece.len());
                true
            }
            None => false,
        };
        self.taylor_ready = true;
        self.polys_ready = false;
    }

    /// The Taylor expansion of the current chunk and the guards' polynomials on it.
    fn ensure_taylor(&mut self) {
        self.ensure_expansion();
        if self.polys_ready {
            return;
        }
        self.polys.resize_with(self.rows.len(), SlotPoly::default);
        for (p, r) in self.polys.iter_mut().zip(&self.rows) {
            p.fill(&self.taylor, r);
        }
        self.polys_ready = true;
    }

    /// `z(t1) = expm(M (t1 - t_a)) z(t_a)` into `z1`, from the cache where it can.
    fn ensure_z1<M: AffineModel, O>(&mut self, core: &mut Core<'_, M, O>) -> Result<(), SimError> {
        if self.z1_ready {
            return Ok(());
        }
        // A chunk length met for the first time is evaluated on the expansion, which the
        // guards' certification needs anyway where guards are active.
        let decline = !core.active.is_empty() || self.taylor_ready;
        let h = (self.t1 - self.t_a, decline);
        // By matrix, whatever the phase: the phases of a closed loop are many (its key also
        // tells integrand branches and commanded valves apart) and their matrices few (282
        // phases and 12 matrices in a run of the paper's robustness case), so phases that
        // share `M` share its exponentials.
        // A kept phase (not `list[0]`, whose matrix changes) is found by its index.
        let ph = &self.phases.list[self.cur];
        let id = (self.cur != 0).then(|| (self.cur, self.fast.epoch()));
        let (z0, z1, sc) = (&self.z_a, &mut self.z1, &mut self.scratch);
        let served = self
            .cache
            .propagate(id, (&ph.m, &ph.sparse), ph.m_key, h, z0, z1, sc);
        self.served = served;
        match served {
            Served::Hit => core.stats.expm_cache_hits += 1,
            Served::Computed => core.stats.expm_computations += 1,
            Served::Declined => {
                self.ensure_taylor();
                self.taylor.z_at(self.t1, &mut self.z1);
                core.stats.taylor_propagations += 1;
            }
        }
        if let Some(i) = self.z1.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NonFiniteState {
                time: self.t1,
                component: i,
                value: self.z1[i],
            });
        }
        self.z1_ready = true;
        Ok(())
    }

    /// The state at `t` in the current chunk into `out`: `z(t)[..q]`, then the quadratures
    /// integrated from the open piece's start (on from their latest evaluation in the piece).
    fn state<M: AffineModel, O>(&mut self, core: &mut Core<'_, M, O>, t: f64, out: &mut [f64]) {
        self.ensure_expansion();
        let mut f = Integrand::with_buffers(
            &*core.model,
            &*core.mode,
            core.sliding.as_ref(),
            &self.taylor,
            &self.floor,
            std::mem::take(&mut self.ibuf),
        );
        f.forms = self.forms_ready.then_some(&self.forms);
        let q = self.q;
        self.taylor.z_at(t, &mut f.z);
        out[..q].copy_from_slice(&f.z[..q]);
        self.running
            .advance(&mut f, (self.t_piece, &self.q_piece), t, &mut out[q..]);
        core.stats.rhs_evals += f.evals;
        self.ibuf = f.into_buffers();
    }
}

/// Reports the piece `[t0, t1]` of the current chunk, seen through `dense`, to the observer
/// `obs` (`core.obs`; the rest of the step view from `core`, which `dense` may borrow too).
fn report_step<M: AffineModel, O: Observer<M>>(
    obs: &mut O,
    (model, mode, sliding): (&M, &M::Mode, Option<&SlidingState<M::Mode>>),
    dense: &dyn crate::dense::ContinuousExtension,
    (t0, t1): (f64, f64),
) {
    let step = StepView {
        model,
        dense,
        t0,
        t1,
        mode,
        sliding,
    };
    obs.on_step(&step);
}

/// Largest distance (in ulps of `t`, or the event tolerance if larger) by which
/// [`Exact::settle`] moves a crossing past the root of its rows.
const SETTLE_ULPS: f64 = 256.0;

impl Exact {
    /// Whether the model's own guard `i` ([`crate::HybridModel::guard`], not its rows) on the exact
    /// state at `t` is past a crossing in `direction` from `g_before`.
    fn model_side<M: AffineModel, O>(
        &mut self,
        core: &mut Core<'_, M, O>,
        i: usize,
        direction: Direction,
        g_before: f64,
        t: f64,
    ) -> bool {
        let q = self.q;
        self.taylor.z_at(t, &mut self.zg);
        self.xg[..q].copy_from_slice(&self.zg[..q]);
        self.xg[q..].copy_from_slice(&self.q_piece);
        core.stats.guard_evals += 1;
        let g = core.model.guard(i, t, &self.xg, core.mode);
        direction.crossed(g_before, g)
    }

    /// The crossing of model guard `i` located at `t` on its rows, moved to the first float
    /// at or after `t` where the model's own guard on the exact state `z(t)` is on the new
    /// side: the reset map decides from that value (a branch from its sign, for instance),
    /// and the rows and the model's arithmetic may disagree in sign within rounding next to
    /// the root. Searched by doubling from one ulp, then bisection to adjacent floats, up to
    /// `max(SETTLE_ULPS ulps, event tolerance)` past `t` and not past `t_max` (the chunk's
    /// end); where the model's value does not turn within that, `t` is kept.
    fn settle<M: AffineModel, O>(
        &mut self,
        core: &mut Core<'_, M, O>,
        i: usize,
        direction: Direction,
        (t, g_before): (f64, f64),
        t_max: f64,
    ) -> f64 {
        if self.model_side(core, i, direction, g_before, t) {
            return t;
        }
        let ulp = f64::EPSILON * t.abs().max(f64::MIN_POSITIVE);
        let reach = (SETTLE_ULPS * ulp).max(core.cfg.event_tolerance(t));
        let (mut lo, mut w) = (t, ulp);
        let mut hi = loop {
            let hi = (t + w).min(t_max);
            if hi <= lo {
                return t;
            }
            if self.model_side(core, i, direction, g_before, hi) {
                break hi;
            }
            if hi >= t_max || w >= reach {
                return t;
            }
            lo = hi;
            w *= 2.0;
        };
        loop {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                return hi;
            }
            if self.model_side(core, i, direction, g_before, mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
    }
}
