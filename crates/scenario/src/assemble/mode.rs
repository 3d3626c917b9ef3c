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
/// samples, and the integrator clones modes at every event.)
#[derive(Debug, Clone)]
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
