//! The closed loop as a hybrid system: flow, guards, reset map, time events.

use oosim_controllers::GuardDirection;
use oosim_hybrid::{Direction, GuardKind, GuardSpec, HybridModel, Jump, JumpAction, SlidingPolicy};
use oosim_plants::free_flyers::{V0, V1, V2, X0, X1, X2};
use oosim_plants::{Desired, Forces};

use super::{ClosedLoop, GuardId, Held, Law, LoopMode, Plant};

/// The signals a trajectory row shows at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Signals {
    /// Desired body position `xd` (m).
    pub x_des: f64,
    /// Body error `e0 = x0 - xd` (m).
    pub e0: f64,
    /// Robot-body distances `[d1, d2]` (m); NaN for the rigid body.
    pub distances: [f64; 2],
    /// Delivered thruster forces `[u1, u2]` (N); during sliding, the Filippov average.
    pub thrust: [f64; 2],
    /// Delivered manipulator forces `[u10, u02]` (N); zero for the rigid body.
    pub manipulators: [f64; 2],
}

const TIME_EPS: f64 = 4.0 * f64::EPSILON;

/// Rounding noise of a velocity (m/s): a body at rest under a reference that starts moving
/// has `v = w + vd` of the order of 1e-21 m/s, both terms integrated.
const VELOCITY_NOISE: f64 = 1e-14;

/// A velocity kink guard's value (m/s) with rounding noise shown as exactly zero: a body at
/// rest under a moving reference would otherwise cross its velocity kinks on noise at every
/// few steps (about 20 spurious events in the first 0.6 s of the PD trapezoid), and a jump
/// there would take the `|v|` branch from the noise. A guard at exactly zero is not armed
/// until it leaves zero, and its branch is decided by the look-ahead along the flow
/// ([`ClosedLoop::sign_ahead`]); a genuine crossing is located where it enters the band,
/// `VELOCITY_NOISE / |g'|` early (1e-13 s at 0.1 m/s^2, the event tolerance at 100 s).
#[inline]
fn denoise(g: f64) -> f64 {
    if g.abs() <= VELOCITY_NOISE {
        0.0
    } else {
        g
    }
}

impl ClosedLoop {
    /// `[xd, xd', xd'', xd''']` for the reference piece the mode is on: at the piece's end
    /// corner, its left limit (so a step ending on a corner integrates one smooth piece).
    #[inline]
    fn desired(&self, t: f64, mode: &LoopMode) -> [f64; 4] {
        let te = if t >= mode.segment_end {
            mode.segment_end.next_down()
        } else {
            t
        };
        self.reference.derivatives(te)
    }

    /// The absolute plant state (m, m/s) from the integrated one. The integrator carries
    /// positions and velocities relative to the reference, `z = x - xd`, `w = v - vd`: they
    /// stay of the order of the reach while the positions travel tens of metres, so the
    /// error control (relative to each component's size) holds the differences the controller
    /// acts on to the tolerance. Rigid body: the first two entries.
    #[inline]
    fn absolute(&self, z: &[f64], d: &[f64; 4]) -> [f64; 6] {
        match self.plant {
            Plant::FreeFlyers(_) => [
                z[X0] + d[0],
                z[V0] + d[1],
                z[X1] + d[0],
                z[V1] + d[1],
                z[X2] + d[0],
                z[V2] + d[1],
            ],
            Plant::Rigid(_) => [z[0] + d[0], z[1] + d[1], 0.0, 0.0, 0.0, 0.0],
        }
    }

    /// The absolute plant state (`x0, v0, x1, v1, x2, v2` or `x, v`; m, m/s) at time `t` from
    /// the integrated state `z` (what the integrator and observers see).
    pub fn plant_state(&self, t: f64, z: &[f64], mode: &LoopMode) -> Vec<f64> {
        let x = self.absolute(z, &self.desired(t, mode));
        x[..self.plant_dim()].to_vec()
    }

