//! Recording a planar run: trajectory rows on the output grid (from each step's interpolant),
//! one event row per thruster switching and per reach crossing.

use std::fmt::Write as _;

use oosim_hybrid::{EventKind, EventRecord, HybridModel, Observer, StepView};
use oosim_plants::planar::{THETA, X, Y};

use super::build::PlanarLoop;
use super::model::{PlanarGuard, PlanarMode};
use crate::run::csv_number as num;

/// The rows of a planar run, as CSV text, and what the summary needs from the events.
pub(super) struct PlanarRecorder {
    pub(super) trajectory: String,
    pub(super) events: String,
    pub(super) firings: Vec<Vec<u64>>,
    pub(super) reach_events: u64,
    /// Per robot with a wheel (robot order): the largest `|h|` (N m s) seen at a step's end,
    /// a step's midpoint or an event.
    pub(super) peak_wheel_momentum: Vec<f64>,
    /// Per robot with a wheel: the times it became full.
    pub(super) wheel_full_events: Vec<u64>,
    step: f64,
    next_k: u64,
    duration: f64,
    buf: Vec<f64>,
}

/// The wrench columns of `trajectory.csv`, one set per allocation group after its prefix
/// ([`group_prefix`]): the thrust wrench the controller commands `cj = (Fx, Fy, T)` and the
/// summed wrench of the subset the allocation chose (N, N, N m; `T` counter-clockwise
/// positive). A robot's own allocation (`robot<j>_`) is in the robot's frame, `T` about its
/// centre of mass; the on-off PD baseline's single allocation over every robot's thrusters
/// (`assembly_`) is in the locked assembly's body frame, `T` about its combined centre of
/// mass. Their difference is the allocation's error.
pub const WRENCH_COLUMNS: [&str; 6] = [
    "cmd_fx", "cmd_fy", "cmd_tz", "alloc_fx", "alloc_fy", "alloc_tz",
];

/// The wheel columns of `trajectory.csv` per robot with a wheel (`robot<j>_` before each):
/// its momentum relative to the robot `h` (N m s) and the wheel torque `tau_w = h'` (N m; the
/// robot feels `-tau_w`).
pub const WHEEL_COLUMNS: [&str; 2] = ["wheel_momentum", "wheel_torque"];

/// The prefix of allocation group `members`' wrench columns: `robot<j>` (1-based) when every
/// member is robot `j`'s thruster, `assembly` otherwise.
fn group_prefix(members: &[(usize, usize)]) -> String {
    match members.first() {
        Some(&(j, _)) if members.iter().all(|m| m.0 == j) => format!("robot{}", j + 1),
        _ => "assembly".to_owned(),
    }
}

/// `robot<j>.thruster<k>` with 1-based indices of the robot and of the thruster in its list.
pub(super) fn actuator(j: usize, k: usize) -> String {
    format!("robot{}.thruster{}", j + 1, k + 1)
}

impl PlanarRecorder {
    /// Writes both headers: the trajectory has every body's pose and rate (`body_*`,
    /// `robot<j>_*`), every allocation group's commanded and allocated thrust wrench
    /// (`robot<j>_cmd_*`, `robot<j>_alloc_*` or `assembly_*`, see [`WRENCH_COLUMNS`]) and the state (1 firing,
    /// 0 not) of every enabled thruster.
    pub(super) fn new(model: &PlanarLoop, step: f64, duration: f64) -> Self {
        let mut trajectory = String::from("t");
        let names = ["x", "y", "theta", "vx", "vy", "omega"];
        for b in 0..=model.plant().robot_count() {
            let prefix = if b == 0 {
                "body".to_owned()
            } else {
                format!("robot{b}")
            };
            for n in names {
                let _ = write!(trajectory, ",{prefix}_{n}");
            }
        }
        for (j, _, _) in model.plant().wheels() {
            for n in WHEEL_COLUMNS {
                let _ = write!(trajectory, ",robot{}_{n}", j + 1);
            }
        }
        for members in model.allocation_groups() {
            let prefix = group_prefix(members);
            for n in WRENCH_COLUMNS {
                let _ = write!(trajectory, ",{prefix}_{n}");
            }
        }
        for (j, on) in model.enabled().iter().enumerate() {
            for &k in on {
                let _ = write!(trajectory, ",{}", actuator(j, k));
            }
        }
        trajectory.push('\n');
        Self {
            trajectory,
            events: "t,kind,actuator,value,body_x,body_y,body_theta\n".to_owned(),
            firings: model.enabled().iter().map(|on| vec![0; on.len()]).collect(),
            reach_events: 0,
            peak_wheel_momentum: vec![0.0; model.plant().wheel_count()],
            wheel_full_events: vec![0; model.plant().wheel_count()],
            step,
            next_k: 0,
            duration,
            buf: vec![0.0; model.dim()],
        }
    }

