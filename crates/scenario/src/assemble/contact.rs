//! Contacts and end stops of the two arms (docs/contacts.md).
//!
//! Each arm is a massless prismatic actuator between robot `k` and the body, of length
//! `d1 = x0 - x1` or `d2 = x2 - x0` (m) and stroke `[0, xm]`. With stops (`manipulators.stops`)
//! every arm is in one [`ContactState`]:
//!
//! - in stroke: the arm applies its delivered force (a push arm only its compressive part);
//! - locked at 0 (the robot meets the body) or, with a grasp, at `xm` (fully extended, holding):
//!   robot and body move together and the constraint force `lambda_k`, affine in the state
//!   within the mode, is what keeps `d_k` at the stop; the lock releases when `lambda_k`
//!   would change sign;
//! - open (push only, `d_k > xm`): no contact, no arm force.
//!
//! Arrival at a stop with closing speed is an impact: Newton's law on the relative velocity,
//! `d' after = -e d' before`, with the momentum of the pair conserved. Under a pressing relative
//! acceleration `0 < e < 1` gives a geometric series of impacts; once the rest of the series
//! (in closed form) is shorter than [`ACCUMULATION_WINDOW`], or its bounces lower than the
//! positions can resolve ([`ACCUMULATION_HEIGHT_ULPS`]), the arm locks at its accumulation.
//! Every mode is affine: the constraint forces enter [`super::describe`] and the guards on
//! rows as well as numbers, so the exact engine propagates them too.

use oosim_plants::free_flyers::{V0, V1, V2, X0, X1, X2};

use super::describe::{Affine, Inputs};
use super::lin::Lin;
use super::{ClosedLoop, Law, LoopMode, Plant};

/// A chattering series whose remaining impacts would all fall within this time (s) is summed
/// in closed form and the arm locks. Against the default Zeno guard (200 jumps within 1e-6 s):
/// the impacts of the last microsecond before the lock number `ln(11) / -ln(e)`, so a series
/// with `e <= 0.98` locks before the Zeno guard stops the run.
pub const ACCUMULATION_WINDOW: f64 = 1e-7;

/// A chattering series whose next bounce rises less than this many double roundings of the
/// position (`f64::EPSILON (1 + |x0 - xd|)`, m; 1.5e-11 m near the reference) is summed in
/// closed form as well: below it the integrated positions resolve a flight to worse than
/// 1.5e-5 of its height, and the impacts located on ever lower flights become rounding noise.
pub const ACCUMULATION_HEIGHT_ULPS: f64 = 65536.0;

/// Sign of arm `k`'s force in compression (N): arm 1 presses the body towards `+x` with
/// `u10 < 0`, arm 2 towards `-x` with `u02 > 0`.
pub const COMPRESSION: [f64; 2] = [-1.0, 1.0];

/// The contact state of one arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ContactState {
    /// Inside the stroke `[0, xm]`, the arm applying its delivered force.
    #[default]
    Stroke,
    /// At `d = 0`, robot and body moving together (a compressive constraint force).
    LockedZero,
    /// Grasp at `d = xm`, the arm fully extended and holding (a tensile constraint force).
    LockedReach,
    /// Push beyond full extension, `d > xm`: no contact.
    Open,
}

impl ContactState {
    /// The name written in `trajectory.csv`.
    pub fn name(self) -> &'static str {
        match self {
            ContactState::Stroke => "stroke",
            ContactState::LockedZero => "locked_0",
            ContactState::LockedReach => "locked_reach",
            ContactState::Open => "open",
        }
    }

    /// Whether robot and body move together.
    #[inline]
    pub fn is_locked(self) -> bool {
        matches!(self, ContactState::LockedZero | ContactState::LockedReach)
    }
}

/// A chattering series summed in closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accumulation {
    /// The accumulation time of the series (s): the last impact's time plus the remaining
    /// flights, `2 e r / (a (1 - e))`.
    pub t: f64,
    /// Impacts of the series that were simulated one by one.
    pub impacts: u64,
}

/// The contact model of a loop with stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModel {
    /// Push contacts (else grasp).
    pub push: bool,
    /// Newton's coefficient of restitution `e` in [0, 1].
    pub restitution: f64,
}