    /// The integrated state (relative to the reference, see [`ClosedLoop::plant_state`]) of the
    /// absolute plant state `x` at time `t`; quadrature components are copied.
    pub fn integrated_state(&self, t: f64, x: &[f64], mode: &LoopMode) -> Vec<f64> {
        let d = self.desired(t, mode);
        let mut z = x.to_vec();
        let n = self.plant_dim();
        for k in (0..n).step_by(2) {
            z[k] -= d[0];
            z[k + 1] -= d[1];
        }
        z
    }

    /// The controller: commanded manipulator forces `[u10, u02]` (N) and thrust commands
    /// `[c1, c2]` (N), from the state with the velocities replaced by `measured` if given.
    #[inline]
    fn control(&self, x: &[f64], measured: Option<[f64; 3]>, d: &[f64; 4]) -> ([f64; 2], [f64; 2]) {
        let desired = Desired {
            position: d[0],
            velocity: d[1],
            acceleration: d[2],
        };
        match (&self.plant, &self.law) {
            (
                Plant::FreeFlyers(p),
                Law::Backstepping {
                    controller,
                    estimates,
                    ..
                },
            ) => {
                let mut xs = [x[X0], x[V0], x[X1], x[V1], x[X2], x[V2]];
                if let Some(v) = measured {
                    (xs[V0], xs[V1], xs[V2]) = (v[0], v[1], v[2]);
                }
                let out = controller.output(estimates, &p.errors(&xs, &desired), d[2]);
                ([out.u10, out.u02], [out.c1, out.c2])
            }
            (Plant::Rigid(_), Law::Pd(pd)) => {
                let mut xs = [x[0], x[1]];
                if let Some(v) = measured {
                    xs[1] = v[0];
                }
                let [e, de] = oosim_controllers::OnOffPd::errors(&xs, &desired);
                let s = pd.switching(e, de);
                ([0.0; 2], [s, s])
            }
            _ => unreachable!(
                "the builder pairs backstepping with free flyers and PD with the rigid body"
            ),
        }
    }

    /// Commanded manipulator forces and thrust commands in effect: held, or computed now.
    #[inline]
    fn commands(&self, x: &[f64], mode: &LoopMode, d: &[f64; 4]) -> ([f64; 2], [f64; 2]) {
        match mode.held {
            Some(h) => (h.manipulators, h.commands),
            None => self.control(x, None, d),
        }
    }

    /// Delivered manipulator forces (N) on the mode's saturation branches.
    #[inline]
    fn delivered(&self, commanded: [f64; 2], mode: &LoopMode) -> [f64; 2] {
        match &self.law {
            Law::Backstepping { manipulators, .. } => {
                let mut u = [0.0; 2];
                for k in 0..2 {
                    let m = &manipulators[k];
                    u[k] = match (mode.saturation[k], m.force_limit) {
                        (1, Some(limit)) => limit,
                        (-1, Some(limit)) => -limit,
                        // The linear branch, continued past the limit until the kink guard fires.
                        _ => m.efficiency * commanded[k],
                    };
                }
                u
            }
            Law::Pd(_) => [0.0; 2],
        }
    }

    /// All four forces (N) acting at `(t, x)` in `mode`.
    #[inline]
    fn forces(&self, x: &[f64], mode: &LoopMode, d: &[f64; 4]) -> Forces {
        let [mut u1, mut u2] = mode.thrust();
        let [u10, u02] = match self.law {
            Law::Backstepping { .. } => {
                let (manipulators, thrust) = self.commands(x, mode, d);
                if self.proportional_thrusters {
                    [u1, u2] = thrust;
                }
                self.delivered(manipulators, mode)
            }
            Law::Pd(_) => {
                if self.proportional_thrusters {
                    [u1, u2] = [self.commands(x, mode, d).1[0], 0.0];
                }
                [0.0; 2]
            }
        };
        Forces { u1, u2, u10, u02 }
    }

    /// The time of controller sample `k` (s).
    fn sample_time(&self, k: u64) -> f64 {
        self.t0 + k as f64 * self.sample_period
    }

