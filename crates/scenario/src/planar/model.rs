//! The planar closed loop as a hybrid system: flow, guards, reset map, time events.

use oosim_controllers::planar::RobotCommand;
use oosim_controllers::Thruster;
use oosim_hybrid::{Direction, GuardKind, GuardSpec, HybridModel, Jump, JumpAction, SlidingPolicy};
use oosim_plants::planar::{
    block, dot, norm, rotate, spin, RobotInput, MAX_ROBOTS, OMEGA, THETA, VX, VY, X, Y,
};
use oosim_plants::Desired;

use super::build::{Law, PlanarLoop};
use super::wheels::UNLOAD_MARGIN;

const TIME_EPS: f64 = 4.0 * f64::EPSILON;

/// What each guard of the planar loop watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanarGuard {
    /// Allocation group `g`'s margin (N^2; group `j` is robot `j` except under the PD
    /// baseline's single allocation, [`PlanarLoop::allocation_groups`]): falls through zero
    /// where the thrust command leaves the region of command space in which the current
    /// subset is chosen (a jump). Each group has two slots (`0`, `1`) watching the same
    /// margin, of which one is active at a time. Where a valve of the group has a minimum
    /// on-time they alternate at every change of subset, so the guard watching the new
    /// subset's margin is not the one that just fired: the integrator keeps a guard that
    /// just fired falling disarmed on its surface, and the new margin may start falling at
    /// once (a valve held on by its minimum on-time ends the hold where the command is
    /// already past the turn-on boundary). An ideal group stays on slot 0, where the sliding
    /// check finds it.
    Allocation(usize, u8),
    /// Robot `j`'s manipulator power `P_j` (W): a kink of `max(P_j, 0)`.
    ManipulatorPower(usize),
    /// `force_limit - |fj|` (N) of robot `j`'s commanded manipulator force: a kink.
    ForceLimit(usize),
    /// `torque_limit - |tauj|` (N m) of robot `j`'s commanded manipulator torque: a kink.
    TorqueLimit(usize),
    /// The power of robot `j`'s `k`-th enabled thruster while it fires (W; `1` while it
    /// does not): a kink of the work integrand `|p|`.
    ThrusterPower(usize, usize),
    /// `reach - |pj - rj|` (m) of robot `j`: observed (an event where the grasp leaves reach).
    Reach(usize),
    /// `L - |Tc|` (N m) of robot `j`'s torque command against its wheel's torque limit: a
    /// kink (the wheel's share saturates).
    WheelTorqueLimit(usize),
    /// `H - |h|` (N m s) of robot `j`'s wheel momentum against its momentum limit, watched
    /// while the wheel is not full: a jump (falling) that makes it full.
    WheelFull(usize),
    /// `d - s (Tc - Tt)` (N m), watched while robot `j`'s wheel is full on side `s`, with `Tc`
    /// the torque command of the grasp split with that wheel free, `Tt` the firing thrusters'
    /// torque and `d` a margin of 1% of the torque limit: a jump (falling) where the free
    /// wheel would unload, and is free again.
    WheelUnloads(usize),
}

impl PlanarGuard {
    /// The guard's short name in events and diagnostics.
    pub fn name(&self) -> &'static str {
        match self {
            PlanarGuard::Allocation(..) => "allocation",
            PlanarGuard::ManipulatorPower(_) => "manipulator_power",
            PlanarGuard::ForceLimit(_) => "force_limit",
            PlanarGuard::TorqueLimit(_) => "torque_limit",
            PlanarGuard::ThrusterPower(..) => "thruster_power",
            PlanarGuard::Reach(_) => "reach",
            PlanarGuard::WheelTorqueLimit(_) => "wheel_torque_limit",
            PlanarGuard::WheelFull(_) => "wheel_full",
            PlanarGuard::WheelUnloads(_) => "wheel_unloads",
        }
    }
}

