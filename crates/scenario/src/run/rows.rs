//! The rows a run produces: events and trajectory samples.

use oosim_hybrid::{EventKind, EventRecord};

use crate::assemble::{ClosedLoop, GuardId, LoopMode};

/// What an event row is about (the `kind` column of `events.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventRowKind {
    /// A thruster starts delivering force.
    ThrusterOn,
    /// A thruster stops delivering force.
    ThrusterOff,
    /// A valve is commanded on, its force following later (lag).
    CommandOn,
    /// A valve is commanded off, its force following later (lag or minimum on-time).
    CommandOff,
    /// A turn-off command deferred to the end of the minimum on-time.
    CommandDeferred,
    /// A sliding mode starts on a thruster's switching surface (`value`: duty fraction).
    SlidingStart,
    /// A sliding mode ends (`value`: duty fraction at the exit).
    SlidingEnd,
    /// A controller sample (sampled control).
    Sample,
    /// A corner of the reference (its acceleration jumps).
    ReferenceBreakpoint,
    /// A robot-body distance leaves `(0, reach)` (`value`: the distance, m).
    ReachViolation,
    /// A robot-body distance re-enters `(0, reach)`.
    ReachRestored,
    /// A manipulator reaches its force limit.
    ManipulatorSaturated,
    /// A manipulator leaves its force limit.
    ManipulatorUnsaturated,
    /// A robot hits its stop (`value`: the impulse on the robot, N s; `detail`: the closing
    /// speed, m/s).
    Impact,
    /// A chattering series summed in closed form (`value`: its accumulation time, s;
    /// `detail`: the impacts simulated one by one).
    Accumulation,
    /// Robot and body lock at a stop (`value`: the constraint force, N).
    StopLocked,
    /// The lock releases: its constraint force would change sign (`value`: the distance, m).
    StopReleased,
    /// A push contact opens at full extension (`value`: the distance, m).
    ContactLost,
    /// A push contact closes again at full extension (`value`: the distance, m; `detail`:
    /// the closing speed, m/s).
    ContactMade,
}

impl EventRowKind {
    /// Every kind, in the order docs/outputs.md lists them (the categories of the Python
    /// package's `kind` column, so that every run's `kind` has the same categories).
    pub const ALL: [EventRowKind; 19] = {
        use EventRowKind::*;
        [
            ThrusterOn,
            ThrusterOff,
            CommandOn,
            CommandOff,
            CommandDeferred,
            SlidingStart,
            SlidingEnd,
            Sample,
            ReferenceBreakpoint,
            ReachViolation,
            ReachRestored,
            ManipulatorSaturated,
            ManipulatorUnsaturated,
            Impact,
            Accumulation,
            StopLocked,
            StopReleased,
            ContactLost,
            ContactMade,
        ]
    };

    /// The name written in `events.csv`.
    pub fn name(self) -> &'static str {
        match self {
            EventRowKind::ThrusterOn => "thruster_on",
            EventRowKind::ThrusterOff => "thruster_off",
            EventRowKind::CommandOn => "command_on",
            EventRowKind::CommandOff => "command_off",
            EventRowKind::CommandDeferred => "command_off_deferred",
            EventRowKind::SlidingStart => "sliding_start",
            EventRowKind::SlidingEnd => "sliding_end",
            EventRowKind::Sample => "sample",
            EventRowKind::ReferenceBreakpoint => "reference_breakpoint",
            EventRowKind::ReachViolation => "reach_violation",
            EventRowKind::ReachRestored => "reach_restored",
            EventRowKind::ManipulatorSaturated => "manipulator_saturated",
            EventRowKind::ManipulatorUnsaturated => "manipulator_unsaturated",
            EventRowKind::Impact => "impact",
            EventRowKind::Accumulation => "accumulation",
            EventRowKind::StopLocked => "stop_locked",
            EventRowKind::StopReleased => "stop_released",
            EventRowKind::ContactLost => "contact_lost",
            EventRowKind::ContactMade => "contact_made",
        }
    }
}