    /// Takes a controller sample at `t`: measures (with noise), computes, holds, and lets the
    /// valves decide on the held commands.
    fn sample(&mut self, t: f64, z: &[f64], mode: &mut LoopMode) {
        let d = self.desired(t, mode);
        let x = &self.absolute(z, &d);
        let plant = self.plant;
        let measured = self.noise.as_mut().map(|n| match plant {
            Plant::FreeFlyers(_) => n.measure([x[V0], x[V1], x[V2]]),
            Plant::Rigid(_) => n.measure([x[1], 0.0, 0.0]),
        });
        let (manipulators, commands) = self.control(x, measured, &d);
        mode.held = Some(Held {
            manipulators,
            commands,
        });
        mode.samples += 1;
        self.reevaluate_valves(t, commands, mode);
    }

    fn reevaluate_valves(&mut self, t: f64, c: [f64; 2], mode: &mut LoopMode) {
        for (valve, c) in mode.thrusters.iter_mut().zip(c) {
            valve.reevaluate(t, c);
        }
    }

    /// Sets the branch of every kink guard from the sign of its value, or of its rate along
    /// the flow where the value is exactly zero (so a kink guard that starts on its surface
    /// still integrates the right branch while it leaves it). Saturation first: the power
    /// depends on the delivered force.
    fn set_branches(&self, t: f64, x: &[f64], mode: &mut LoopMode) {
        for which in [&self.kinks.saturation, &self.kinks.others] {
            if which.is_empty() {
                continue;
            }
            let mut values = [0.0; 8];
            let values = &mut values[..which.len()];
            self.guards(which, t, x, mode, values);
            for (&i, &g) in which.iter().zip(values.iter()) {
                let positive = if g != 0.0 {
                    g > 0.0
                } else {
                    self.sign_ahead(i, t, x, mode)
                };
                self.set_branch(self.guards[i], positive, t, x, mode);
            }
        }
    }

    /// The sign guard `i` takes just after `(t, x)` where it is exactly zero: its value after a
    /// short second-order (Heun) step of 1e-4 s along the flow, which sees a zero of any
    /// order up to two (at a start on the reference both factors of a manipulator power vanish
    /// with zero rate, and only the curvature tells the branch).
    fn sign_ahead(&self, i: usize, t: f64, x: &[f64], mode: &LoopMode) -> bool {
        let n = x.len();
        let dt = 1e-4;
        let (mut f0, mut f1, mut x1) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.flow(t, x, mode, &mut f0);
        for k in 0..n {
            x1[k] = x[k] + dt * f0[k];
        }
        self.flow(t + dt, &x1, mode, &mut f1);
        for k in 0..n {
            x1[k] = x[k] + 0.5 * dt * (f0[k] + f1[k]);
        }
        self.guard(i, t + dt, &x1, mode) > 0.0
    }

    fn set_branch(&self, id: GuardId, positive: bool, t: f64, x: &[f64], mode: &mut LoopMode) {
        match id {
            GuardId::ForceSign(k) => mode.force_positive[k] = positive,
            GuardId::RelativeVelocitySign(k) => mode.relative_velocity_positive[k] = positive,
            GuardId::VelocityKink(k) => {
                mode.velocity_positive[k] = positive;
                if let Plant::Rigid(_) = self.plant {
                    mode.velocity_positive = [positive; 2];
                }
            }
            GuardId::Saturation(k) => {
                // The guard is the margin to the limit: positive inside.
                mode.saturation[k] = if positive {
                    0
                } else {
                    let d = self.desired(t, mode);
                    if self.commands(&self.absolute(x, &d), mode, &d).0[k] >= 0.0 {
                        1
                    } else {
                        -1
                    }
                };
            }
            _ => {}
        }
    }

    /// A finite-difference rate of guard `i` along `dx` (for guards whose rate only picks a
    /// branch; the thruster surfaces have exact rates).
    fn fd_rate(&self, i: usize, t: f64, x: &[f64], mode: &LoopMode, dx: &[f64]) -> f64 {
        let delta = 1e-6 * (1.0 + t.abs());
        let xp: Vec<f64> = x.iter().zip(dx).map(|(a, b)| a + delta * b).collect();
        let xm: Vec<f64> = x.iter().zip(dx).map(|(a, b)| a - delta * b).collect();
        (self.guard(i, t + delta, &xp, mode) - self.guard(i, t - delta, &xm, mode)) / (2.0 * delta)
    }