/// The discrete state of the planar loop.
#[derive(Debug, Clone)]
pub struct PlanarMode {
    /// Per allocation group: the subset of its thrusters the allocation commands (bit `i` =
    /// the group's `i`-th thruster; for a robot's group, its enabled thruster `i`).
    pub subsets: Vec<u16>,
    /// Per allocation group: which of its two guard slots watches the margin (0 or 1; see
    /// [`PlanarGuard::Allocation`]).
    pub slots: Vec<u8>,
    /// Per allocation group without a minimum on-time: whether its guard watches the
    /// negated margin, rising, rather than the margin, falling. It flips at every change of
    /// subset, so that the guard is one signed switching function on both sides of the
    /// surface just crossed (see [`PlanarGuard::Allocation`]).
    pub flipped: Vec<bool>,
    /// Per robot: one valve per enabled thruster, commanded 1 or 0 by the allocation.
    pub valves: Vec<Vec<Thruster>>,
    /// The next reference corner (s) of any axis; the references are evaluated from the left
    /// there.
    pub segment_end: f64,
    /// Per robot: `0` if it has no wheel or its wheel is free, `+1` (`-1`) while its wheel is
    /// full at `+H` (`-H`) and may only unload (docs/planar.md, "Reaction wheels").
    pub wheels_full: Vec<i8>,
}

/// The controller's commands and what the actuators deliver, at one point.
pub(super) struct Signals {
    pub(super) commands: [RobotCommand; MAX_ROBOTS],
    pub(super) inputs: [RobotInput; MAX_ROBOTS],
    pub(super) desired: [Desired; 3],
    /// Per allocation group: its command `(Fx, Fy, T)` (N, N, N m) in the frame its
    /// allocation's wrenches are given in (for a robot with a wheel, `T` is the part of its
    /// torque command the wheel does not give).
    pub(super) group_commands: [[f64; 3]; MAX_ROBOTS],
}

impl PlanarLoop {
    fn piece_time(t: f64, mode: &PlanarMode) -> f64 {
        if t >= mode.segment_end {
            mode.segment_end.next_down()
        } else {
            t
        }
    }

    /// The body's desired motion on each axis (m or rad, and rates) for the reference piece
    /// the mode is on.
    pub(super) fn desired(&self, t: f64, mode: &PlanarMode) -> [Desired; 3] {
        let tp = Self::piece_time(t, mode);
        [0, 1, 2].map(|a| self.references[a].desired(tp))
    }

    fn next_corner(&self, t: f64) -> f64 {
        self.references
            .iter()
            .filter_map(|r| r.next_breakpoint(t))
            .fold(f64::INFINITY, f64::min)
    }

    /// Commands and delivered wrenches at `(t, z)` in `mode`.
    pub(super) fn signals(&self, t: f64, z: &[f64], mode: &PlanarMode) -> Signals {
        let desired = self.desired(t, mode);
        let n = self.plant.robot_count();
        let mut commands = [RobotCommand::default(); MAX_ROBOTS];
        let mut group_commands = [[0.0; 3]; MAX_ROBOTS];
        match &self.law {
            Law::Backstepping(c) => {
                let free = |j: usize| mode.wheels_full[j] == 0;
                c.output_with_wheels(&self.plant, z, &desired, free, &mut commands[..n]);
                for (j, (g, c)) in group_commands.iter_mut().zip(&commands[..n]).enumerate() {
                    *g = c.thrust;
                    // The wheel takes the torque it can; the thrusters get the rest.
                    if let Some((law, h)) = self.wheel(j, z) {
                        g[2] = law.allocated(c.thrust[2], h, mode.wheels_full[j] != 0);
                    }
                }
            }
            Law::Pd(p) => {
                let w = p.law.command(z, &desired);
                match &p.share {
                    None => group_commands[0] = w,
                    Some(share) => {
                        for j in 0..n {
                            group_commands[j] = share.share(j, w);
                            commands[j].thrust = group_commands[j];
                        }
                    }
                }
            }
        }
        let mut inputs = [RobotInput::default(); MAX_ROBOTS];
        for j in 0..n {
            let r = &self.plant.robots[j];
            let c = &commands[j];
            let f = c.grasp_force;
            let magnitude = norm(f);
            let scale = if magnitude > r.force_limit {
                r.force_limit / magnitude
            } else {
                1.0
            };
            let torque = r.torque_limit.map_or(0.0, |l| c.grasp_torque.clamp(-l, l));
            let mut w = [0.0; 3];
            for (m, valve) in self.mounts[j].iter().zip(&mode.valves[j]) {
                if valve.is_firing() {
                    let mw = m.wrench();
                    for a in 0..3 {
                        w[a] += mw[a];
                    }
                }
            }
            // The wheel makes up what the firing thrusters' torque leaves of the command.
            let wheel = self.wheel(j, z).map_or(0.0, |(law, h)| {
                let tau_w = -law.torque(c.thrust[2], w[2], mode.wheels_full[j] != 0);
                // A free wheel past its limit gives no torque that loads it further: the
                // bound holds even where the integrator missed the `wheel_full` crossing
                // (the next jump then makes it full).
                let past = self.plant.robots[j]
                    .wheel
                    .and_then(|w| w.momentum_limit)
                    .is_some_and(|limit| h.abs() > limit && tau_w * h > 0.0);
                if past {
                    0.0
                } else {
                    tau_w
                }
            });
            inputs[j] = RobotInput {
                thrust: [w[0], w[1]],
                torque: w[2],
                grasp_force: [scale * f[0], scale * f[1]],
                grasp_torque: torque,
                wheel_torque: wheel,
            };
        }
        Signals {
            commands,
            inputs,
            desired,
            group_commands,
        }
    }