/// One row of `events.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRow {
    /// Time (s).
    pub t: f64,
    /// What happened.
    pub kind: EventRowKind,
    /// `thruster1`, `thruster2`, `manipulator1`, `manipulator2`, `distance1`, `distance2` or
    /// empty.
    pub actuator: &'static str,
    /// Kind-specific value: the duty fraction for sliding, the distance (m) for reach events,
    /// the delivered force (N) for thruster events; NaN where none.
    pub value: f64,
    /// A second kind-specific value (the contact events' closing speed, m/s, or impact
    /// count); NaN where none. Written only for runs with stops.
    pub detail: f64,
    /// The state just after the event (plant components only, m and m/s).
    pub state: Vec<f64>,
}

/// One row of `trajectory.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryRow {
    /// Time (s).
    pub t: f64,
    /// Plant state (`x0, v0, x1, v1, x2, v2` or `x, v`; m, m/s).
    pub state: Vec<f64>,
    /// The derived signals.
    pub signals: crate::assemble::Signals,
}

const THRUSTERS: [&str; 2] = ["thruster1", "thruster2"];

/// Turns one integrator event into the rows it means (none for kinks and extrema).
pub fn classify(e: &EventRecord<'_, ClosedLoop>, out: &mut Vec<EventRow>) {
    classify_rows(e, out, true);
}

/// [`classify`], with the rows' `state` left empty unless `with_state` (a sink that keeps no
/// rows only needs their kinds, for the summary's counts).
pub fn classify_rows(e: &EventRecord<'_, ClosedLoop>, out: &mut Vec<EventRow>, with_state: bool) {
    let model = e.model;
    let row = |kind, actuator, value| EventRow {
        t: e.t,
        kind,
        actuator,
        value,
        detail: f64::NAN,
        state: if with_state {
            model.plant_state(e.t, e.x_after, e.mode_after)
        } else {
            Vec::new()
        },
    };
    match e.kind {
        EventKind::Initial => {
            valve_rows(e.mode_before, e.mode_after, &row, out, true);
            if model.contacts().is_some() {
                for k in 0..2 {
                    contact_rows(e, k, &row, out);
                }
            }
        }
        EventKind::SlidingStart {
            guard, fraction, ..
        } => {
            out.push(row(
                EventRowKind::SlidingStart,
                model.guard_id(guard).actuator(),
                fraction,
            ));
        }
        EventKind::SlidingEnd {
            guard, fraction, ..
        } => {
            out.push(row(
                EventRowKind::SlidingEnd,
                model.guard_id(guard).actuator(),
                fraction,
            ));
            valve_rows(e.mode_before, e.mode_after, &row, out, false);
        }
        EventKind::Guard { guard, .. } => match model.guard_id(guard) {
            GuardId::Thruster(_) => valve_rows(e.mode_before, e.mode_after, &row, out, false),
            GuardId::Reach(k) => {
                let dist = model.signals(e.t, e.x_after, e.mode_after, None).distances[k];
                // On the boundary the value itself is ambiguous: the motion decides.
                let rate = model.distance_rates(e.x_after)[k];
                let reach = model.reach().unwrap_or(f64::INFINITY);
                let inside = if dist < 0.5 * reach {
                    rate > 0.0
                } else {
                    rate < 0.0
                };
                let kind = if inside {
                    EventRowKind::ReachRestored
                } else {
                    EventRowKind::ReachViolation
                };
                out.push(row(kind, model.guard_id(guard).actuator(), dist));
            }
            GuardId::Stop(k) => contact_rows(e, k, &row, out),
            GuardId::Saturation(k) => {
                let kind = if e.mode_after.saturation[k] == 0 {
                    EventRowKind::ManipulatorUnsaturated
                } else {
                    EventRowKind::ManipulatorSaturated
                };
                out.push(row(kind, model.guard_id(guard).actuator(), f64::NAN));
            }
            _ => {}
        },
        EventKind::Time => {
            if e.mode_after.samples > e.mode_before.samples {
                out.push(row(EventRowKind::Sample, "", f64::NAN));
            }
            if e.mode_after.segment_end != e.mode_before.segment_end {
                out.push(row(EventRowKind::ReferenceBreakpoint, "", f64::NAN));
            }
            valve_rows(e.mode_before, e.mode_after, &row, out, false);
        }
        EventKind::Terminal { .. } => {}
    }
}

