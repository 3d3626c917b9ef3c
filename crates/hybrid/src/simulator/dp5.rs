//! The Dormand–Prince propagator: adaptive DP5(4) steps under the PI controller, guards
//! sampled on each accepted step's interpolant and bracketed by Illinois, quadrature kinks
//! corrected in pieces ([`crate::quadrature`]).

use crate::config::SolverConfig;
use crate::dense::DenseOutput;
use crate::dopri::Stepper;
use crate::error::SimError;
use crate::events::{sample_time, sign_changes, Crossing};
use crate::model::HybridModel;
use crate::observer::{Observer, StepView};
use crate::quadrature::Pieces;
use crate::root::illinois;
use crate::step_control::{initial_step, StepControl};

use super::core::{phase_rhs, Core};
use super::engine::{Engine, Segment};

/// The DP5 propagator's state, allocated once per run.
pub(crate) struct Dp5<Mode> {
    stepper: Stepper,
    dense: DenseOutput,
    ctl: StepControl,
    /// Guard values at the sample points of the current step.
    samples: Vec<f64>,
    changes: Vec<(usize, usize)>,
    /// Scratch of the sign-change scan.
    done: Vec<bool>,
    /// Interior guard samples of the current step ([`interior_samples`]).
    samples_now: usize,
    /// The current step's pieces after quadrature kinks.
    pieces: Pieces<Mode>,
    /// The step size to try next (s).
    h: f64,
    /// The controller's proposal after the last accepted step (s).
    h_next: f64,
}

/// Interior guard samples of a step of size `h` when the controller chose `h_chosen`: the
/// configured `m` scaled by `h / h_chosen` and rounded up, at most `m`. The samples are then
/// never farther apart than `h_chosen / (m + 1)`, as in an unshortened step.
fn interior_samples(m: usize, h: f64, h_chosen: f64) -> usize {
    if h >= h_chosen || h_chosen <= 0.0 {
        return m;
    }
    ((m as f64 * h / h_chosen).ceil() as usize).min(m)
}

/// Error scale of component `i` at magnitude `y` (units of component `i`).
fn scale(cfg: &SolverConfig) -> impl Fn(usize, f64) -> f64 + '_ {
    move |i, y| cfg.atol.get(i) + cfg.rtol.get(i) * y
}

impl<Mode: Clone> Dp5<Mode> {
    pub fn new(cfg: &SolverConfig, n: usize) -> Self {
        Self {
            stepper: {
                let mut s = Stepper::new(n);
                s.set_norm(cfg.error_norm);
                s
            },
            dense: DenseOutput::new(n),
            ctl: StepControl::new(cfg),
            samples: Vec::new(),
            changes: Vec::new(),
            done: Vec::new(),
            samples_now: cfg.guard_samples,
            pieces: Pieces::new(n),
            h: 0.0,
            h_next: 0.0,
        }
    }

    /// Closes the step's pieces at `t` (its end or its cut) and adds the quadratures'
    /// correction to `x` (the uncorrected state there); nothing if the step had no kink.
    fn end_pieces<M: HybridModel<Mode = Mode>, O>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t: f64,
        x: &mut [f64],
    ) {
        if !self.pieces.active() {
            return;
        }
        core.stats.rhs_evals += self.pieces.close(&*core.model, &self.dense, &*core.mode, t);
        self.pieces.apply(x);
        self.pieces.finish();
    }
}