    /// The signals at `(t, x)`: reference, body error, distances, delivered forces. `sliding`
    /// gives the Filippov fraction and the two side modes while the run slides.
    pub fn signals(
        &self,
        t: f64,
        z: &[f64],
        mode: &LoopMode,
        sliding: Option<(f64, &LoopMode, &LoopMode)>,
    ) -> Signals {
        let d = self.desired(t, mode);
        let x = &self.absolute(z, &d);
        let f = self.forces(x, mode, &d);
        let thrust = match sliding {
            Some((a, plus, minus)) => {
                let (p, m) = (plus.thrust(), minus.thrust());
                [a * p[0] + (1.0 - a) * m[0], a * p[1] + (1.0 - a) * m[1]]
            }
            None => [f.u1, f.u2],
        };
        match self.plant {
            Plant::FreeFlyers(p) => Signals {
                x_des: d[0],
                e0: z[X0],
                distances: p.distances(x),
                thrust,
                manipulators: [f.u10, f.u02],
            },
            Plant::Rigid(_) => Signals {
                x_des: d[0],
                e0: z[0],
                distances: [f64::NAN; 2],
                thrust,
                manipulators: [0.0; 2],
            },
        }
    }
}

fn direction(d: GuardDirection) -> Direction {
    match d {
        GuardDirection::Rising => Direction::Rising,
        GuardDirection::Falling => Direction::Falling,
    }
}

impl HybridModel for ClosedLoop {
    type Mode = LoopMode;

    fn dim(&self) -> usize {
        self.plant_dim() + self.quadratures().len()
    }

    /// The quadratures follow the plant state; nothing reads them back.
    fn quadrature_start(&self) -> usize {
        self.plant_dim()
    }

    fn flow(&self, t: f64, z: &[f64], mode: &LoopMode, dx: &mut [f64]) {
        let d = self.desired(t, mode);
        let x = &self.absolute(z, &d);
        let f = self.forces(x, mode, &d);
        let (a1, a2) = (f.u1.abs(), f.u2.abs());
        let on = [
            f64::from(u8::from(mode.thrusters[0].is_firing())),
            f64::from(u8::from(mode.thrusters[1].is_firing())),
        ];
        let signed = |v: f64, positive: bool| if positive { v } else { -v };
        match self.plant {
            Plant::FreeFlyers(p) => {
                p.flow(x, &f, dx);
                // In the reference's frame: z' = v - vd, w' = a - ad.
                for (xi, vi) in [(X0, V0), (X1, V1), (X2, V2)] {
                    dx[xi] -= d[1];
                    dx[vi] -= d[2];
                }
                let q = oosim_plants::free_flyers::DIM;
                let e0 = z[X0];
                let [p1, p2] = p.manipulator_powers(x, &f);
                dx[q] = a1;
                dx[q + 1] = a2;
                dx[q + 2] = on[0];
                dx[q + 3] = on[1];
                dx[q + 4] = a1 * signed(x[V1], mode.velocity_positive[0])
                    + a2 * signed(x[V2], mode.velocity_positive[1]);
                dx[q + 5] = e0 * e0;
                dx[q + 6] = if mode.power_positive(0) { p1 } else { 0.0 }
                    + if mode.power_positive(1) { p2 } else { 0.0 };
                dx[q + 7] = p1 + p2;
            }
            Plant::Rigid(r) => {
                r.flow(x, f.u1, f.u2, dx);
                dx[0] -= d[1];
                dx[1] -= d[2];
                let q = oosim_plants::rigid_body::DIM;
                let e0 = z[0];
                let v = signed(x[1], mode.velocity_positive[0]);
                dx[q] = a1;
                dx[q + 1] = a2;
                dx[q + 2] = on[0];
                dx[q + 3] = on[1];
                dx[q + 4] = (a1 + a2) * v;
                dx[q + 5] = e0 * e0;
            }
        }
    }

