//! The discrete state of the closed loop.

use oosim_controllers::Thruster;

pub use super::contact::{Accumulation, ContactState};

/// Commands held by a sampled controller between samples (zero-order hold).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Held {
    /// Commanded manipulator forces `[u10, u02]` (N, before efficiency and saturation).
    pub manipulators: [f64; 2],
    /// Thrust commands `[c1, c2]` (N) the valves decided on (for PD both are `s`).
    pub commands: [f64; 2],
}

/// The mode of [`super::ClosedLoop`]: valves, held commands, integrand branches and the
/// reference piece. (The velocity-noise stream lives in the model: it advances only at
/// samples, and the integrator clones modes at every event.) `clone_from` copies into the
/// valves' existing storage, so the integrator's copy of the mode before each event
/// allocates nothing.
#[derive(Debug)]
pub struct LoopMode {
    /// Thruster 1 (left robot, pushes +x) and thruster 2 (right robot, pushes -x).
    pub thrusters: [Thruster; 2],
    /// Sampled control: the commands held since the last sample.
    pub held: Option<Held>,
    /// Number of controller samples taken; the next is at `t0 + samples * T`.
    pub samples: u64,
    /// The next reference corner (s); the reference is evaluated from the left there, so a
    /// step ending on a corner integrates the piece it started on.
    pub segment_end: f64,
    /// Sign branch of each manipulator's delivered force (`true`: positive).
    pub force_positive: [bool; 2],
    /// Sign branch of each robot's velocity relative to the body, `v_k - v0`.
    pub relative_velocity_positive: [bool; 2],
    /// Branch of `|v|` under each thruster (the velocity of the robot carrying it).
    pub velocity_positive: [bool; 2],
    /// Saturation branch of each manipulator: -1, 0 (linear) or +1.
    pub saturation: [i8; 2],
    /// Contact state of each arm (always [`ContactState::Stroke`] without stops).
    pub contact: [ContactState; 2],
    /// Push contacts: whether each arm's command is compressive (`max(., 0)` on its pressing
    /// branch); always `true` for a grasp.
    pub pressing: [bool; 2],
    /// Impacts of each arm at its stop since it last locked, released, opened or closed: the
    /// count an accumulation reports.
    pub series: [u64; 2],
    /// The accumulation that locked each arm, while it stays locked by it.
    pub accumulation: [Option<Accumulation>; 2],
}

impl Clone for LoopMode {
    fn clone(&self) -> Self {
        let mut m = Self {
            thrusters: self.thrusters.clone(),
            held: None,
            samples: 0,
            segment_end: 0.0,
            force_positive: [false; 2],
            relative_velocity_positive: [false; 2],
            velocity_positive: [false; 2],
            saturation: [0; 2],
            contact: [ContactState::default(); 2],
            pressing: [false; 2],
            series: [0; 2],
            accumulation: [None; 2],
        };
        m.copy_plain_fields(self);
        m
    }

    fn clone_from(&mut self, source: &Self) {
        let [a, b] = &mut self.thrusters;
        a.clone_from(&source.thrusters[0]);
        b.clone_from(&source.thrusters[1]);
        self.copy_plain_fields(source);
    }
}

impl LoopMode {
    /// Copies every field but the valves from `source`. (The destructuring names every
    /// field: a new one does not compile until it is copied here.)
    fn copy_plain_fields(&mut self, source: &Self) {
        let Self {
            thrusters: _,
            held,
            samples,
            segment_end,
            force_positive,
            relative_velocity_positive,
            velocity_positive,
            saturation,
            contact,
            pressing,
            series,
            accumulation,
        } = *source;
        self.held = held;
        self.samples = samples;
        self.segment_end = segment_end;
        self.force_positive = force_positive;
        self.relative_velocity_positive = relative_velocity_positive;
        self.velocity_positive = velocity_positive;
        self.saturation = saturation;
        self.contact = contact;
        self.pressing = pressing;
        self.series = series;
        self.accumulation = accumulation;
    }
}

impl LoopMode {
    /// Whether manipulator `k`'s power `P_k = u (v_k - v0)` is on its positive branch (counted
    /// in `max(P, 0)`): both factors of the same sign.
    #[inline]
    pub fn power_positive(&self, k: usize) -> bool {
        self.force_positive[k] == self.relative_velocity_positive[k]
    }

    /// The delivered thruster forces `[u1, u2]` (N).
    #[inline]
    pub fn thrust(&self) -> [f64; 2] {
        [
            self.thrusters[0].delivered_force(),
            self.thrusters[1].delivered_force(),
        ]
    }

    /// Total delivered turn-ons of both thrusters.
    pub fn firings(&self) -> [u64; 2] {
        [self.thrusters[0].firings(), self.thrusters[1].firings()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oosim_controllers::{Side, ThrusterConfig};

    fn valve(lag: f64, side: Side) -> Thruster {
        let cfg = ThrusterConfig {
            lag,
            ..ThrusterConfig::paper()
        };
        Thruster::new(cfg, side).unwrap()
    }

    /// `clone` and `clone_from` (into a mode that differs in every field) give the source,
    /// field for field.
    #[test]
    fn clone_from_copies_every_field() {
        let mut a = LoopMode {
            thrusters: [valve(0.3, Side::Left), valve(0.0, Side::Right)],
            held: Some(Held {
                manipulators: [1.0, -2.0],
                commands: [45.0, -3.0],
            }),
            samples: 17,
            segment_end: 10.0,
            force_positive: [true, false],
            relative_velocity_positive: [false, true],
            velocity_positive: [true, true],
            saturation: [1, -1],
            contact: [ContactState::LockedZero, ContactState::Open],
            pressing: [false, true],
            series: [3, 4],
            accumulation: [Some(Accumulation { t: 2.5, impacts: 9 }), None],
        };
        for k in 0..5 {
            a.thrusters[0].reevaluate(0.01 * f64::from(k), if k % 2 == 0 { 50.0 } else { 0.0 });
        }
        assert!(a.thrusters[0].pending_changes() > 0);
        let mut b = LoopMode {
            thrusters: [valve(1.0, Side::Right), valve(0.2, Side::Left)],
            held: None,
            samples: 0,
            segment_end: f64::INFINITY,
            force_positive: [false, true],
            relative_velocity_positive: [true, false],
            velocity_positive: [false, false],
            saturation: [0, 0],
            contact: [ContactState::Stroke; 2],
            pressing: [true, false],
            series: [0; 2],
            accumulation: [None, Some(Accumulation { t: 1.0, impacts: 2 })],
        };
        for k in 0..40 {
            b.thrusters[0].reevaluate(0.01 * f64::from(k), if k % 2 == 0 { -50.0 } else { 0.0 });
        }
        let want = format!("{a:?}");
        assert_eq!(format!("{:?}", a.clone()), want);
        b.clone_from(&a);
        assert_eq!(format!("{b:?}"), want);
        assert_eq!(b.thrusters, a.thrusters);
    }
}