    fn row(&mut self, model: &PlanarLoop, t: f64, x: &[f64], mode: &PlanarMode) {
        let _ = write!(self.trajectory, "{}", num(t));
        let plant = model.plant();
        for v in &x[..plant.rigid_dim()] {
            let _ = write!(self.trajectory, ",{}", num(*v));
        }
        let signals = model.signals(t, x, mode);
        for (j, _, i) in plant.wheels() {
            let tau = signals.inputs[j].wheel_torque;
            let _ = write!(self.trajectory, ",{},{}", num(x[i]), num(tau));
        }
        for g in 0..model.allocation_groups().len() {
            let command = signals.group_commands[g];
            // The subset the allocation chose (what its valves are commanded to); a valve's
            // lag or minimum on-time can make the delivered wrench differ for a while.
            let allocated = model.allocations[g].wrench(mode.subsets[g]);
            for v in command.iter().chain(&allocated) {
                let _ = write!(self.trajectory, ",{}", num(*v));
            }
        }
        for valve in mode.valves.iter().flatten() {
            let _ = write!(self.trajectory, ",{}", u8::from(valve.is_firing()));
        }
        self.trajectory.push('\n');
    }

    fn event(&mut self, t: f64, kind: &str, actuator: &str, value: f64, x: &[f64]) {
        let _ = writeln!(
            self.events,
            "{},{kind},{actuator},{},{},{},{}",
            num(t),
            num(value),
            num(x[X]),
            num(x[Y]),
            num(x[THETA])
        );
    }

    /// The grid time of sample `k` (s).
    fn grid(&self, k: u64) -> f64 {
        (k as f64 * self.step).min(self.duration)
    }

    /// Raises the wheels' peak momenta to those of the state `x`.
    fn wheel_peaks(&mut self, model: &PlanarLoop, x: &[f64]) {
        for (peak, (_, _, i)) in self
            .peak_wheel_momentum
            .iter_mut()
            .zip(model.plant().wheels())
        {
            *peak = peak.max(x[i].abs());
        }
    }
}

impl Observer<PlanarLoop> for PlanarRecorder {
    fn on_step(&mut self, s: &StepView<'_, PlanarLoop>) {
        let mut buf = std::mem::take(&mut self.buf);
        if !self.peak_wheel_momentum.is_empty() {
            for t in [0.5 * (s.t0() + s.t1()), s.t1()] {
                s.state_at(t, &mut buf);
                self.wheel_peaks(s.model(), &buf);
            }
        }
        while self.grid(self.next_k) <= s.t1() && self.grid(self.next_k) >= s.t0() {
            let t = self.grid(self.next_k);
            s.state_at(t, &mut buf);
            self.row(s.model(), t, &buf, s.mode());
            self.next_k += 1;
            if t >= self.duration {
                self.next_k = u64::MAX / 2;
                break;
            }
        }
        self.buf = buf;
    }

    fn on_event(&mut self, e: &EventRecord<'_, PlanarLoop>) {
        let model = e.model;
        if e.kind == EventKind::Initial && self.next_k == 0 {
            self.row(model, e.t, e.x_after, e.mode_after);
            self.next_k = 1;
        }
        for (j, (before, after)) in e
            .mode_before
            .valves
            .iter()
            .zip(&e.mode_after.valves)
            .enumerate()
        {
            for (k, (b, a)) in before.iter().zip(after).enumerate() {
                if b.is_firing() != a.is_firing() {
                    let name = actuator(j, model.enabled()[j][k]);
                    let (kind, value) = if a.is_firing() {
                        self.firings[j][k] += 1;
                        ("thruster_on", a.config().force)
                    } else {
                        ("thruster_off", 0.0)
                    };
                    self.event(e.t, kind, &name, value, e.x_after);
                }
            }
        }
        self.wheel_peaks(model, e.x_after);
        // A wheel becomes full or free at its own guards and after any switch (docs/planar.md).
        let plant = model.plant();
        for (w, (j, _, i)) in plant.wheels().enumerate() {
            let (before, after) = (e.mode_before.wheels_full[j], e.mode_after.wheels_full[j]);
            if before != after {
                let full = after != 0;
                if full {
                    self.wheel_full_events[w] += 1;
                }
                let kind = if full { "wheel_full" } else { "wheel_free" };
                let name = format!("robot{}.wheel", j + 1);
                self.event(e.t, kind, &name, e.x_after[i], e.x_after);
            }
        }
        if let EventKind::Guard { guard, .. } = e.kind {
            if let PlanarGuard::Reach(j) = model.guard_ids()[guard] {
                self.reach_events += 1;
                let lever = plant.grasp_lever(e.x_after, j);
                let d = lever[0].hypot(lever[1]);
                self.event(e.t, "reach", &format!("robot{}", j + 1), d, e.x_after);
            }
        }
    }
}