    /// The power (W) of robot `j`'s `k`-th enabled thruster when open:
    /// `R(theta_j) F d . (v_j + omega_j x R(theta_j) rho_k)`.
    fn thruster_power(&self, z: &[f64], j: usize, k: usize) -> f64 {
        let b = block(j + 1);
        let m = &self.mounts[j][k];
        let th = z[b + THETA];
        let force = rotate(th, [m.force * m.direction[0], m.force * m.direction[1]]);
        let arm = rotate(th, m.position);
        let v = spin(z[b + OMEGA], arm);
        dot(force, [z[b + VX] + v[0], z[b + VY] + v[1]])
    }

    fn guard_value(&self, i: usize, z: &[f64], mode: &PlanarMode, s: &Signals) -> f64 {
        match self.guards[i] {
            PlanarGuard::Allocation(g, _) => {
                let margin = self.allocations[g].margin(mode.subsets[g], s.group_commands[g]);
                if mode.flipped[g] {
                    -margin
                } else {
                    margin
                }
            }
            PlanarGuard::ManipulatorPower(j) => {
                let u = &s.inputs[j];
                self.plant
                    .manipulator_power(z, j, u.grasp_force, u.grasp_torque)
            }
            PlanarGuard::ForceLimit(j) => {
                self.plant.robots[j].force_limit - norm(s.commands[j].grasp_force)
            }
            PlanarGuard::TorqueLimit(j) => {
                self.plant.robots[j].torque_limit.unwrap_or(f64::INFINITY)
                    - s.commands[j].grasp_torque.abs()
            }
            PlanarGuard::ThrusterPower(j, k) => {
                if mode.valves[j][k].is_firing() {
                    self.thruster_power(z, j, k)
                } else {
                    1.0
                }
            }
            PlanarGuard::Reach(j) => {
                self.plant.robots[j].reach - norm(self.plant.grasp_lever(z, j))
            }
            PlanarGuard::WheelTorqueLimit(j) => self.wheel_laws[j].map_or(f64::INFINITY, |w| {
                w.torque_limit - (s.commands[j].thrust[2] - s.inputs[j].torque).abs()
            }),
            PlanarGuard::WheelFull(j) => {
                let limit = self.plant.robots[j].wheel.and_then(|w| w.momentum_limit);
                match (limit, self.wheel(j, z)) {
                    (Some(limit), Some((_, h))) => limit - h.abs(),
                    _ => f64::INFINITY,
                }
            }
            PlanarGuard::WheelUnloads(j) => self.wheel_laws[j].map_or(f64::INFINITY, |w| {
                let u = self.free_wheel_command(z, mode, &s.desired, j) - s.inputs[j].torque;
                UNLOAD_MARGIN * w.torque_limit - f64::from(mode.wheels_full[j]) * u
            }),
        }
    }

