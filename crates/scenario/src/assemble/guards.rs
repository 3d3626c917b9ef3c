//! What each guard of the closed loop watches.

/// The guards of [`super::ClosedLoop`], in index order (which is also the order in which
/// simultaneous events are handled: thrusters first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GuardId {
    /// Switching surface of thruster `k` (0: thruster1, 1: thruster2), continuous-time control
    /// only: `c_k` against the valve's threshold (eq. 9, or eq. 3/4 for PD). A jump.
    Thruster(usize),
    /// Sign of manipulator `k`'s delivered force: one factor of its power `P_k = u (v_k - v0)`,
    /// a kink of `max(P, 0)`. (Each factor is watched on its own: their product has double
    /// zeros where both vanish, and two close zeros that no sign change reveals.)
    ForceSign(usize),
    /// Sign of robot `k`'s velocity relative to the body, `v_k - v0`: the other factor of `P_k`,
    /// and the zero of `d_k'`, so its events are also the extrema of distance `k`.
    RelativeVelocitySign(usize),
    /// Sign of the velocity under thruster `k`: a kink of `|u v|`.
    VelocityKink(usize),
    /// Manipulator `k` reaching its force limit: a kink of the flow.
    Saturation(usize),
    /// `e0' = 0`: an extremum of the body error (observe only).
    BodyErrorExtremum,
    /// `d_k (xm - d_k)` crossing zero: distance `k` leaving or re-entering `(0, xm)`
    /// (flag-only reach, `manipulators.stops = false`).
    Reach(usize),
    /// Arm `k`'s contact guard (`manipulators.stops = true`), by contact state: in stroke
    /// `d_k (xm - d_k)` (a stop reached, or a push contact at full extension opening); locked,
    /// the constraint force on its admissible side (release); open, `xm - d_k` (contact made).
    /// A jump: impacts change the velocities.
    Stop(usize),
    /// Push contacts: arm `k`'s commanded force in compression, the kink of `max(., 0)`.
    Push(usize),
}

impl GuardId {
    /// A short name for diagnostics and event records.
    pub fn name(self) -> &'static str {
        match self {
            GuardId::Thruster(0) => "thruster1",
            GuardId::Thruster(_) => "thruster2",
            GuardId::ForceSign(0) => "manipulator1_force_sign",
            GuardId::ForceSign(_) => "manipulator2_force_sign",
            GuardId::RelativeVelocitySign(0) => "relative_velocity1_sign",
            GuardId::RelativeVelocitySign(_) => "relative_velocity2_sign",
            GuardId::VelocityKink(0) => "velocity1_sign",
            GuardId::VelocityKink(_) => "velocity2_sign",
            GuardId::Saturation(0) => "manipulator1_saturation",
            GuardId::Saturation(_) => "manipulator2_saturation",
            GuardId::BodyErrorExtremum => "body_error_extremum",
            GuardId::Reach(0) => "reach1",
            GuardId::Reach(_) => "reach2",
            GuardId::Stop(0) => "arm1_contact",
            GuardId::Stop(_) => "arm2_contact",
            GuardId::Push(0) => "arm1_push",
            GuardId::Push(_) => "arm2_push",
        }
    }

    /// The actuator the guard belongs to, for output rows.
    pub fn actuator(self) -> &'static str {
        match self {
            GuardId::Thruster(0) | GuardId::VelocityKink(0) => "thruster1",
            GuardId::Thruster(_) | GuardId::VelocityKink(_) => "thruster2",
            GuardId::ForceSign(0) | GuardId::Saturation(0) => "manipulator1",
            GuardId::ForceSign(_) | GuardId::Saturation(_) => "manipulator2",
            GuardId::RelativeVelocitySign(0) | GuardId::Reach(0) => "distance1",
            GuardId::RelativeVelocitySign(_) | GuardId::Reach(_) => "distance2",
            GuardId::BodyErrorExtremum => "body",
            GuardId::Stop(0) | GuardId::Push(0) => "arm1",
            GuardId::Stop(_) | GuardId::Push(_) => "arm2",
        }
    }
}