/// The state slots `(x_k, v_k)` of robot `k` (0: left, 1: right).
fn robot(k: usize) -> (usize, usize) {
    if k == 0 {
        (X1, V1)
    } else {
        (X2, V2)
    }
}

/// Distance `d_k` (m) from the (integrated or absolute) state.
#[inline]
pub(super) fn distance<T: Lin>(x: &[T; 6], k: usize) -> T {
    if k == 0 {
        x[X0].sub(x[X1])
    } else {
        x[X2].sub(x[X0])
    }
}

/// `d_k'` (m/s) from the state.
fn rate(z: &[f64], k: usize) -> f64 {
    if k == 0 {
        z[V0] - z[V1]
    } else {
        z[V2] - z[V0]
    }
}

/// Puts robot `k` at distance `stop` (m) from the body, the smallest representable step to
/// the side `inward` (+1: larger distances, -1: smaller) of it: the event location leaves `d`
/// within its tolerance of the stop, and a guard that started a step at exactly zero would not
/// be armed (a robot co-moving with the body at exactly `d = 0` could then pass through it).
/// The step is a few rounding units of the positions (1e-16 m at 1 m). Momentum does not
/// change.
fn project(z: &mut [f64], k: usize, stop: f64, inward: f64) {
    let mut margin = (f64::EPSILON * (z[X0].abs() + stop)).max(f64::MIN_POSITIVE);
    loop {
        let d = stop + inward * margin;
        if k == 0 {
            z[X1] = z[X0] - d;
        } else {
            z[X2] = z[X0] + d;
        }
        let got = if k == 0 { z[X0] - z[X1] } else { z[X2] - z[X0] };
        if (got - stop) * inward > 0.0 || !margin.is_finite() {
            return;
        }
        margin *= 2.0;
    }
}

impl ClosedLoop {
    /// The constraint forces `[lambda_1, lambda_2]` (N, in the arms' sign convention: `+lambda`
    /// on the robot, `-lambda` on the body) of the locked arms, from the delivered forces
    /// `[u1, u2, u10, u02]` (N). Arm 1 locked alone: `a1 = a0` gives the total interaction
    /// `u10 + lambda_1 = -(m0 u1 + m1 u02) / (m0 + m1)`; arm 2 alone:
    /// `u02 + lambda_2 = -(m0 u2 + m2 u10) / (m0 + m2)`; both: all three at
    /// `a = (u1 + u2) / (m0 + m1 + m2)`, `u10 + lambda_1 = m1 a - u1`, `u02 + lambda_2 = m2 a - u2`.
    pub(super) fn constraint_forces<T: Lin>(&self, mode: &LoopMode, forces: &[T; 4]) -> [T; 2] {
        let zero = T::constant(0.0);
        let Plant::FreeFlyers(p) = self.plant else {
            return [zero; 2];
        };
        let [m0, m1, m2] = p.masses();
        let [u1, u2, u10, u02] = *forces;
        match [mode.contact[0].is_locked(), mode.contact[1].is_locked()] {
            [false, false] => [zero; 2],
            [true, false] => {
                let total = u1.scale(m0).add(u02.scale(m1)).scale(-1.0 / (m0 + m1));
                [total.sub(u10), zero]
            }
            [false, true] => {
                let total = u2.scale(m0).add(u10.scale(m2)).scale(-1.0 / (m0 + m2));
                [zero, total.sub(u02)]
            }
            [true, true] => {
                let a = u1.add(u2).scale(1.0 / (m0 + m1 + m2));
                [a.scale(m1).sub(u1).sub(u10), a.scale(m2).sub(u2).sub(u02)]
            }
        }
    }

    /// Arm `k`'s delivered force after its contact: zero when open, and for a push arm zero
    /// off its pressing branch (`max(compression, 0)`).
    #[inline]
    pub(super) fn contact_force<T: Lin>(&self, k: usize, mode: &LoopMode, f: T) -> T {
        match self.contacts {
            Some(c) if mode.contact[k] == ContactState::Open || (c.push && !mode.pressing[k]) => {
                T::constant(0.0)
            }
            _ => f,
        }
    }

