//! The closed loop as a hybrid system: flow, guards, reset map, time events. The flow of the
//! plant and every guard are the affine description of [`super::describe`] evaluated on
//! numbers; the quadratures' integrands (`|u v|`, `e0^2`, `max(P, 0)`) are added here.

use oosim_controllers::GuardDirection;
use oosim_hybrid::{Direction, GuardKind, GuardSpec, HybridModel, Jump, JumpAction, SlidingPolicy};
use oosim_plants::free_flyers::{V0, V1, V2, X0, X1, X2};

use super::{ClosedLoop, GuardId, LoopMode, Plant};

const TIME_EPS: f64 = 4.0 * f64::EPSILON;

/// Rounding noise of a velocity (m/s): a body at rest under a reference that starts moving
/// has `v = w + vd` of the order of 1e-21 m/s, both terms integrated.
pub(super) const VELOCITY_NOISE: f64 = 1e-14;

/// A velocity guard's value (m/s: the velocity kinks, and `e0'` for the body error's extrema)
/// with rounding noise shown as exactly zero. (`e0'` is analytically zero while the body
/// rides its reference exactly, as at the start of the paper trapezoid; in the reference's
/// frame it is the integrated `v0 - vd` itself, rounding noise of 1e-19 m/s that would give an
/// extremum event at every step.) For the velocity kinks: a body at
/// rest under a moving reference would otherwise cross its velocity kinks on noise at every
/// few steps (about 20 spurious events in the first 0.6 s of the PD trapezoid), and a jump
/// there would take the `|v|` branch from the noise. A guard at exactly zero is not armed
/// until it leaves zero, and its branch is decided by the look-ahead along the flow; a
/// genuine crossing is located where it enters the band, `VELOCITY_NOISE / |g'|` early
/// (1e-13 s at 0.1 m/s^2, the event tolerance at 100 s).
#[inline]
fn denoise(g: f64) -> f64 {
    if g.abs() <= VELOCITY_NOISE {
        0.0
    } else {
        g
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
        self.plant_dim() + self.filter_dim() + self.quadratures().len()
    }

    /// The quadratures follow the plant state and the PWPF filter states; nothing reads them
    /// back.
    fn quadrature_start(&self) -> usize {
        self.plant_dim() + self.filter_dim()
    }

    fn flow(&self, t: f64, z: &[f64], mode: &LoopMode, dx: &mut [f64]) {
        let d = self.desired(t, mode);
        let inputs = self.inputs(z, mode, &d);
        let a = self.describe(mode, &inputs);
        let [u1, u2, u10, u02] = a.forces;
        let (a1, a2) = (u1.abs(), u2.abs());
        let on = [
            f64::from(u8::from(mode.thrusters[0].is_firing())),
            f64::from(u8::from(mode.thrusters[1].is_firing())),
        ];
        let signed = |v: f64, positive: bool| if positive { v } else { -v };
        let q = self.quadrature_start();
        for k in 0..self.filter_dim() {
            dx[self.plant_dim() + k] = a.filter_rates[k];
        }
        match self.plant {
            Plant::FreeFlyers(_) => {
                // In the reference's frame: z' = w (= v - vd), w' = a - ad.
                for (k, (xi, vi)) in [(X0, V0), (X1, V1), (X2, V2)].into_iter().enumerate() {
                    dx[xi] = z[vi];
                    dx[vi] = a.accelerations[k];
                }
                let e0 = z[X0];
                // P_k = u (v_k - v0): velocity differences are the same in either frame.
                let (p1, p2) = (u10 * (z[V1] - z[V0]), u02 * (z[V2] - z[V0]));
                dx[q] = a1;
                dx[q + 1] = a2;
                dx[q + 2] = on[0];
                dx[q + 3] = on[1];
                dx[q + 4] = a1 * signed(z[V1] + d[1], mode.velocity_positive[0])
                    + a2 * signed(z[V2] + d[1], mode.velocity_positive[1]);
                dx[q + 5] = e0 * e0;
                dx[q + 6] = if mode.power_positive(0) { p1 } else { 0.0 }
                    + if mode.power_positive(1) { p2 } else { 0.0 };
                dx[q + 7] = p1 + p2;
            }
            Plant::Rigid(_) => {
                dx[0] = z[1];
                dx[1] = a.accelerations[0];
                let e0 = z[0];
                let v = signed(z[1] + d[1], mode.velocity_positive[0]);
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
            // In stroke `d (xm - d)` falls leaving the stroke; locked, the admissible constraint
            // force falls through zero; open, `xm - d` rises back to zero. The reset map moves
            // the flow away from the surface (a bounce, a lock, a release), so it never slides.
            GuardId::Stop(k) => {
                let dir = if mode.contact[k] == super::ContactState::Open {
                    Direction::Rising
                } else {
                    Direction::Falling
                };
                GuardSpec::new(name, dir, GuardKind::Jump).with_sliding(SlidingPolicy::Never)
            }
            GuardId::Push(_) => GuardSpec::new(name, Direction::Either, GuardKind::Kink),
        })
    }

    /// What `guard_spec` reads from the mode: the valves' guard directions, the saturation
    /// branches and the contact states (the rest is the loop's own configuration).
    fn guard_specs_unchanged(&self, before: &LoopMode, after: &LoopMode) -> bool {
        let directions = |m: &LoopMode| m.thrusters.each_ref().map(|v| v.guard_direction());
        directions(before) == directions(after)
            && before.saturation == after.saturation
            && before.contact == after.contact
    }

    fn guard(&self, i: usize, t: f64, x: &[f64], mode: &LoopMode) -> f64 {
        let mut out = [0.0];
        self.guards(&[i], t, x, mode, &mut out);
        out[0]
    }

    fn guards(&self, which: &[usize], t: f64, z: &[f64], mode: &LoopMode, out: &mut [f64]) {
        // The reference, the controller's commands and the forces, once for all guards.
        let d = self.desired(t, mode);
        let inputs = self.inputs(z, mode, &d);
        let a = self.describe(mode, &inputs);
        for (o, &i) in out.iter_mut().zip(which) {
            let g = match self.guard_factors(i, mode, &inputs, &a) {
                (f, None) => f,
                (f1, Some(f2)) => f1 * f2,
            };
            *o = match self.guards[i] {
                GuardId::VelocityKink(_) | GuardId::BodyErrorExtremum => denoise(g),
                _ => g,
            };
        }
    }

    fn guard_rate(&self, i: usize, t: f64, z: &[f64], mode: &LoopMode, dz: &[f64]) -> f64 {
        let GuardId::Thruster(k) = self.guards[i] else {
            return self.fd_rate(i, t, z, mode, dz);
        };
        if self.pwpf.is_some() {
            // The valve switches on the PWPF filter state, whose rate is in the flow.
            return mode.thrusters[k].guard_rate(dz[self.plant_dim() + k]);
        }
        // Sampled control has no thruster guards; these are continuous-time commands, linear
        // in (plant state, ad, 1): their rates are the same rows applied to (dz, xd''', 0).
        let d = self.desired(t, mode);
        let mut rates = [0.0; 6];
        let n = self.plant_dim();
        rates[..n].copy_from_slice(&dz[..n]);
        let c_rate = self.law_commands(&rates, d[3], 0.0)[2 + k];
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
                    let c = self.valve_inputs(t, x, mode);
                    self.reevaluate_valves(t, c, mode);
                }
                self.set_branches(t, x, mode);
                self.initial_contacts(t, x, mode);
                JumpAction::Continue
            }
            Jump::Guard(i) => match self.guards[i] {
                GuardId::Stop(k) => {
                    self.contact_jump(k, t, x, mode);
                    JumpAction::Continue
                }
                GuardId::Thruster(k) => {
                    mode.thrusters[k].on_crossing(t);
                    // A thrust that starts from rest (v = 0 up to rounding: the velocity
                    // kink guards read exactly zero) decides the |v| branches now, by the
                    // look-ahead along the new flow; a branch left from before would
                    // integrate the work with the wrong sign until the next kink.
                    self.set_branches(t, x, mode);
                    JumpAction::Continue
                }
                GuardId::ForceSign(_)
                | GuardId::RelativeVelocitySign(_)
                | GuardId::VelocityKink(_)
                | GuardId::Saturation(_)
                | GuardId::Push(_) => {
                    self.branch_after_crossing(i, t, x, mode);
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
                let c = self.valve_inputs(t, x, mode);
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
