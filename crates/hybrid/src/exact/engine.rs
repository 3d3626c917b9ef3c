//! The exact engine as the shared event loop drives it (`Engine` for [`Exact`]): segment
//! starts, chunk advances, root location, cuts, accepted steps, kinks and step views.

use super::*;

impl<M: AffineModel> Engine<M> for Exact {
    fn refreshed<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t: f64,
        x: &[f64],
    ) -> Result<(), SimError> {
        let model = &*core.model;
        model.lift(t, x, core.mode, &mut self.z_a);
        let lag = self.lag_at_start(t, x);
        let exits = match core.sliding.as_ref() {
            None => {
                self.cur = self
                    .phases
                    .select(model, t, core.mode, &mut self.term_scratch);
                self.fast.track(self.phases.list.len());
                None
            }
            Some(s) => Some(self.sliding_phase(model, t, s)?),
        };
        let ph = &self.phases.list[self.cur];
        if lag != 0.0 {
            self.lags
                .correct((t, lag), &ph.sparse, &mut self.z_a, self.q);
        }
        self.h_max = ph.h_max;
        // The slots' rows of a kept phase depend on its matrix key (or the phase itself,
        // without one) and the active slots only: a segment start with the matrix key and the
        // active slots of the last one (most samples of a sampled loop) keeps them.
        let kept = (exits.is_none() && self.cur != 0).then_some(self.cur);
        if kept.is_none() || !self.phases.rows_built_for(self.cur, &core.active) {
            self.rows.clear();
            let ph = &mut self.phases.list[self.cur];
            for a in &core.active {
                self.rows.push(match a.slot {
                    Slot::Model(i) => ph.guard_rows(model, (i, t, core.mode), &mut self.guard_rows),
                    Slot::ExitPlus | Slot::ExitMinus => {
                        let (cp, cm) = exits.as_ref().expect("exit slots exist only while sliding");
                        let row = if a.slot == Slot::ExitPlus { cp } else { cm };
                        Arc::new(SlotRows::single(row))
                    }
                });
            }
            self.phases.note_rows(kept, &core.active);
        }
        // A re-lift inside a chunk (at a quadrature kink) keeps the chunk's end; its state
        // there is propagated again from the new start when needed.
        self.t_a = t;
        self.t1 = self.t1.max(t);
        self.z1_ready = false;
        self.g_end_ready = false;
        self.t_piece = t;
        self.q_piece.copy_from_slice(&x[self.q..]);
        self.running.reset(t, &self.q_piece);
        self.roll_pending = false;
        let q = self.q;
        // The configuration is the run's: the floor is computed once.
        if self.floor.len() != x.len() - q {
            self.floor.clear();
            self.floor
                .extend((q..x.len()).map(|i| ATOL_FRACTION * core.cfg.atol.get(i)));
        }
        self.taylor_ready = false;
        self.fast_chunk = false;
        core.stats.segments += 1;
        Ok(())
    }

    fn invalidate(&mut self) {
        self.taylor_ready = false;
        self.fast_chunk = false;
    }

    fn exits_exact(&self) -> bool {
        true
    }

    fn forget_history(&mut self) {}

    fn restart<O: Observer<M>>(
        &mut self,
        _core: &mut Core<'_, M, O>,
        _t: f64,
        _x: &[f64],
        _t_end: f64,
    ) -> Result<(), SimError> {
        Ok(())
    }

    fn advance<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t: f64,
        _x: &[f64],
        t_stop: f64,
    ) -> Result<Segment, SimError> {
        if core.stats.steps >= core.cfg.max_steps {
            return Err(SimError::TooManySteps {
                time: t,
                max_steps: core.cfg.max_steps,
            });
        }
        if self.roll_pending {
            // The accepted chunk's end becomes the next chunk's start.
            std::mem::swap(&mut self.z_a, &mut self.z1);
            self.t_a = self.t1;
            self.t_piece = self.t1;
            std::mem::swap(&mut self.q_piece, &mut self.q_next);
            self.running.reset(self.t_piece, &self.q_piece);
            self.roll_pending = false;
        }
        debug_assert_eq!(t, self.t_a, "a chunk starts where the last one ended");
        let landing = t_stop - t <= self.h_max;
        let t1 = if landing { t_stop } else { t + self.h_max };
        self.t1 = t1;
        self.taylor_ready = false;
        self.z1_ready = false;
        self.g_end_ready = false;
        self.ensure_z1(core)?;
        self.fast_chunk = self.sampled_certified(core)?;
        core.stats.steps += 1;
        Ok(Segment { t1, landing })
    }

    fn locate<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t0: f64,
        t1: f64,
    ) -> Result<(), SimError> {
        if self.fast_chunk && t0 == self.t_a && t1 == self.t1 {
            // Certified root-free by the sampled fast path (`sampled.rs`).
            core.crossings.clear();
            self.lags.clear();
            return Ok(());
        }
        self.ensure_taylor();
        let at_end = t1 == self.t1;
        if at_end {
            self.end_values(core)?;
        }
        core.crossings.clear();
        self.lags.clear();
        let mut count = ScanCount::default();
        for j in 0..core.active.len() {
            let a = core.active[j];
            self.found.clear();
            scan(
                &self.polys[j],
                self.t_a,
                t0,
                t1,
                (core.g_now[j], at_end.then(|| self.g_end[j])),
                a.direction,
                a.kind == GuardKind::Observe,
                core.cfg,
                &mut count,
                &mut self.scan_scratch,
                &mut self.found,
            )
            .map_err(|b| SimError::RootNotConverged {
                surface: a.name.to_string(),
                time: b.lo,
                iterations: b.iterations,
                width: b.hi - b.lo,
            })?;
            for k in 0..self.found.len() {
                let (mut t, g_before) = self.found[k];
                let (t_root, lag) = (t, self.polys[j].lag(t - self.t_a));
                if let Slot::Model(i) = a.slot {
                    t = self.settle(core, i, a.direction, (t, g_before), t1);
                }
                self.lags.push(t, t_root, lag);
                core.crossings.push(Crossing {
                    active: j,
                    t,
                    g_before,
                });
            }
        }
        core.stats.isolation_intervals += count.intervals;
        core.stats.unresolved_touches += count.touches;
        core.stats.root_iterations += count.root_iterations;
        Ok(())
    }

    fn state_at<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t: f64, out: &mut [f64]) {
        self.state(core, t, out);
    }

    fn cut<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t: f64, x: &mut [f64]) {
        self.state(core, t, x);
        self.lags.cut(t, &x[..self.q]);
    }

    fn accept<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t1: f64, x: &mut [f64]) {
        let q = self.q;
        if q < x.len() && !self.sampled_quadratures(t1, x) {
            self.state(core, t1, x);
        }
        // Propagated by advance (`Ok` then); again here only after a re-lift inside the
        // chunk, from a state that was finite.
        let _ = self.ensure_z1(core);
        x[..q].copy_from_slice(&self.z1[..q]);
        self.lag_landing(core, t1, x);
        // The values the chunk's scan decided its end on (`boundary.rs`).
        if !core.active.is_empty() && self.end_values(core).is_ok() {
            core.g_now.copy_from_slice(&self.g_end);
        }
        // The chunk stays open for the observer (`on_step`, observe events) until the next
        // `advance` rolls it over to `t1`.
        self.q_next.clear();
        self.q_next.extend_from_slice(&x[q..]);
        self.roll_pending = true;
    }

    fn kink<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t: f64, xq: &mut [f64]) {
        self.state(core, t, xq);
    }

    fn abandon_kinks(&mut self) {}

    fn on_step<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t0: f64, t1: f64) {
        if !core.wants_steps {
            return;
        }
        if self.fast_chunk && !self.taylor_ready && t0 == self.t_a && t1 == self.t1 {
            return self.sampled_on_step(core, t0, t1);
        }
        self.ensure_expansion();
        let view = ExactView {
            model: &*core.model,
            mode: &*core.mode,
            sliding: core.sliding.as_ref(),
            traj: &self.taylor,
            forms: self.forms_ready.then_some(&self.forms),
            floor: &self.floor,
            t_piece: self.t_piece,
            q_piece: &self.q_piece,
            running: std::cell::RefCell::new(self.running.clone()),
            buffers: std::cell::RefCell::new(std::mem::take(&mut self.ibuf)),
        };
        let seen = (&*core.model, &*core.mode, core.sliding.as_ref());
        super::report_step(&mut *core.obs, seen, &view, (t0, t1));
        self.ibuf = view.buffers.into_inner();
    }
}