impl<M: HybridModel> Engine<M> for Dp5<M::Mode> {
    fn refreshed<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        _t: f64,
        _x: &[f64],
    ) -> Result<(), SimError> {
        let na = core.active.len();
        self.samples.resize((core.cfg.guard_samples + 2) * na, 0.0);
        Ok(())
    }

    fn invalidate(&mut self) {
        self.stepper.invalidate();
    }

    fn forget_history(&mut self) {
        self.ctl.restart();
    }

    /// A fresh step size (Hairer–Wanner heuristic) at `(t, x)`; also computes the first stage.
    fn restart<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t: f64,
        x: &[f64],
        t_end: f64,
    ) -> Result<(), SimError> {
        let c = core;
        let mut f0 = std::mem::take(&mut c.before);
        {
            let model = &*c.model;
            let mode = &*c.mode;
            let sliding = c.sliding.as_ref();
            phase_rhs(model, mode, sliding, &mut c.fp, &mut c.fm, t, x, &mut f0);
        }
        c.stats.rhs_evals += c.rhs_cost();
        if let Some(i) = f0.iter().position(|v| !v.is_finite()) {
            let value = f0[i];
            c.before = f0;
            return Err(SimError::NonFiniteState {
                time: t,
                component: i,
                value,
            });
        }
        self.stepper.set_first_stage(&f0);
        let remaining = (t_end - t).max(f64::MIN_POSITIVE);
        let h = match c.cfg.h_init {
            Some(h) => h.min(c.cfg.h_max).min(remaining),
            None => {
                let mut work = std::mem::take(&mut c.xs);
                let mut y1 = std::mem::take(&mut c.x_trial);
                let h = {
                    let model = &*c.model;
                    let mode = &*c.mode;
                    let sliding = c.sliding.as_ref();
                    let (fp, fm) = (&mut c.fp, &mut c.fm);
                    initial_step(
                        x,
                        &f0,
                        scale(c.cfg),
                        c.cfg.h_max,
                        remaining,
                        |h, out| {
                            for i in 0..x.len() {
                                y1[i] = x[i] + h * f0[i];
                            }
                            phase_rhs(model, mode, sliding, fp, fm, t + h, &y1, out);
                        },
                        &mut work,
                    )
                };
                c.xs = work;
                c.x_trial = y1;
                c.stats.rhs_evals += c.rhs_cost();
                h
            }
        };
        c.before = f0;
        self.h = h.max(16.0 * f64::EPSILON * t.abs().max(1.0));
        Ok(())
    }

    fn advance<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t: f64,
        x: &[f64],
        t_stop: f64,
    ) -> Result<Segment, SimError> {
        let c = core;
        let mut nonfinite_tries = 0u32;
        loop {
            if c.stats.steps + c.stats.rejected_steps >= c.cfg.max_steps {
                return Err(SimError::TooManySteps {
                    time: t,
                    max_steps: c.cfg.max_steps,
                });
            }
            let mut h = self.h.min(c.cfg.h_max);
            let landing = t + h >= t_stop - 0.01 * h;
            // Guard samples keep the spacing of the step the controller chose: a step cut
            // short to land on a time event (every step of a sampled controller) gets
            // proportionally fewer interior points, not the same number crammed closer.
            let h_chosen = h;
            if landing {
                h = t_stop - t;
            }
            self.samples_now = interior_samples(c.cfg.guard_samples, h, h_chosen);
            let h_min = 16.0 * f64::EPSILON * t.abs().max(1.0);
            if h < h_min && !landing {
                return Err(SimError::StepSizeUnderflow { time: t, h });
            }
            let (err, evals) = {
                let model = &*c.model;
                let mode = &*c.mode;
                let sliding = c.sliding.as_ref();
                let (fp, fm) = (&mut c.fp, &mut c.fm);
                let mut f = |tt: f64, y: &[f64], dy: &mut [f64]| {
                    phase_rhs(model, mode, sliding, fp, fm, tt, y, dy)
                };
                self.stepper.attempt(&mut f, t, x, h, scale(c.cfg))
            };
            c.stats.rhs_evals += evals * c.rhs_cost();
            let (accepted, h_next) = self.ctl.next(err, h);
            let finite = self.stepper.y_new().iter().all(|v| v.is_finite());
            if !finite {
                nonfinite_tries += 1;
                c.stats.rejected_steps += 1;
                if nonfinite_tries >= 8 {
                    let (i, v) = self
                        .stepper
                        .y_new()
                        .iter()
                        .enumerate()
                        .find(|(_, v)| !v.is_finite())
                        .map(|(i, v)| (i, *v))
                        .unwrap();
                    return Err(SimError::NonFiniteState {
                        time: t + h,
                        component: i,
                        value: v,
                    });
                }
                self.h = h * c.cfg.fac_min;
                continue;
            }
            nonfinite_tries = 0;
            if !accepted {
                c.stats.rejected_steps += 1;
                self.h = h_next;
                continue;
            }
            let t1 = if landing { t_stop } else { t + h };
            c.stats.steps += 1;
            let need_dense = !c.active.is_empty() || c.wants_steps;
            if need_dense {
                self.stepper.fill_dense(&mut self.dense, t, x, t1 - t);
            }
            self.h_next = h_next;
            return Ok(Segment { t1, landing });
        }
    }

    /// Samples the guards over the accepted step `[t0, t1]` and brackets every crossing.
    fn locate<O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
        t0: f64,
        t1: f64,
    ) -> Result<(), SimError> {
        let c = core;
        let m = self.samples_now;
        let na = c.active.len();
        self.samples[..na].copy_from_slice(&c.g_now);
        // No guard reads the quadratures (the contract of `quadrature_start`): the samples
        // interpolate the components before them only.
        let q = c.model.quadrature_start();
        let mut xk = std::mem::take(&mut c.xs);
        for k in 1..=m + 1 {
            let tk = sample_time(t0, t1, m, k);
            if k == m + 1 {
                xk.copy_from_slice(self.stepper.y_new());
            } else {
                self.dense.eval_head(tk, &mut xk[..q]);
            }
            c.eval_all(tk, &xk, &mut self.samples[k * na..(k + 1) * na]);
        }
        c.xs = xk;
        let changes = &mut self.changes;
        sign_changes(&c.active, &self.samples, m, &mut self.done, changes);
        c.crossings.clear();
        for &(j, k) in changes.iter() {
            let (ta, tb) = (sample_time(t0, t1, m, k - 1), sample_time(t0, t1, m, k));
            let (ga, gb) = (self.samples[(k - 1) * na + j], self.samples[k * na + j]);
            let tol = c.cfg.event_tolerance(tb);
            let mut xk = std::mem::take(&mut c.xs);
            let max_iter = c.cfg.max_root_iterations;
            let dense = &self.dense;
            let result = illinois(
                |tau| {
                    dense.eval_head(tau, &mut xk[..q]);
                    c.eval_slot(j, tau, &xk)
                },
                ta,
                ga,
                tb,
                gb,
                tol,
                max_iter,
            );
            c.xs = xk;
            match result {
                Ok(b) => {
                    c.stats.root_iterations += u64::from(b.iterations);
                    c.crossings.push(Crossing {
                        active: j,
                        t: b.hi,
                        g_before: ga,
                    });
                }
                Err(b) => {
                    return Err(SimError::RootNotConverged {
                        surface: c.active[j].name.to_string(),
                        time: b.lo,
                        iterations: b.iterations,
                        width: b.hi - b.lo,
                    });
                }
            }
        }
        Ok(())
    }

    fn state_at<O: Observer<M>>(&mut self, _core: &mut Core<'_, M, O>, t: f64, out: &mut [f64]) {
        self.dense.eval(t, out);
    }

    fn cut<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t: f64, x: &mut [f64]) {
        self.dense.eval(t, &mut core.xs);
        x.copy_from_slice(&core.xs);
        self.end_pieces(core, t, x);
    }

    fn accept<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t1: f64, x: &mut [f64]) {
        self.stepper.accept(x);
        if self.pieces.active() {
            self.end_pieces(core, t1, x);
            // The last stage was computed on the step mode's branch.
            self.stepper.invalidate();
        }
        let m = self.samples_now;
        let na = core.active.len();
        if na > 0 {
            core.g_now
                .copy_from_slice(&self.samples[(m + 1) * na..(m + 2) * na]);
        }
        self.h = self.h_next;
    }

    fn kink<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t: f64, xq: &mut [f64]) {
        core.stats.rhs_evals += self.pieces.close(&*core.model, &self.dense, &*core.mode, t);
        self.dense.eval(t, xq);
        self.pieces.apply(xq);
    }

    fn abandon_kinks(&mut self) {
        self.pieces.finish();
    }

    fn on_step<O: Observer<M>>(&mut self, core: &mut Core<'_, M, O>, t0: f64, t1: f64) {
        if !core.wants_steps {
            return;
        }
        let view = StepView {
            model: &*core.model,
            dense: &self.dense,
            t0,
            t1,
            mode: &*core.mode,
            sliding: core.sliding.as_ref(),
        };
        core.obs.on_step(&view);
    }
}

#[cfg(test)]
mod tests {
    use super::interior_samples;

    #[test]
    fn shortened_steps_keep_the_chosen_sample_spacing() {
        // Unshortened (or stretched by the 1 % landing slack): all of them.
        assert_eq!(interior_samples(4, 0.1, 0.1), 4);
        assert_eq!(interior_samples(4, 0.101, 0.1), 4);
        // A tenth of the chosen step: one interior point, 0.005 apart against 0.02.
        assert_eq!(interior_samples(4, 0.01, 0.1), 1);
        // Half: two, 0.0167 apart against 0.02.
        assert_eq!(interior_samples(4, 0.05, 0.1), 2);
        assert_eq!(interior_samples(0, 0.01, 0.1), 0);
        for (m, h, chosen) in [(4, 0.013, 0.1), (7, 0.3, 1.0), (64, 1e-3, 2.0)] {
            let k = interior_samples(m, h, chosen);
            assert!(
                h / (k + 1) as f64 <= chosen / (m + 1) as f64 + 1e-15,
                "{m} {h} {chosen}"
            );
        }
    }
}
