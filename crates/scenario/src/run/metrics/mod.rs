//! The metrics people report of a run (docs/outputs.md, "Metrics"): settling time and
//! overshoot of the body error, peak manipulator forces and time at the force limit, the
//! thrusters' opposing firing, and the impulse of the manoeuvre and of the hold.
//!
//! Everything is located in the event-driven sense, never read off the output grid, and
//! without adding guards (so the integrator's event sequence and every existing output are
//! those of a run without these figures): crossings of the settling band and extrema of the
//! body error and of the manipulator forces are roots located on each accepted step's
//! continuous extension ([`scan`]); times and impulses come from the event times of the
//! thruster and saturation switchings, and from the on-time and impulse quadratures while a
//! relay slides. [`Metrics`] is an observer of the closed loop; the run's recorder feeds it,
//! and tests can run it beside any other observer.

mod scan;

use oosim_controllers::Reference;
use oosim_hybrid::{EventKind, EventRecord, Observer, StepView};
use serde::Serialize;

use crate::assemble::{ClosedLoop, GuardId, LoopMode, Plant, Quadrature};

/// The settling band when the reference has a step: this fraction of it (2 %).
pub const BAND_FRACTION: f64 = 0.02;

/// The settling band when the reference has no step (a sine, or a hold where the body
/// starts): 1 cm, in m.
pub const BAND_WITHOUT_STEP: f64 = 0.01;

/// The figures of [`Metrics`], written into summary.json as one block of keys.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricFigures {
    /// The reference's step (m): its position where it comes to rest for good minus the body's
    /// initial position; `None` for a reference that never rests (a sine) or a zero step.
    pub reference_step: Option<f64>,
    /// The half-width of the settling band (m): `output.settling_band`, or its default.
    pub settling_band: f64,
    /// The last time (s) `|e0|` enters the band `[-band, band]` to stay inside it to the end;
    /// 0 if it never leaves; `None` if it is outside at the end.
    pub settling_time: Option<f64>,
    /// `max(0, max sign(step) e0)` (m): how far the body gets ahead of its reference in the
    /// direction of the step; `None` without a step.
    pub overshoot: Option<f64>,
    /// `overshoot / |step|` (dimensionless).
    pub overshoot_relative: Option<f64>,
    /// `[max |u10|, max |u02|]` of the delivered manipulator forces (N); absent for the rigid
    /// body.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_manipulator_force: Option<[f64; 2]>,
    /// Time each manipulator spent at its force limit (s); 0 without a limit; absent for the
    /// rigid body.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_at_force_limit: Option<[f64; 2]>,
    /// Time both thrusters delivered force at once (s; duty-weighted while one slides).
    pub opposing_firing_time: f64,
    /// The impulse both thrusters spent while opposing each other (N s).
    pub opposing_impulse: f64,
    /// Where the manoeuvre ends (s): the reference's last corner, 0 for a reference at rest
    /// from the start (a hold); `None` for one that never rests (a sine).
    pub manoeuvre_end: Option<f64>,
    /// Thruster impulse up to `manoeuvre_end` (N s); all of it for a sine.
    pub impulse_manoeuvre: f64,
    /// Thruster impulse after `manoeuvre_end` (N s); 0 for a sine.
    pub impulse_hold: f64,
}

/// The firing state between two events, for the opposing figures.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Firing {
    /// At most one thruster delivers force.
    Apart,
    /// Both deliver force (magnitudes `[|u1|, |u2|]`, N).
    Both([f64; 2]),
    /// Thruster `k` slides while the other delivers `force` (N): the opposing time is `k`'s
    /// on-time, read from its quadrature.
    Sliding {
        /// The sliding thruster.
        k: usize,
        /// The other thruster's delivered force magnitude (N).
        force: f64,
    },
}

/// An interval of constant [`Firing`] opened at `t` (s) with the on-time and impulse
/// quadratures `on`, `impulse` there.
#[derive(Debug, Clone, Copy)]
struct Open {
    t: f64,
    firing: Firing,
    on: [f64; 2],
    impulse: [f64; 2],
}