    /// The factors of arm `k`'s contact guard ([`super::GuardId::Stop`]) by contact state.
    pub(super) fn stop_factors<T: Lin>(
        &self,
        k: usize,
        mode: &LoopMode,
        inputs: &Inputs<T>,
        a: &Affine<T>,
    ) -> (T, Option<T>) {
        let d = distance(&inputs.plant, k);
        let reach = T::constant(self.reach().unwrap_or(f64::INFINITY));
        match mode.contact[k] {
            ContactState::Stroke => (d, Some(reach.sub(d))),
            ContactState::LockedZero => (a.constraints[k].scale(COMPRESSION[k]), None),
            ContactState::LockedReach => (a.constraints[k].scale(-COMPRESSION[k]), None),
            ContactState::Open => (reach.sub(d), None),
        }
    }

    /// The push kink's factor ([`super::GuardId::Push`]): arm `k`'s commanded force times its
    /// efficiency, in compression (N).
    pub(super) fn push_factor<T: Lin>(&self, k: usize, a: &Affine<T>) -> T {
        match &self.law {
            Law::Backstepping { manipulators, .. } => {
                a.commands[k].scale(manipulators[k].efficiency * COMPRESSION[k])
            }
            Law::Pd(_) => T::constant(1.0),
        }
    }

    /// The contact states at the start: an arm at or beyond a stop arrives there now (an
    /// impact if it closes, a lock if the constraint holds); a push arm beyond full extension,
    /// or at it and opening, starts open.
    pub(super) fn initial_contacts(&self, t: f64, z: &mut [f64], mode: &mut LoopMode) {
        let Some(c) = self.contacts else { return };
        let xm = self.reach().unwrap_or(f64::INFINITY);
        for k in 0..2 {
            let d = distance(&std::array::from_fn(|i| z[i]), k);
            if d <= 0.0 {
                self.arrive(k, 0.0, t, z, mode);
            } else if d >= xm {
                if !c.push {
                    self.arrive(k, xm, t, z, mode);
                } else if d > xm || rate(z, k) > 0.0 {
                    mode.contact[k] = ContactState::Open;
                }
            }
        }
        self.set_branches(t, z, mode);
    }

    /// The reset map of arm `k`'s contact guard at `(t, z)`.
    pub(super) fn contact_jump(&self, k: usize, t: f64, z: &mut [f64], mode: &mut LoopMode) {
        let Some(c) = self.contacts else { return };
        let xm = self.reach().unwrap_or(f64::INFINITY);
        match mode.contact[k] {
            ContactState::Stroke => {
                let at_zero = distance(&std::array::from_fn(|i| z[i]), k) < 0.5 * xm;
                if !at_zero && c.push {
                    // Full extension, the body moving away: the arm cannot follow.
                    mode.contact[k] = ContactState::Open;
                    mode.series[k] = 0;
                    project(z, k, xm, 1.0);
                } else {
                    self.arrive(k, if at_zero { 0.0 } else { xm }, t, z, mode);
                }
            }
            ContactState::LockedZero | ContactState::LockedReach => {
                let stop = if mode.contact[k] == ContactState::LockedZero {
                    0.0
                } else {
                    xm
                };
                mode.contact[k] = ContactState::Stroke;
                mode.accumulation[k] = None;
                mode.series[k] = 0;
                project(z, k, stop, if stop == 0.0 { 1.0 } else { -1.0 });
            }
            ContactState::Open => {
                // The body comes back to the extended arm: a massless force-controlled arm
                // yields to compression, so the contact closes without an impulse.
                mode.contact[k] = ContactState::Stroke;
                mode.series[k] = 0;
                project(z, k, xm, -1.0);
            }
        }
        self.set_branches(t, z, mode);
    }

