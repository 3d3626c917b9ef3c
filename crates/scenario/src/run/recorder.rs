//! The observer of a scenario run: classifies events, samples the trajectory on its grid and
//! keeps the extrema, feeding a [`Sink`].

use std::io;
use std::time::{Duration, Instant};

use oosim_hybrid::{EventKind, EventRecord, Observer, Outcome, StepView};

use super::metrics::Metrics;
use super::rows::{classify_rows, EventRow, EventRowKind, TrajectoryRow};
use crate::assemble::{ClosedLoop, GuardId, LoopMode};

/// Where the rows of a run go.
pub trait Sink {
    /// A trajectory row (grid point or one side of an event).
    fn trajectory(&mut self, row: &TrajectoryRow) -> io::Result<()>;
    /// An event row.
    fn event(&mut self, row: &EventRow) -> io::Result<()>;
    /// Whether the sink keeps rows at all; `false` spares building them (default: `true`).
    fn keeps_rows(&self) -> bool {
        true
    }
    /// Whether the run should stop now (checked after every accepted step; default: never).
    /// A sink with a wall-clock limit says yes once it has passed.
    fn should_stop(&self) -> bool {
        false
    }
    /// Why [`Sink::should_stop`] said yes: the run is then a failure with this message.
    fn stop_reason(&self) -> Option<String> {
        None
    }
}

/// Keeps every row in memory (for reports and tests).
#[derive(Debug, Default, Clone)]
pub struct MemorySink {
    /// Trajectory rows in time order.
    pub trajectory: Vec<TrajectoryRow>,
    /// Event rows in time order.
    pub events: Vec<EventRow>,
}

impl Sink for MemorySink {
    fn trajectory(&mut self, row: &TrajectoryRow) -> io::Result<()> {
        self.trajectory.push(row.clone());
        Ok(())
    }
    fn event(&mut self, row: &EventRow) -> io::Result<()> {
        self.events.push(row.clone());
        Ok(())
    }
}

/// Discards rows (sweeps keep the summary only).
#[derive(Debug, Default, Clone, Copy)]
pub struct NullSink;

impl Sink for NullSink {
    fn trajectory(&mut self, _row: &TrajectoryRow) -> io::Result<()> {
        Ok(())
    }
    fn event(&mut self, _row: &EventRow) -> io::Result<()> {
        Ok(())
    }
    fn keeps_rows(&self) -> bool {
        false
    }
}

/// Extrema and counters gathered from events.
#[derive(Debug, Clone, Default)]
pub(crate) struct Extrema {
    pub max_abs_e0: f64,
    pub d_min: [f64; 2],
    pub d_max: [f64; 2],
    pub firings: [u64; 2],
    pub sliding_phases: u64,
    pub sliding_time: f64,
    pub sliding_since: Option<f64>,
    pub reach_violations: u64,
    /// The first reach violation: time (s), which distance, its value (m).
    pub first_violation: Option<(f64, &'static str, f64)>,
    pub last_e0: f64,
    /// The contacts' figures (runs with stops).
    pub contacts: super::summary::ContactSummary,
    /// Since when each arm is locked, or out of contact (s).
    pub locked_since: [Option<f64>; 2],
    pub open_since: [Option<f64>; 2],
}

impl Extrema {
    /// Folds one contact row in (`k`: the arm).
    fn contact_row(&mut self, r: &EventRow) {
        let k = usize::from(r.actuator == "arm2");
        let c = &mut self.contacts;
        match r.kind {
            EventRowKind::Impact => {
                c.impacts[k] += 1;
                c.largest_impact_impulse = c.largest_impact_impulse.max(r.value);
            }
            EventRowKind::Accumulation => c.accumulations[k] += 1,
            EventRowKind::StopLocked => self.locked_since[k] = Some(r.t),
            EventRowKind::StopReleased => {
                if let Some(t0) = self.locked_since[k].take() {
                    c.time_locked[k] += r.t - t0;
                }
            }
            EventRowKind::ContactLost => {
                c.contact_losses[k] += 1;
                self.open_since[k] = Some(r.t);
            }
            EventRowKind::ContactMade => {
                if let Some(t0) = self.open_since[k].take() {
                    c.time_out_of_contact[k] += r.t - t0;
                }
            }
            _ => {}
        }
    }