    fn guard_count(&self) -> usize {
        self.guards.len()
    }

    fn guard_spec(&self, i: usize, mode: &LoopMode) -> Option<GuardSpec> {
        let id = self.guards[i];
        let name = id.name();
        Some(match id {
            GuardId::Thruster(_) if self.proportional_thrusters => return None,
            GuardId::Thruster(k) => {
                let valve = &mode.thrusters[k];
                let spec =
                    GuardSpec::new(name, direction(valve.guard_direction()), GuardKind::Jump);
                // A valve with a minimum on-time holds its force whatever the command does:
                // an immediate re-crossing is an ordinary (deferred) event, not chattering.
                if valve.config().min_on_time > 0.0 {
                    spec.with_sliding(SlidingPolicy::Never)
                } else {
                    spec
                }
            }
            // Kinks of the energy and work integrands only: the step goes on through them.
            GuardId::ForceSign(_) | GuardId::RelativeVelocitySign(_) | GuardId::VelocityKink(_) => {
                let kind = if self.cut_kinks {
                    GuardKind::Kink
                } else {
                    GuardKind::QuadratureKink
                };
                GuardSpec::new(name, Direction::Either, kind)
            }
            GuardId::Saturation(k) => {
                let dir = if mode.saturation[k] == 0 {
                    Direction::Falling
                } else {
                    Direction::Rising
                };
                GuardSpec::new(name, dir, GuardKind::Kink)
            }
            GuardId::BodyErrorExtremum | GuardId::Reach(_) => {
                GuardSpec::new(name, Direction::Either, GuardKind::Observe)
            }
        })
    }

    fn guard(&self, i: usize, t: f64, x: &[f64], mode: &LoopMode) -> f64 {
        let mut out = [0.0];
        self.guards(&[i], t, x, mode, &mut out);
        out[0]
    }

    fn guards(&self, which: &[usize], t: f64, z: &[f64], mode: &LoopMode, out: &mut [f64]) {
        // The reference, the controller's commands and the forces, once for all guards.
        let d = self.desired(t, mode);
        let x = &self.absolute(z, &d);
        let (manipulator_cmd, thrust_cmd) = self.commands(x, mode, &d);
        let u = self.delivered(manipulator_cmd, mode);
        let reach = self.reach().unwrap_or(f64::INFINITY);
        for (o, &i) in out.iter_mut().zip(which) {
            *o = match self.guards[i] {
                GuardId::Thruster(k) => mode.thrusters[k].guard(thrust_cmd[k]),
                GuardId::ForceSign(k) => u[k],
                GuardId::RelativeVelocitySign(0) => x[V1] - x[V0],
                GuardId::RelativeVelocitySign(_) => x[V2] - x[V0],
                GuardId::VelocityKink(k) => denoise(match self.plant {
                    Plant::FreeFlyers(_) => x[if k == 0 { V1 } else { V2 }],
                    Plant::Rigid(_) => x[1],
                }),
                GuardId::Saturation(k) => match &self.law {
                    Law::Backstepping { manipulators, .. } => manipulators[k]
                        .saturation_margin(manipulator_cmd[k])
                        .unwrap_or(1.0),
                    Law::Pd(_) => 1.0,
                },
                GuardId::BodyErrorExtremum => match self.plant {
                    Plant::FreeFlyers(_) => x[V0] - d[1],
                    Plant::Rigid(_) => x[1] - d[1],
                },
                GuardId::Reach(k) => {
                    let dist = if k == 0 { x[X0] - x[X1] } else { x[X2] - x[X0] };
                    dist * (reach - dist)
                }
            };
        }
    }