    /// Sets group `g`'s subset to `mask` and commands its valves accordingly at `t`.
    fn command(&self, t: f64, g: usize, mask: u16, mode: &mut PlanarMode) {
        if mask != mode.subsets[g] {
            if self.holds_on(g) {
                mode.slots[g] ^= 1;
            } else {
                mode.flipped[g] = !mode.flipped[g];
            }
        }
        mode.subsets[g] = mask;
        for (i, &(j, k)) in self.groups[g].iter().enumerate() {
            let on = mask >> i & 1 == 1;
            let valve = &mut mode.valves[j][k];
            if on != valve.is_commanded_on() {
                valve.reevaluate(t, f64::from(u8::from(on)));
            }
        }
    }

    /// Whether a valve of group `g` has a minimum on-time: its guard slots alternate (an
    /// ideal group keeps slot 0, so that the integrator's sliding check, which looks at the
    /// guard that fired in the new mode, sees the surface).
    fn holds_on(&self, g: usize) -> bool {
        self.groups[g]
            .iter()
            .any(|&(j, k)| self.valve_configs[j][k].min_on_time > 0.0)
    }

    /// Whether the allocation commands robot `j`'s enabled thruster `k` on in `mode`.
    fn commanded(&self, mode: &PlanarMode, j: usize, k: usize) -> bool {
        self.groups
            .iter()
            .zip(&mode.subsets)
            .find_map(|(members, mask)| {
                members
                    .iter()
                    .position(|&m| m == (j, k))
                    .map(|i| mask >> i & 1 == 1)
            })
            .unwrap_or(false)
    }

    /// Every group's allocation decided anew from its command (at `t = 0` and at corners,
    /// where the commands jump with the reference's acceleration).
    pub(super) fn reallocate(&self, t: f64, z: &[f64], mode: &mut PlanarMode) {
        for g in 0..self.groups.len() {
            self.reallocate_group(t, z, g, mode);
        }
    }

    /// Group `g`'s allocation decided anew from its command (also where a wheel becomes full
    /// and the torque it gave jumps to the thrusters).
    pub(super) fn reallocate_group(&self, t: f64, z: &[f64], g: usize, mode: &mut PlanarMode) {
        let s = self.signals(t, z, mode);
        let mask = self.allocations[g].choose(mode.subsets[g], s.group_commands[g]);
        self.command(t, g, mask, mode);
    }
}

impl HybridModel for PlanarLoop {
    type Mode = PlanarMode;

    fn dim(&self) -> usize {
        self.plant.dim() + self.quadrature_count()
    }

    fn quadrature_start(&self) -> usize {
        self.plant.dim()
    }

    fn flow(&self, t: f64, z: &[f64], mode: &PlanarMode, dx: &mut [f64]) {
        let s = self.signals(t, z, mode);
        let n = self.plant.robot_count();
        match &self.law {
            Law::Backstepping(_) => self.plant.flow(z, &s.inputs[..n], dx),
            Law::Pd(p) => p.assembly.flow(z, &s.inputs[..n], dx),
        }
        let mut work = 0.0;
        let mut energy = 0.0;
        let mut recuperated = 0.0;
        for j in 0..n {
            for (k, valve) in mode.valves[j].iter().enumerate() {
                let q = self.impulse_index(j, k);
                let on = valve.is_firing();
                dx[q] = if on { self.mounts[j][k].force } else { 0.0 };
                dx[q + 1] = f64::from(u8::from(on));
                if on {
                    work += self.thruster_power(z, j, k).abs();
                }
            }
            let u = &s.inputs[j];
            let p = self
                .plant
                .manipulator_power(z, j, u.grasp_force, u.grasp_torque);
            energy += p.max(0.0);
            recuperated += p;
        }
        let q = self.work_index();
        let d = &s.desired;
        let (ex, ey, eth) = (
            z[X] - d[0].position,
            z[Y] - d[1].position,
            z[THETA] - d[2].position,
        );
        dx[q] = work;
        dx[q + 1] = energy;
        dx[q + 2] = recuperated;
        dx[q + 3] = ex * ex + ey * ey;
        dx[q + 4] = eth * eth;
    }

    fn guard_count(&self) -> usize {
        self.guards.len()
    }

