//! Roots located on an accepted step's continuous extension: the extrema of the body error
//! `e0` (zeros of `e0'`) and of the manipulator forces (zeros of `u'`), and the crossings of
//! the settling band `|e0| = band`.
//!
//! Each step is sampled at its ends and [`INTERIOR`] points between them for the body error
//! (as the integrator samples its guards), and at [`FORCE_INTERIOR`] for the forces (each
//! such sample costs a flow evaluation); a sign change of a rate between two samples brackets
//! an extremum,
//! which the Illinois root finder of the integrator narrows to the event tolerance. Between
//! two consecutive samples or extrema `e0` is monotone, so the set where `|e0| <= band` is an
//! interval there, and the band's last entry is one located root of `e0 -+ band`.

use oosim_hybrid::root::illinois;
use oosim_hybrid::{HybridModel, StepView};

use crate::assemble::{ClosedLoop, Law, LoopMode, Plant};

/// Interior samples of the body error per step (as the integrator's default
/// `guard_samples`).
const INTERIOR: usize = 4;

/// Interior samples of the manipulator forces per step (each costs a flow evaluation).
const FORCE_INTERIOR: usize = 1;

/// The body error's velocity `e0' = v0 - vd` below this (m/s) is rounding noise, not a sign
/// (as the integrator's own extremum guard reads it).
const RATE_NOISE: f64 = 1e-14;

/// What the scan has found so far.
#[derive(Debug, Clone, Default)]
pub(super) struct Scan {
    /// Largest and smallest `e0` (m) so far.
    pub e0_max: f64,
    pub e0_min: f64,
    /// `[max |u10|, max |u02|]` (N) so far.
    pub force_peak: [f64; 2],
    /// The time since which `|e0| <= band` without interruption (s), `None` while outside.
    pub settled_since: Option<f64>,
    /// Buffers for the state and two flows, reused from step to step.
    buffers: [Vec<f64>; 3],
    /// `[e0, e0']` (state slots 0 and 1) at the body error's samples of a step, where the
    /// continuous extension gives them at once ([`oosim_hybrid::ContinuousExtension::eval_head_uniform`]).
    grid: Vec<f64>,
}

/// One sample of a step: time (s), `e0` (m), `e0'` (m/s), forces `u` (N) and their rates
/// `u'` (N/s).
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    e0: f64,
    de0: f64,
    u: [f64; 2],
    du: [f64; 2],
}

/// Evaluates the continuous extension of one step.
struct Probe<'v, 's, 'a> {
    step: &'v StepView<'a, ClosedLoop>,
    x: &'s mut Vec<f64>,
    dz: &'s mut Vec<f64>,
    dm: &'s mut Vec<f64>,
    /// The manipulator forces move within the step (free flyers under continuous control;
    /// a sampled controller holds them, the rigid body has none).
    forces_move: bool,
    /// The forces where they do not move (N).
    held: [f64; 2],
}

impl Probe<'_, '_, '_> {
    /// The sample at `t` from `x = [e0, e0']` there (the forces held).
    fn gridded(&self, t: f64, x: &[f64]) -> Sample {
        Sample {
            t,
            e0: x[0],
            de0: x[1],
            u: self.held,
            du: [0.0; 2],
        }
    }

    /// The sample at `t`; the forces and their rates only `with_forces` (they cost a flow).
    fn at(&mut self, t: f64, with_forces: bool) -> Sample {
        let step = self.step;
        let model = step.model();
        // The plant state only: nothing here reads the quadratures (which stay as they are in
        // the buffer), and the exact engine would integrate them at every evaluation.
        let n = model.plant_dim();
        step.dense().eval_head(t, &mut self.x[..n]);
        let x = &*self.x;
        // Slots 0 and 1 hold e0 = x0 - xd and e0' = v0 - vd for both plants.
        let (e0, de0) = (x[0], x[1]);
        if !(self.forces_move && with_forces) {
            return Sample {
                t,
                e0,
                de0,
                u: self.held,
                du: [0.0; 2],
            };
        }
        let sliding = step
            .sliding()
            .map(|(_, plus, minus)| (step.sliding_fraction(t, x).unwrap_or(f64::NAN), plus, minus));
        let u = model.signals(t, x, step.mode(), sliding).manipulators;
        match sliding {
            Some((a, plus, minus)) => {
                model.flow(t, x, plus, self.dz);
                model.flow(t, x, minus, self.dm);
                for (p, m) in self.dz.iter_mut().zip(self.dm.iter()) {
                    *p = a * *p + (1.0 - a) * m;
                }
            }
            None => model.flow(t, x, step.mode(), self.dz),
        }
        let du = model.manipulator_force_rates(t, self.dz, step.mode());
        Sample { t, e0, de0, u, du }
    }
}