/// Accumulates the [`MetricFigures`] of one run of a closed loop.
#[derive(Debug, Clone)]
pub struct Metrics {
    /// `output.settling_band` (m), if given.
    band_given: Option<f64>,
    /// The time the reference rests from for good (s; `-inf` for a hold), `None` if never.
    rest_from: Option<f64>,
    step: Option<f64>,
    band: f64,
    /// Relative event tolerance and root iterations of the solver.
    event_rtol: f64,
    max_iter: u32,
    scan: scan::Scan,
    sat_since: [Option<f64>; 2],
    sat_time: [f64; 2],
    sliding: Option<usize>,
    open: Option<Open>,
    opposing_time: f64,
    opposing_impulse: f64,
    impulse_manoeuvre: Option<f64>,
    started: bool,
}

impl Metrics {
    /// The metrics of a run of `model`, with the settling band `band` (m; `None`: the default)
    /// and the solver's `event_rtol` and `max_root_iterations` for the located roots.
    pub fn new(model: &ClosedLoop, band: Option<f64>, event_rtol: f64, max_iter: u32) -> Self {
        Self {
            band_given: band,
            rest_from: rest_from(model.reference()),
            step: None,
            band: band.unwrap_or(BAND_WITHOUT_STEP),
            event_rtol,
            max_iter,
            scan: scan::Scan::default(),
            sat_since: [None; 2],
            sat_time: [0.0; 2],
            sliding: None,
            open: None,
            opposing_time: 0.0,
            opposing_impulse: 0.0,
            impulse_manoeuvre: None,
            started: false,
        }
    }

    /// The figures of the run that ended at `t_end` in state `x` (the integrated state, with
    /// its quadratures) and mode `mode`.
    pub fn figures(&self, model: &ClosedLoop, t_end: f64, x: &[f64]) -> MetricFigures {
        let q = quadratures(model, x);
        let mut opposing_time = self.opposing_time;
        let mut opposing_impulse = self.opposing_impulse;
        if let Some(open) = &self.open {
            let (dt, di) = closed(open, t_end, &q);
            opposing_time += dt;
            opposing_impulse += di;
        }
        let sat_time = std::array::from_fn(|k| {
            self.sat_time[k] + self.sat_since[k].map_or(0.0, |t0| (t_end - t0).max(0.0))
        });
        let total = q.impulse[0] + q.impulse[1];
        let impulse_manoeuvre = self.impulse_manoeuvre.unwrap_or(total);
        let free_flyers = matches!(model.plant(), Plant::FreeFlyers(_));
        let overshoot = self.step.map(|s| {
            let ahead = if s > 0.0 {
                self.scan.e0_max
            } else {
                -self.scan.e0_min
            };
            ahead.max(0.0)
        });
        MetricFigures {
            reference_step: self.step,
            settling_band: self.band,
            settling_time: self.scan.settled_since,
            overshoot,
            overshoot_relative: overshoot.zip(self.step).map(|(o, s)| o / s.abs()),
            peak_manipulator_force: free_flyers.then_some(self.scan.force_peak),
            time_at_force_limit: free_flyers.then_some(sat_time),
            opposing_firing_time: opposing_time,
            opposing_impulse,
            manoeuvre_end: self.rest_from.map(|t| t.max(0.0)),
            impulse_manoeuvre,
            impulse_hold: total - impulse_manoeuvre,
        }
    }

    /// The firing state after an event in `mode`.
    fn firing(&self, mode: &LoopMode) -> Firing {
        let on = [mode.thrusters[0].is_firing(), mode.thrusters[1].is_firing()];
        let force = mode.thrust().map(f64::abs);
        match self.sliding {
            Some(k) if on[1 - k] => Firing::Sliding {
                k,
                force: force[1 - k],
            },
            Some(_) => Firing::Apart,
            None if on[0] && on[1] => Firing::Both(force),
            None => Firing::Apart,
        }
    }

    /// At the first event: the body's initial position gives the step and the default band.
    fn start(&mut self, model: &ClosedLoop, e: &EventRecord<'_, ClosedLoop>) {
        self.started = true;
        let x0 = model.plant_state(e.t, e.x_after, e.mode_after)[0];
        self.step = self.rest_from.and_then(|t| {
            let s = model.reference().position(t.max(e.t)) - x0;
            (s != 0.0 && s.is_finite()).then_some(s)
        });
        self.band = self.band_given.unwrap_or_else(|| {
            self.step
                .map_or(BAND_WITHOUT_STEP, |s| BAND_FRACTION * s.abs())
        });
        let e0 = model.signals(e.t, e.x_after, e.mode_after, None).e0;
        self.scan.start(e.t, e0, self.band);
    }
}