    fn guard_spec(&self, i: usize, mode: &PlanarMode) -> Option<GuardSpec> {
        let id = self.guards[i];
        let name = id.name();
        Some(match id {
            PlanarGuard::Allocation(g, slot) => {
                if mode.slots[g] != slot {
                    return None;
                }
                let direction = if mode.flipped[g] {
                    Direction::Rising
                } else {
                    Direction::Falling
                };
                let spec = GuardSpec::new(name, direction, GuardKind::Jump);
                // A valve with a minimum on-time holds its force whatever the command does.
                if self.groups[g]
                    .iter()
                    .any(|&(j, k)| mode.valves[j][k].config().min_on_time > 0.0)
                {
                    spec.with_sliding(SlidingPolicy::Never)
                } else {
                    spec
                }
            }
            PlanarGuard::ManipulatorPower(_)
            | PlanarGuard::ForceLimit(_)
            | PlanarGuard::TorqueLimit(_)
            | PlanarGuard::ThrusterPower(..) => {
                GuardSpec::new(name, Direction::Either, GuardKind::Kink)
            }
            PlanarGuard::Reach(_) => GuardSpec::new(name, Direction::Either, GuardKind::Observe),
            PlanarGuard::WheelTorqueLimit(_) => {
                GuardSpec::new(name, Direction::Either, GuardKind::Kink)
            }
            PlanarGuard::WheelFull(j) => {
                if mode.wheels_full[j] != 0 {
                    return None;
                }
                GuardSpec::new(name, Direction::Falling, GuardKind::Jump)
                    .with_sliding(SlidingPolicy::Never)
            }
            PlanarGuard::WheelUnloads(j) => {
                if mode.wheels_full[j] == 0 {
                    return None;
                }
                GuardSpec::new(name, Direction::Falling, GuardKind::Jump)
                    .with_sliding(SlidingPolicy::Never)
            }
        })
    }

    fn guard(&self, i: usize, t: f64, z: &[f64], mode: &PlanarMode) -> f64 {
        let s = self.signals(t, z, mode);
        self.guard_value(i, z, mode, &s)
    }

    fn guards(&self, which: &[usize], t: f64, z: &[f64], mode: &PlanarMode, out: &mut [f64]) {
        let s = self.signals(t, z, mode);
        for (o, &i) in out.iter_mut().zip(which) {
            *o = self.guard_value(i, z, mode, &s);
        }
    }

    fn jump(&mut self, cause: Jump, t: f64, z: &mut [f64], mode: &mut PlanarMode) -> JumpAction {
        match cause {
            Jump::Initial => {
                mode.segment_end = self.next_corner(t);
                self.reallocate(t, z, mode);
            }
            Jump::Guard(i) => {
                if let PlanarGuard::Allocation(g, _) = self.guards[i] {
                    // The competitor that reached the current subset takes over.
                    let s = self.signals(t, z, mode);
                    if let Some(c) =
                        self.allocations[g].competitor(mode.subsets[g], s.group_commands[g])
                    {
                        self.command(t, g, c.mask, mode);
                    }
                }
            }
            Jump::Time => {
                let tiny = TIME_EPS * t.abs().max(1.0);
                let corner = t + tiny >= mode.segment_end;
                if corner {
                    mode.segment_end = self.next_corner(t);
                }
                for j in 0..self.plant.robot_count() {
                    for k in 0..mode.valves[j].len() {
                        let on = self.commanded(mode, j, k);
                        mode.valves[j][k].on_time(t, f64::from(u8::from(on)));
                    }
                }
                if corner {
                    self.reallocate(t, z, mode);
                }
            }
        }
        // A wheel becomes full or free where its momentum and the robot's need say so: at its
        // own guards, and after any switch that changes the thrusters' torque.
        let fired = match cause {
            Jump::Guard(i) => Some(self.guards[i]),
            Jump::Initial | Jump::Time => None,
        };
        for j in 0..self.plant.robot_count() {
            self.settle_wheel(t, z, j, mode, fired);
        }
        JumpAction::Continue
    }

    fn next_time_event(&self, t: f64, mode: &PlanarMode) -> Option<f64> {
        let mut next = if mode.segment_end >= t {
            mode.segment_end
        } else {
            f64::INFINITY
        };
        for valve in mode.valves.iter().flatten() {
            if let Some(te) = valve.next_time_event(t) {
                next = next.min(te);
            }
        }
        (next.is_finite() && next >= t).then_some(next)
    }
}