    /// Arm `k` reaches its stop at distance `stop` (0 or `xm`, m): an impact if it closes,
    /// then, at zero relative velocity, a lock if the constraint force is admissible.
    fn arrive(&self, k: usize, stop: f64, t: f64, z: &mut [f64], mode: &mut LoopMode) {
        let Some(c) = self.contacts else { return };
        // d' closes on the stop at 0 when negative, on the stop at xm when positive.
        let towards = if stop == 0.0 { -1.0 } else { 1.0 };
        project(z, k, stop, -towards);
        let closing = towards * rate(z, k);
        // Not closing (the stop reached with zero relative velocity, or left at once): no impact.
        let mut rest = closing == 0.0;
        if closing > 0.0 {
            mode.series[k] += 1;
            let before: [f64; 6] = std::array::from_fn(|i| z[i]);
            let e = c.restitution;
            self.bounce(k, e, z, mode);
            rest = e == 0.0;
            if e > 0.0 && e < 1.0 {
                self.set_branches(t, z, mode);
                let alpha = towards * self.relative_acceleration(k, t, z, mode);
                // Flights of 2 e^n r / alpha after the n-th bounce: the rest of the series
                // lasts 2 e r / (alpha (1 - e)).
                let remaining = 2.0 * e * closing / (alpha * (1.0 - e));
                let height = (e * closing).powi(2) / (2.0 * alpha);
                let resolvable = ACCUMULATION_HEIGHT_ULPS * f64::EPSILON * (1.0 + z[X0].abs());
                if alpha > 0.0 && (remaining < ACCUMULATION_WINDOW || height < resolvable) {
                    z[..6].copy_from_slice(&before);
                    self.bounce(k, 0.0, z, mode);
                    mode.accumulation[k] = Some(Accumulation {
                        t: t + remaining,
                        impacts: mode.series[k],
                    });
                    rest = true;
                }
            }
        }
        if rest {
            self.try_lock(k, stop, t, z, mode);
        }
    }

    /// Locks arm `k` at `stop` if its constraint force is on the admissible side (compressive
    /// at 0, tensile at `xm`); else it stays in stroke, leaving the stop.
    fn try_lock(&self, k: usize, stop: f64, t: f64, z: &mut [f64], mode: &mut LoopMode) {
        let (state, side) = if stop == 0.0 {
            (ContactState::LockedZero, COMPRESSION[k])
        } else {
            (ContactState::LockedReach, -COMPRESSION[k])
        };
        // Zero relative velocity exactly: the locked flow keeps it so.
        let (_, vk) = robot(k);
        let previous = mode.contact[k];
        mode.contact[k] = state;
        self.set_branches(t, z, mode);
        let d = self.desired(t, mode);
        let lambda = self.describe(mode, &self.inputs(z, mode, &d)).constraints[k] * side;
        if lambda > 0.0 {
            z[vk] = z[V0];
            mode.series[k] = 0;
        } else {
            mode.contact[k] = previous;
            mode.accumulation[k] = None;
            self.set_branches(t, z, mode);
        }
    }

    /// `d_k''` (m/s^2) in `mode` at `(t, z)`.
    fn relative_acceleration(&self, k: usize, t: f64, z: &[f64], mode: &LoopMode) -> f64 {
        let d = self.desired(t, mode);
        let a = self.describe(mode, &self.inputs(z, mode, &d)).accelerations;
        if k == 0 {
            a[0] - a[1]
        } else {
            a[2] - a[0]
        }
    }

    /// Newton's impact of robot `k` on the body: the relative velocity `v0 - v_k` becomes
    /// `-e` times itself, the momentum of the pair conserved. The body side carries the other
    /// robot too while that arm is locked.
    fn bounce(&self, k: usize, e: f64, z: &mut [f64], mode: &LoopMode) {
        let Plant::FreeFlyers(p) = self.plant else {
            return;
        };
        let (_, vk) = robot(k);
        let (_, vo) = robot(1 - k);
        let other_locked = mode.contact[1 - k].is_locked();
        let mk = p.robot_masses[k];
        let mb = p.body_mass
            + if other_locked {
                p.robot_masses[1 - k]
            } else {
                0.0
            };
        let momentum = mk * z[vk] + mb * z[V0];
        let w = -e * (z[V0] - z[vk]);
        let robot_v = (momentum - mb * w) / (mk + mb);
        let body_v = robot_v + w;
        z[vk] = robot_v;
        z[V0] = body_v;
        if other_locked {
            z[vo] = body_v;
        }
    }
}