fn denoise(v: f64) -> f64 {
    if v.abs() <= RATE_NOISE {
        0.0
    } else {
        v
    }
}

/// Whether `a` and `b` have strict opposite signs.
fn changes(a: f64, b: f64) -> bool {
    a != 0.0 && b != 0.0 && (a < 0.0) != (b < 0.0)
}

impl Scan {
    /// The state at the start of the run: `e0` (m) at `t` (s).
    pub fn start(&mut self, t: f64, e0: f64, band: f64) {
        self.e0_max = e0;
        self.e0_min = e0;
        self.settled_since = (e0.abs() <= band).then_some(t);
    }

    /// Scans one accepted step (`tol`: the event tolerance, s).
    pub fn step(&mut self, step: &StepView<'_, ClosedLoop>, band: f64, tol: f64, max_iter: u32) {
        let (t0, t1) = (step.t0(), step.t1());
        if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
            return;
        }
        let n = step.dim();
        let [mut x, mut dz, mut dm] = std::mem::take(&mut self.buffers);
        for b in [&mut x, &mut dz, &mut dm] {
            b.resize(n, 0.0);
        }
        let model = step.model();
        let free_flyers = matches!(model.plant(), Plant::FreeFlyers(_));
        let mut probe = Probe {
            step,
            x: &mut x,
            dz: &mut dz,
            dm: &mut dm,
            forces_move: free_flyers && step.mode().held.is_none(),
            held: [0.0; 2],
        };
        let sample_time = |k: usize, m: usize| {
            if k == m + 1 {
                t1
            } else {
                t0 + (t1 - t0) * (k as f64) / ((m + 1) as f64)
            }
        };
        // Where the extension certifies that e0' keeps its sign over the step, e0 is monotone
        // there: its extrema are the ends, and the band needs no root unless e0 enters it
        // (then the samples below bracket the entry as without the certificate, so that the
        // located time is the same).
        let mut ends = [0.0; 4];
        let certified = step.dense().head_ends_if_root_free(t0, t1, 1, &mut ends)
            && !(ends[2].abs() <= band && ends[0].abs() > band);
        // The step's start is evaluated once: it serves the held forces, the force scan's
        // first sample and the body error's (each evaluation of the continuous extension
        // costs an expansion on the exact engine).
        let mut gridded = false;
        let mut prev = if probe.forces_move {
            // The forces, at the ends and the middle: an extremum between two samples is a
            // sign change of the rate.
            let mut prev = probe.at(t0, true);
            // The body error's scan reads the state only.
            let start = Sample {
                u: probe.held,
                du: [0.0; 2],
                ..prev
            };
            self.point(&prev);
            for k in 1..=FORCE_INTERIOR + 1 {
                let next = probe.at(sample_time(k, FORCE_INTERIOR), true);
                for f in 0..2 {
                    if changes(prev.du[f], next.du[f]) {
                        let r = illinois(
                            |tau| probe.at(tau, true).du[f],
                            prev.t,
                            prev.du[f],
                            next.t,
                            next.du[f],
                            tol,
                            max_iter,
                        );
                        let tau = r.map_or_else(|b| b.hi, |b| b.hi);
                        let s = probe.at(tau, true);
                        self.force_peak[f] = self.force_peak[f].max(s.u[f].abs());
                    }
                }
                self.point(&next);
                prev = next;
            }
            start
        } else {
            // The body error's samples read e0 and e0' only (slots 0 and 1).
            if !certified {
                self.grid.resize((INTERIOR + 2) * 2, 0.0);
                gridded = step
                    .dense()
                    .eval_head_uniform(t0, t1, INTERIOR, &mut self.grid);
            }
            let mut s = if certified {
                Sample {
                    t: t0,
                    e0: ends[0],
                    de0: ends[1],
                    u: [0.0; 2],
                    du: [0.0; 2],
                }
            } else {
                probe.at(t0, false)
            };
            if free_flyers && !self.held_within_peaks(model, step.mode()) {
                // Held forces are constant over the step (the state does not enter them).
                if certified {
                    probe.at(t0, false);
                }
                probe.held = model.signals(t0, probe.x, step.mode(), None).manipulators;
                s.u = probe.held;
            }
            s
        };
        self.point(&prev);
        if certified {
            let end = Sample {
                t: t1,
                e0: ends[2],
                de0: ends[3],
                u: probe.held,
                du: [0.0; 2],
            };
            self.monotone(&mut probe, &prev, &end, band, tol, max_iter);
            self.point(&end);
            self.buffers = [x, dz, dm];
            return;
        }
        // The body error, at the ends and INTERIOR points between them.
        for k in 1..=INTERIOR + 1 {
            let tk = sample_time(k, INTERIOR);
            let next = if gridded {
                probe.gridded(tk, &self.grid[2 * k..2 * k + 2])
            } else {
                probe.at(tk, false)
            };
            // An extremum of e0 between the samples splits the interval in two monotone
            // pieces.
            let (da, db) = (denoise(prev.de0), denoise(next.de0));
            if changes(da, db) {
                let r = illinois(
                    |tau| probe.at(tau, false).de0,
                    prev.t,
                    prev.de0,
                    next.t,
                    next.de0,
                    tol,
                    max_iter,
                );
                let tau = r.map_or_else(|b| b.hi, |b| b.hi);
                let mid = probe.at(tau, false);
                self.point(&mid);
                self.monotone(&mut probe, &prev, &mid, band, tol, max_iter);
                self.monotone(&mut probe, &mid, &next, band, tol, max_iter);
            } else {
                self.monotone(&mut probe, &prev, &next, band, tol, max_iter);
            }
            self.point(&next);
            prev = next;
        }
        self.buffers = [x, dz, dm];
    }

    /// Whether the forces held in `mode` cannot raise either force peak, so that the step
    /// need not evaluate them: a held manipulator force delivers `efficiency` times its held
    /// command on the linear branch, the limit on a saturated one, and zero on an open or
    /// non-pressing contact, so its magnitude is at most the first two (N). `false` without
    /// held commands.
    fn held_within_peaks(&self, model: &ClosedLoop, mode: &LoopMode) -> bool {
        let (Law::Backstepping { manipulators, .. }, Some(held)) = (model.law(), mode.held) else {
            return false;
        };
        (0..2).all(|k| {
            let m = &manipulators[k];
            let bound = match (mode.saturation[k], m.force_limit) {
                (s, Some(limit)) if s != 0 => limit,
                _ => (held.manipulators[k] * m.efficiency).abs(),
            };
            bound <= self.force_peak[k]
        })
    }

    /// Folds a sample into the extrema.
    fn point(&mut self, s: &Sample) {
        self.e0_max = self.e0_max.max(s.e0);
        self.e0_min = self.e0_min.min(s.e0);
        for f in 0..2 {
            self.force_peak[f] = self.force_peak[f].max(s.u[f].abs());
        }
    }

    /// The band on a piece `[a, b]` over which `e0` is monotone.
    fn monotone(
        &mut self,
        probe: &mut Probe<'_, '_, '_>,
        a: &Sample,
        b: &Sample,
        band: f64,
        tol: f64,
        max_iter: u32,
    ) {
        let inside = |e: f64| e.abs() <= band;
        if !inside(b.e0) {
            self.settled_since = None;
        } else if !inside(a.e0) {
            // Entering the band: through +band from above or -band from below.
            let level = if a.e0 > band { band } else { -band };
            let r = illinois(
                |tau| probe.at(tau, false).e0 - level,
                a.t,
                a.e0 - level,
                b.t,
                b.e0 - level,
                tol,
                max_iter,
            );
            self.settled_since = Some(r.map_or_else(|br| br.hi, |br| br.hi));
        } else if self.settled_since.is_none() {
            self.settled_since = Some(a.t);
        }
    }
}