const ARMS: [&str; 2] = ["arm1", "arm2"];

/// Rows for what changed in arm `k`'s contact across the event: an impact (a jump of the
/// robot's velocity), an accumulation, a lock, a release, a contact lost or made.
fn contact_rows(
    e: &EventRecord<'_, ClosedLoop>,
    k: usize,
    row: &impl Fn(EventRowKind, &'static str, f64) -> EventRow,
    out: &mut Vec<EventRow>,
) {
    use crate::assemble::{ContactState, Plant};
    let model = e.model;
    let (before, after) = (e.mode_before.contact[k], e.mode_after.contact[k]);
    let name = ARMS[k];
    let v = if k == 0 {
        oosim_plants::free_flyers::V1
    } else {
        oosim_plants::free_flyers::V2
    };
    let distance = || model.signals(e.t, e.x_after, e.mode_after, None).distances[k];
    let closing = model.distance_rates(e.x_before)[k].abs();
    let jump = e.x_after[v] - e.x_before[v];
    if before == ContactState::Stroke && jump != 0.0 {
        let mass = match model.plant() {
            Plant::FreeFlyers(p) => p.robot_masses[k],
            Plant::Rigid(_) => f64::NAN,
        };
        out.push(EventRow {
            detail: closing,
            ..row(EventRowKind::Impact, name, mass * jump.abs())
        });
    }
    if let (None, Some(a)) = (e.mode_before.accumulation[k], e.mode_after.accumulation[k]) {
        out.push(EventRow {
            detail: a.impacts as f64,
            ..row(EventRowKind::Accumulation, name, a.t)
        });
    }
    match (before, after) {
        (b, a) if a.is_locked() && !b.is_locked() => {
            let lambda = model.constraint_signals(e.t, e.x_after, e.mode_after)[k];
            out.push(row(EventRowKind::StopLocked, name, lambda));
        }
        (b, ContactState::Stroke) if b.is_locked() => {
            out.push(row(EventRowKind::StopReleased, name, distance()));
        }
        (ContactState::Stroke, ContactState::Open) => {
            out.push(row(EventRowKind::ContactLost, name, distance()));
        }
        (ContactState::Open, ContactState::Stroke) => out.push(EventRow {
            detail: closing,
            ..row(EventRowKind::ContactMade, name, distance())
        }),
        _ => {}
    }
}

/// Rows for what changed in the valves between two modes.
fn valve_rows(
    before: &LoopMode,
    after: &LoopMode,
    row: &impl Fn(EventRowKind, &'static str, f64) -> EventRow,
    out: &mut Vec<EventRow>,
    initial: bool,
) {
    for (k, name) in THRUSTERS.iter().copied().enumerate() {
        let (b, a) = (&before.thrusters[k], &after.thrusters[k]);
        let fired = a.is_firing() && (initial || !b.is_firing());
        let stopped = !a.is_firing() && b.is_firing() && !initial;
        if fired {
            out.push(row(EventRowKind::ThrusterOn, name, a.delivered_force()));
        } else if stopped {
            out.push(row(EventRowKind::ThrusterOff, name, 0.0));
        }
        if fired || stopped {
            continue;
        }
        if a.is_commanded_on() && !b.is_commanded_on() {
            out.push(row(EventRowKind::CommandOn, name, a.delivered_force()));
        } else if !a.is_commanded_on() && b.is_commanded_on() {
            out.push(row(EventRowKind::CommandOff, name, a.delivered_force()));
        } else if a.off_deferred_to().is_some() && b.off_deferred_to().is_none() {
            out.push(row(
                EventRowKind::CommandDeferred,
                name,
                a.off_deferred_to().unwrap_or(f64::NAN),
            ));
        }
    }
}
