//! The continuous extension of a chunk taken on the sampled fast path (`sampled.rs`): the
//! chunk has no expansion yet, and most observers read little of it (the metrics scan reads
//! the plant state at a few points), so the expansion is built on the first read, and the
//! closed-form quadratures on the first read of a quadrature. Every value is then the one the
//! general path's view ([`ExactView`]) gives. Also the engine's side of the fast path:
//! when a chunk is certified, its quadratures, and its step view.

use std::cell::RefCell;

use crate::affine::AffineModel;
use crate::dense::ContinuousExtension;
use crate::error::SimError;
use crate::events::Slot;
use crate::model::HybridModel;
use crate::observer::Observer;
use crate::simulator::Core;
use crate::sliding::SlidingState;

use super::phase::Phase;
use super::propagator::{Served, Taylor};
use super::quadrature::{Buffers, ChunkForms, ExactView, Running};
use super::sampled::{Chunk, Fast};
use super::Exact;

/// The expansion and the forms of the chunk, built on demand.
pub(crate) struct Lazy<'a> {
    pub taylor: Taylor,
    pub forms: ChunkForms,
    pub taylor_ready: bool,
    pub forms_ready: bool,
    pub phase: &'a Phase,
    /// Chunk start (s), length (s), the augmented state at its start, quadrature count.
    pub t_a: f64,
    pub len: f64,
    pub z_a: &'a [f64],
    pub nq: usize,
}

impl Lazy<'_> {
    fn ensure(&mut self, with_forms: bool) {
        if !self.taylor_ready {
            let ph = self.phase;
            self.taylor
                .build(&ph.sparse, ph.rho, self.t_a, self.len, self.z_a);
            self.taylor_ready = true;
        }
        if with_forms && !self.forms_ready {
            if let Some(terms) = &self.phase.terms {
                self.forms.build(&self.taylor, terms, self.nq);
            }
            self.forms_ready = true;
        }
    }
}

/// The chunk as observers see it (the same values as [`ExactView`]).
pub(crate) struct SampledView<'a, M: HybridModel> {
    pub model: &'a M,
    pub mode: &'a M::Mode,
    pub sliding: Option<&'a SlidingState<M::Mode>>,
    pub floor: &'a [f64],
    pub t_piece: f64,
    pub q_piece: &'a [f64],
    pub lazy: RefCell<Lazy<'a>>,
    pub running: RefCell<Running>,
    pub buffers: RefCell<Buffers>,
    /// The fast path's caches, the chunk's phase index, end (s) and end state.
    pub fast: RefCell<&'a mut Fast>,
    pub index: usize,
    pub t1: f64,
    pub z1: &'a [f64],
}

impl<'a, M: HybridModel> SampledView<'a, M> {
    /// The chunk as the fast path's caches see it.
    fn chunk<'b>(&'b self, lazy: &'b Lazy<'a>) -> Chunk<'b> {
        Chunk {
            index: self.index,
            phase: lazy.phase,
            h: lazy.len,
            z0: lazy.z_a,
            z1: self.z1,
        }
    }
}

impl<M: HybridModel> ContinuousExtension for SampledView<'_, M> {
    fn dim(&self) -> usize {
        self.model.dim()
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        self.lazy.borrow_mut().ensure(true);
        let lazy = self.lazy.borrow();
        let view = ExactView {
            model: self.model,
            mode: self.mode,
            sliding: self.sliding,
            traj: &lazy.taylor,
            forms: lazy.phase.terms.is_some().then_some(&lazy.forms),
            floor: self.floor,
            t_piece: self.t_piece,
            q_piece: self.q_piece,
            running: RefCell::new(self.running.take()),
            buffers: RefCell::new(self.buffers.take()),
        };
        view.eval(t, out);
        self.running.replace(view.running.into_inner());
        self.buffers.replace(view.buffers.into_inner());
    }

    fn eval_head(&self, t: f64, out: &mut [f64]) {
        if out.len() > self.model.quadrature_start() {
            return self.eval(t, out);
        }
        let mut lazy = self.lazy.borrow_mut();
        if t == lazy.t_a && !lazy.taylor_ready {
            // What the expansion gives at its own start, without building it.
            out.copy_from_slice(&lazy.z_a[..out.len()]);
            return;
        }
        lazy.ensure(false);
        lazy.taylor.z_head_at(t, out);
    }

    fn eval_head_uniform(&self, t0: f64, t1: f64, points: usize, out: &mut [f64]) -> bool {
        let lazy = self.lazy.borrow();
        if t0 != lazy.t_a || t1 != self.t1 {
            return false;
        }
        let n = out.len() / (points + 2);
        if n > self.model.quadrature_start() {
            return false;
        }
        let ch = self.chunk(&lazy);
        self.fast
            .borrow_mut()
            .head_uniform(&ch, (t0, t1), points, out)
    }

    /// On the whole chunk only: the fast path's certificate of the component (one dot product
    /// with a cached row), the ends `z(t_a)` and the propagated `z(t1)` (what
    /// [`ContinuousExtension::eval_head_uniform`] gives there too).
    fn head_ends_if_root_free(&self, t0: f64, t1: f64, rate: usize, ends: &mut [f64]) -> bool {
        let lazy = self.lazy.borrow();
        let n = ends.len() / 2;
        let q = self.model.quadrature_start();
        if t0 != lazy.t_a || t1 != self.t1 || n > q || rate >= q || 2 * n != ends.len() {
            return false;
        }
        let ch = self.chunk(&lazy);
        if !self.fast.borrow_mut().root_free(&ch, rate) {
            return false;
        }
        ends[..n].copy_from_slice(&lazy.z_a[..n]);
        ends[n..].copy_from_slice(&self.z1[..n]);
        true
    }
}