    fn guard_rate(&self, i: usize, t: f64, z: &[f64], mode: &LoopMode, dz: &[f64]) -> f64 {
        let GuardId::Thruster(k) = self.guards[i] else {
            return self.fd_rate(i, t, z, mode, dz);
        };
        // Sampled control has no thruster guards; these are continuous-time commands.
        let d = self.desired(t, mode);
        let x = &self.absolute(z, &d);
        let desired = Desired {
            position: d[0],
            velocity: d[1],
            acceleration: d[2],
        };
        let c_rate = match (&self.plant, &self.law) {
            (
                Plant::FreeFlyers(p),
                Law::Backstepping {
                    controller,
                    estimates,
                    ..
                },
            ) => {
                let err = p.errors(x, &desired);
                // e'' from the integrated rates: w' = a - ad, so ad cancels in the differences.
                let dde = [dz[V0], dz[V0] - dz[V1], dz[V2] - dz[V0]];
                let r = controller.output_rate(estimates, &err.de, &dde, d[3]);
                [r.c1, r.c2][k]
            }
            (Plant::Rigid(_), Law::Pd(pd)) => pd.switching_rate(d[1] - x[1], -dz[1]),
            _ => unreachable!(
                "the builder pairs backstepping with free flyers and PD with the rigid body"
            ),
        };
        mode.thrusters[k].guard_rate(c_rate)
    }

    fn jump(&mut self, cause: Jump, t: f64, x: &mut [f64], mode: &mut LoopMode) -> JumpAction {
        let sampled = self.sample_period > 0.0;
        match cause {
            Jump::Initial => {
                self.t0 = t;
                mode.segment_end = self.reference.next_breakpoint(t).unwrap_or(f64::INFINITY);
                if sampled {
                    self.sample(t, x, mode);
                } else {
                    let d = self.desired(t, mode);
                    let c = self.control(&self.absolute(x, &d), None, &d).1;
                    self.reevaluate_valves(t, c, mode);
                }
                self.set_branches(t, x, mode);
                JumpAction::Continue
            }
            Jump::Guard(i) => match self.guards[i] {
                GuardId::Thruster(k) => {
                    mode.thrusters[k].on_crossing(t);
                    // A thrust that starts from rest (v = 0 up to rounding: the velocity
                    // kink guards read exactly zero) decides the |v| branches now, by the
                    // look-ahead along the new flow; a branch left from before would
                    // integrate the work with the wrong sign until the next kink.
                    self.set_branches(t, x, mode);
                    JumpAction::Continue
                }
                id @ (GuardId::ForceSign(_)
                | GuardId::RelativeVelocitySign(_)
                | GuardId::VelocityKink(_)
                | GuardId::Saturation(_)) => {
                    let g = self.guard(i, t, x, mode);
                    let positive = if g != 0.0 {
                        g > 0.0
                    } else {
                        self.sign_ahead(i, t, x, mode)
                    };
                    self.set_branch(id, positive, t, x, mode);
                    JumpAction::Continue
                }
                _ => JumpAction::Continue,
            },
            Jump::Time => {
                let tiny = TIME_EPS * t.abs().max(1.0);
                let mut corner = false;
                if t + tiny >= mode.segment_end {
                    mode.segment_end = self.reference.next_breakpoint(t).unwrap_or(f64::INFINITY);
                    corner = true;
                }
                if sampled && t + tiny >= self.sample_time(mode.samples) {
                    self.sample(t, x, mode);
                }
                let d = self.desired(t, mode);
                let c = self.commands(&self.absolute(x, &d), mode, &d).1;
                for (valve, c) in mode.thrusters.iter_mut().zip(c) {
                    valve.on_time(t, c);
                }
                // The commands jump at a corner (they hold ad): the valves decide anew.
                if corner && !sampled {
                    self.reevaluate_valves(t, c, mode);
                }
                self.set_branches(t, x, mode);
                JumpAction::Continue
            }
        }
    }

    fn next_time_event(&self, t: f64, mode: &LoopMode) -> Option<f64> {
        // Pending events at `t` itself count (a guard event may land on a sample instant
        // before the sample is taken); the reset map consumes every event it handles.
        let mut next = if mode.segment_end >= t {
            mode.segment_end
        } else {
            f64::INFINITY
        };
        if self.sample_period > 0.0 {
            next = next.min(self.sample_time(mode.samples));
        }
        for valve in &mode.thrusters {
            if let Some(te) = valve.next_time_event(t) {
                next = next.min(te);
            }
        }
        (next.is_finite() && next >= t).then_some(next)
    }
}