    /// Closes the open lock and out-of-contact intervals at the end `t` (s).
    fn close_contacts(&mut self, t: f64) {
        for k in 0..2 {
            if let Some(t0) = self.locked_since[k].take() {
                self.contacts.time_locked[k] += t - t0;
            }
            if let Some(t0) = self.open_since[k].take() {
                self.contacts.time_out_of_contact[k] += t - t0;
            }
        }
    }
}

/// The kinetic energy (J) of the plant state `x` (absolute, m/s).
fn kinetic_energy(model: &ClosedLoop, x: &[f64]) -> f64 {
    match model.plant() {
        crate::assemble::Plant::FreeFlyers(p) => {
            let m = p.masses();
            0.5 * (m[0] * x[1] * x[1] + m[1] * x[3] * x[3] + m[2] * x[5] * x[5])
        }
        crate::assemble::Plant::Rigid(_) => 0.0,
    }
}

/// The run's observer.
pub(crate) struct Recorder<'s, S: Sink> {
    sink: &'s mut S,
    /// Output grid step (s); 0 for events only.
    step: f64,
    next_grid: u64,
    duration: f64,
    rows: Vec<EventRow>,
    pub extrema: Extrema,
    /// Buffer for the state at grid points, reused from step to step.
    grid_x: Vec<f64>,
    /// The last event row written, for the message of a run that fails after it.
    pub last_event: Option<EventRow>,
    pub io_error: Option<io::Error>,
    /// Time spent in the sink (writing), subtracted from the solver's wall time.
    pub sink_time: Duration,
    /// The metrics people report, located on every step and event.
    pub metrics: Metrics,
}

impl<'s, S: Sink> Recorder<'s, S> {
    pub fn new(sink: &'s mut S, step: f64, duration: f64, metrics: Metrics) -> Self {
        Self {
            sink,
            step,
            next_grid: 0,
            duration,
            rows: Vec::new(),
            extrema: Extrema {
                d_min: [f64::INFINITY; 2],
                d_max: [f64::NEG_INFINITY; 2],
                ..Extrema::default()
            },
            grid_x: Vec::new(),
            last_event: None,
            io_error: None,
            sink_time: Duration::ZERO,
            metrics,
        }
    }

    /// Why the sink stopped the run, if it did.
    pub fn stop_reason(&self) -> Option<String> {
        self.sink.stop_reason()
    }

    fn note(&mut self, r: io::Result<()>) {
        if let Err(e) = r {
            self.io_error.get_or_insert(e);
        }
    }

    fn write_row(
        &mut self,
        model: &ClosedLoop,
        t: f64,
        x: &[f64],
        mode: &LoopMode,
        sliding: Option<(f64, &LoopMode, &LoopMode)>,
    ) {
        let start = Instant::now();
        let row = TrajectoryRow {
            t,
            state: model.plant_state(t, x, mode),
            signals: model.signals(t, x, mode, sliding),
        };
        let r = self.sink.trajectory(&row);
        self.note(r);
        self.sink_time += start.elapsed();
    }

    /// Folds the state at an instant into the extrema.
    fn observe_point(&mut self, model: &ClosedLoop, t: f64, x: &[f64], mode: &LoopMode) {
        let s = model.signals(t, x, mode, None);
        let ex = &mut self.extrema;
        ex.max_abs_e0 = ex.max_abs_e0.max(s.e0.abs());
        ex.last_e0 = s.e0;
        if model.reach().is_some() {
            for k in 0..2 {
                ex.d_min[k] = ex.d_min[k].min(s.distances[k]);
                ex.d_max[k] = ex.d_max[k].max(s.distances[k]);
            }
        }
    }

    fn grid_time(&self, k: u64) -> f64 {
        k as f64 * self.step
    }
}