impl Exact {
    /// Whether the chunk just propagated is certified root-free by the sampled fast path: a
    /// kept phase outside sliding, a recurring length (served by a cached exponential), the
    /// quadratures in closed form, and every active guard excluded (`sampled.rs`). Reads the
    /// loop's guard values at the end (`end_values`) where it gets that far.
    pub(super) fn sampled_certified<M: AffineModel, O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
    ) -> Result<bool, SimError> {
        if !self.settings.sampled_fast_path
            || core.sliding.is_some()
            || self.cur == 0
            || !matches!(self.served, Served::Hit | Served::Computed)
            || (!self.q_piece.is_empty() && self.phases.list[self.cur].terms.is_none())
        {
            return Ok(false);
        }
        if core
            .active
            .iter()
            .any(|a| !matches!(a.slot, Slot::Model(_)))
        {
            return Ok(false);
        }
        if !core.active.is_empty() {
            self.end_values(core)?;
        }
        let ch = Chunk {
            index: self.cur,
            phase: &self.phases.list[self.cur],
            h: self.t1 - self.t_a,
            z0: &self.z_a,
            z1: &self.z1,
        };
        let slots = core
            .active
            .iter()
            .zip(&self.rows)
            .map(|(a, r)| match a.slot {
                Slot::Model(i) => (i, &**r),
                _ => unreachable!("checked above"),
            });
        let ok = self.fast.certify(&ch, slots, &core.g_now, &self.g_end);
        if ok {
            core.stats.sampled_chunks += 1;
        }
        Ok(ok)
    }

    /// The quadratures at the end `t1` of a certified chunk into `x[q..]` from the rows of
    /// the fast path; `false` (nothing written) where the chunk is not certified or the rows
    /// cannot serve it.
    pub(super) fn sampled_quadratures(&mut self, t1: f64, x: &mut [f64]) -> bool {
        if !self.fast_chunk || t1 != self.t1 {
            return false;
        }
        let ph = &self.phases.list[self.cur];
        let Some(terms) = &ph.terms else {
            return false;
        };
        let ch = Chunk {
            index: self.cur,
            phase: ph,
            h: self.t1 - self.t_a,
            z0: &self.z_a,
            z1: &self.z1,
        };
        let q = self.q;
        x[q..].copy_from_slice(&self.q_piece);
        if !self.fast.integrate(&ch, terms, &mut x[q..]) {
            return false;
        }
        self.running.reset(t1, &x[q..]);
        true
    }

    /// Reports a certified chunk `[t0, t1]` to the observer through a [`SampledView`].
    pub(super) fn sampled_on_step<M: AffineModel, O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t0: f64,
        t1: f64,
    ) {
        let lazy = Lazy {
            taylor: std::mem::take(&mut self.taylor),
            forms: std::mem::take(&mut self.forms),
            taylor_ready: false,
            forms_ready: false,
            phase: &self.phases.list[self.cur],
            t_a: self.t_a,
            len: self.t1 - self.t_a,
            z_a: &self.z_a,
            nq: self.q_piece.len(),
        };
        let view = SampledView {
            model: &*core.model,
            mode: &*core.mode,
            sliding: core.sliding.as_ref(),
            floor: &self.floor,
            t_piece: self.t_piece,
            q_piece: &self.q_piece,
            lazy: RefCell::new(lazy),
            running: RefCell::new(std::mem::take(&mut self.running)),
            buffers: RefCell::new(std::mem::take(&mut self.ibuf)),
            fast: RefCell::new(&mut self.fast),
            index: self.cur,
            t1: self.t1,
            z1: &self.z1,
        };
        let seen = (&*core.model, &*core.mode, core.sliding.as_ref());
        super::report_step(&mut *core.obs, seen, &view, (t0, t1));
        let lazy = view.lazy.into_inner();
        let has_terms = lazy.phase.terms.is_some();
        let ready = lazy.taylor_ready && (lazy.forms_ready || !has_terms);
        self.taylor = lazy.taylor;
        self.forms = lazy.forms;
        self.running = view.running.into_inner();
        self.ibuf = view.buffers.into_inner();
        self.taylor_ready = ready;
        self.forms_ready = ready && has_terms;
        self.polys_ready = false;
    }
}