/// The on-time and impulse quadratures of a state (zero where the plant has none).
struct Quads {
    on: [f64; 2],
    impulse: [f64; 2],
}

fn quadratures(model: &ClosedLoop, x: &[f64]) -> Quads {
    let q = |qq: Quadrature| model.quadrature_index(qq).map_or(0.0, |i| x[i]);
    Quads {
        on: [q(Quadrature::OnTime1), q(Quadrature::OnTime2)],
        impulse: [q(Quadrature::Impulse1), q(Quadrature::Impulse2)],
    }
}

/// The opposing time (s) and impulse (N s) of the interval `open` closed at `t` with the
/// quadratures `q`.
fn closed(open: &Open, t: f64, q: &Quads) -> (f64, f64) {
    match open.firing {
        Firing::Apart => (0.0, 0.0),
        Firing::Both(f) => {
            let dt = (t - open.t).max(0.0);
            (dt, dt * (f[0] + f[1]))
        }
        Firing::Sliding { k, force } => {
            let dt = (q.on[k] - open.on[k]).max(0.0);
            (dt, (q.impulse[k] - open.impulse[k]).max(0.0) + dt * force)
        }
    }
}

/// The time from which `r` rests for good (s): its last corner, `-inf` for a reference
/// without corners that is at rest (a hold); `None` if it never rests (a sine).
pub fn rest_from(r: &Reference) -> Option<f64> {
    // A reference with more corners than this is treated as never at rest.
    const MAX_CORNERS: usize = 1 << 20;
    let mut last = f64::NEG_INFINITY;
    for _ in 0..MAX_CORNERS {
        match r.next_breakpoint(last) {
            Some(c) if c > last => last = c,
            _ => {
                let probe = if last.is_finite() { last + 1.0 } else { 0.0 };
                let d = r.derivatives(probe);
                return (d[1] == 0.0 && d[2] == 0.0 && d[3] == 0.0).then_some(last);
            }
        }
    }
    None
}

impl Observer<ClosedLoop> for Metrics {
    fn on_step(&mut self, step: &StepView<'_, ClosedLoop>) {
        let tol = self.event_rtol * step.t1().abs().max(1.0);
        self.scan.step(step, self.band, tol, self.max_iter);
    }

    fn on_event(&mut self, e: &EventRecord<'_, ClosedLoop>) {
        let model = e.model;
        if !self.started {
            self.start(model, e);
        }
        // Time at the force limit: saturation branches change at located kink events (and
        // at the initial jump).
        for k in 0..2 {
            let now = e.mode_after.saturation[k] != 0;
            match (self.sat_since[k], now) {
                (Some(t0), false) => {
                    self.sat_time[k] += e.t - t0;
                    self.sat_since[k] = None;
                }
                (None, true) => self.sat_since[k] = Some(e.t),
                _ => {}
            }
        }
        // The manoeuvre's impulse: at the event of the last corner (a time event), or at the
        // initial event for a reference at rest from the start.
        if self.impulse_manoeuvre.is_none() {
            if let Some(t_rest) = self.rest_from {
                if e.t + self.event_rtol * e.t.abs().max(1.0) >= t_rest {
                    let q = quadratures(model, e.x_before);
                    self.impulse_manoeuvre = Some(q.impulse[0] + q.impulse[1]);
                }
            }
        }
        match e.kind {
            EventKind::SlidingStart { guard, .. } => {
                if let GuardId::Thruster(k) = model.guard_id(guard) {
                    self.sliding = Some(k);
                }
            }
            EventKind::SlidingEnd { .. } => self.sliding = None,
            _ => {}
        }
        let firing = self.firing(e.mode_after);
        if self.open.map(|o| o.firing) != Some(firing) {
            if let Some(open) = &self.open {
                let (dt, di) = closed(open, e.t, &quadratures(model, e.x_before));
                self.opposing_time += dt;
                self.opposing_impulse += di;
            }
            let q = quadratures(model, e.x_after);
            self.open = Some(Open {
                t: e.t,
                firing,
                on: q.on,
                impulse: q.impulse,
            });
        }
    }
}