impl<S: Sink> Observer<ClosedLoop> for Recorder<'_, S> {
    fn wants_steps(&self) -> bool {
        // The metrics locate their roots on every step's continuous extension.
        true
    }

    fn on_step(&mut self, step: &StepView<'_, ClosedLoop>) {
        self.metrics.on_step(step);
        if self.step <= 0.0 {
            return;
        }
        let model = step.model();
        let mut x = std::mem::take(&mut self.grid_x);
        x.resize(step.dense().dim(), 0.0);
        loop {
            let tg = self.grid_time(self.next_grid);
            // A grid index at u64::MAX (only for unvalidated scenarios: validation bounds
            // duration / step) or a failed write end the sampling of this step.
            if tg > step.t1()
                || tg > self.duration
                || self.next_grid == u64::MAX
                || self.io_error.is_some()
            {
                break;
            }
            if tg >= step.t0() {
                step.state_at(tg, &mut x);
                let sliding = step.sliding().map(|(_, plus, minus)| {
                    (
                        step.sliding_fraction(tg, &x).unwrap_or(f64::NAN),
                        plus,
                        minus,
                    )
                });
                self.write_row(model, tg, &x, step.mode(), sliding);
            }
            self.next_grid += 1;
        }
        self.grid_x = x;
    }

    fn on_event(&mut self, e: &EventRecord<'_, ClosedLoop>) {
        self.metrics.on_event(e);
        let model = e.model;
        match e.kind {
            EventKind::Guard { guard, .. } => match model.guard_id(guard) {
                GuardId::BodyErrorExtremum | GuardId::RelativeVelocitySign(_) => {
                    self.observe_point(model, e.t, e.x_after, e.mode_after);
                    return;
                }
                _ => {}
            },
            EventKind::Initial => {
                self.observe_point(model, e.t, e.x_after, e.mode_after);
                if self.step > 0.0 {
                    // The grid starts at t0 with the initial (post-Initial) state.
                    self.write_row(model, e.t, e.x_after, e.mode_after, None);
                    self.next_grid = 1;
                }
            }
            EventKind::SlidingStart { .. } => {
                self.extrema.sliding_phases += 1;
                self.extrema.sliding_since = Some(e.t);
            }
            EventKind::SlidingEnd { .. } => {
                if let Some(t0) = self.extrema.sliding_since.take() {
                    self.extrema.sliding_time += e.t - t0;
                }
            }
            _ => {}
        }
        let mut rows = std::mem::take(&mut self.rows);
        rows.clear();
        let keeps = self.sink.keeps_rows();
        classify_rows(e, &mut rows, keeps);
        if !rows.is_empty() {
            if rows.iter().any(|r| r.kind == EventRowKind::Impact) {
                let before = model.plant_state(e.t, e.x_before, e.mode_before);
                let after = model.plant_state(e.t, e.x_after, e.mode_after);
                self.extrema.contacts.impact_energy_dissipated +=
                    kinetic_energy(model, &before) - kinetic_energy(model, &after);
            }
            for r in &rows {
                self.extrema.contact_row(r);
                match r.kind {
                    EventRowKind::ThrusterOn => {
                        let k = usize::from(r.actuator == "thruster2");
                        self.extrema.firings[k] += 1;
                    }
                    EventRowKind::ReachViolation => {
                        self.extrema.reach_violations += 1;
                        self.extrema
                            .first_violation
                            .get_or_insert((r.t, r.actuator, r.value));
                    }
                    _ => {}
                }
                if keeps {
                    let start = Instant::now();
                    let res = self.sink.event(r);
                    self.note(res);
                    self.sink_time += start.elapsed();
                }
            }
            if let Some(r) = rows.last() {
                match &mut self.last_event {
                    // Reuse the state buffer: no allocation per event on long runs.
                    Some(last) => last.clone_from(r),
                    None => self.last_event = Some(r.clone()),
                }
            }
            if self.step > 0.0 && e.kind != EventKind::Initial {
                self.write_row(model, e.t, e.x_before, e.mode_before, None);
                self.write_row(model, e.t, e.x_after, e.mode_after, None);
            }
        }
        self.rows = rows;
    }

    fn on_end(&mut self, outcome: &Outcome, x: &[f64], mode: &LoopMode) {
        // The model is not handed to on_end; the caller folds the final point in.
        let _ = (outcome, x, mode);
        if let Some(t0) = self.extrema.sliding_since.take() {
            self.extrema.sliding_time += outcome.t - t0;
        }
        self.extrema.close_contacts(outcome.t);
    }

    fn should_stop(&self) -> bool {
        self.io_error.is_some() || self.sink.should_stop()
    }
}
