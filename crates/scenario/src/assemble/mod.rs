//! The closed loop: plant + controller + thruster valves + manipulators + sensor, assembled
//! from a [`Scenario`] into one [`oosim_hybrid::HybridModel`].
//!
//! State layout (free flyers): `[x0, v0, x1, v1, x2, v2]` (m, m/s), then the PWPF filter
//! states `[f1, f2]` (N; `thrusters.modulator = "pwpf"` only), then the quadratures of
//! [`Quadrature`]; rigid body: `[x, v]`, then the same filters and quadratures less the
//! manipulator ones.
//! The integrals ride along as state components, so fuel and energy are integrated to the
//! solver's tolerance, and the kinks of their integrands (`|u v|`, `max(P, 0)`) are kink guards,
//! so no step straddles one.

mod affine;
mod branches;
mod build;
mod contact;
mod describe;
mod guards;
mod lin;
mod mode;
mod model;
mod state;

pub use affine::NotAffine;
pub use build::AssembleError;
pub use contact::{
    Accumulation, ContactModel, ContactState, ACCUMULATION_HEIGHT_ULPS, ACCUMULATION_WINDOW,
    COMPRESSION,
};
pub use guards::GuardId;
pub use mode::{Held, LoopMode};
pub use state::Signals;

use oosim_controllers::{Backstepping, Manipulator, OnOffPd, Reference, VelocityNoise};
use oosim_plants::{FreeFlyers, RigidBody};

use crate::config::Scenario;

/// The integrals carried as extra state components, in this order after the plant's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quadrature {
    /// `integral |u1| dt` (N s): thruster 1 impulse.
    Impulse1,
    /// `integral |u2| dt` (N s): thruster 2 impulse.
    Impulse2,
    /// Thruster 1 on-time (s): `integral [firing] dt` (the duty-weighted time while sliding).
    OnTime1,
    /// Thruster 2 on-time (s).
    OnTime2,
    /// Thruster work `integral |u1 v1| + |u2 v2| dt` (J) (rigid body: `|u1 v| + |u2 v|`).
    ThrusterWork,
    /// `integral e0^2 dt` (m^2 s), for the RMS body error.
    BodyErrorSquared,
    /// Manipulator energy without recuperation `integral max(P1, 0) + max(P2, 0) dt` (J).
    ManipulatorEnergy,
    /// Manipulator energy with recuperation `integral P1 + P2 dt` (J).
    ManipulatorEnergyRecuperated,
}

impl Quadrature {
    /// The quadratures of each plant kind, in state order.
    pub const FREE_FLYERS: [Quadrature; 8] = [
        Quadrature::Impulse1,
        Quadrature::Impulse2,
        Quadrature::OnTime1,
        Quadrature::OnTime2,
        Quadrature::ThrusterWork,
        Quadrature::BodyErrorSquared,
        Quadrature::ManipulatorEnergy,
        Quadrature::ManipulatorEnergyRecuperated,
    ];
    /// The rigid body has no manipulators.
    pub const RIGID_BODY: [Quadrature; 6] = [
        Quadrature::Impulse1,
        Quadrature::Impulse2,
        Quadrature::OnTime1,
        Quadrature::OnTime2,
        Quadrature::ThrusterWork,
        Quadrature::BodyErrorSquared,
    ];
}

/// The mechanical system.
#[derive(Debug, Clone, Copy)]
pub enum Plant {
    /// Passive body held by two free-flyers (paper eq. 5, corrected).
    FreeFlyers(FreeFlyers),
    /// The rigid assembly on thrusters alone (paper eq. 2).
    Rigid(RigidBody),
}

/// The control law with what the controller believes.
#[derive(Debug, Clone, Copy)]
pub enum Law {
    /// Backstepping (eq. 7, 9): gains, thrust law, the controller's mass estimates
    /// `[m0, m1, m2]` (kg) and the manipulators that deliver its forces.
    Backstepping {
        /// Gains and thrust law.
        controller: Backstepping,
        /// Mass estimates (kg): true masses times `1 + error`.
        estimates: [f64; 3],
        /// Manipulator 1 (between left robot and body) and 2.
        manipulators: [Manipulator; 2],
    },
    /// On-off PD (eq. 3, 4): `s = kp e + kd e'` with `e = xd - x`.
    Pd(OnOffPd),
}

/// The assembled closed loop. Build it with [`ClosedLoop::from_scenario`].
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    plant: Plant,
    law: Law,
    reference: Reference,
    /// Controller sample period (s); 0 for continuous-time control.
    sample_period: f64,
    /// Start of the run (s).
    t0: f64,
    guards: Vec<GuardId>,
    /// The velocity-noise stream (sampled control with noise only), drawn at each sample.
    noise: Option<VelocityNoise>,
    /// Verification only: thrusters deliver the commands themselves
    /// ([`ClosedLoop::with_proportional_thrusters`]).
    proportional_thrusters: bool,
    /// Verification only: the integrand kinks cut the step ([`ClosedLoop::with_cut_kinks`]).
    cut_kinks: bool,
    /// Indices of the kink guards, saturation and push first (the power depends on the
    /// delivered force).
    kinks: Kinks,
    /// The contact model with stops (`manipulators.stops = true`, free flyers), else `None`:
    /// the flag-only reach.
    contacts: Option<ContactModel>,
    /// The controller's and the plant's coefficients, read off once (see [`describe`]).
    rows: describe::ControlRows,
    /// The PWPF modulator (`thrusters.modulator = "pwpf"`): its filter states `[f1, f2]` (N)
    /// follow the plant state, and the valves switch on them instead of the commands.
    pwpf: Option<oosim_controllers::Pwpf>,
}

/// Indices of the kink guards of a closed loop (at most 8).
#[derive(Debug, Clone, Default)]
struct Kinks {
    saturation: Vec<usize>,
    others: Vec<usize>,
}

impl ClosedLoop {
    /// Assembles the scenario's closed loop. `stream` is added (modulo 2^64) to the
    /// scenario's `sensor.stream` to select the noise stream (0: the scenario as written). Returns the model, its initial integrated state (plant
    /// state relative to the reference, see [`ClosedLoop::plant_state`]; quadratures zero) and
    /// initial mode.
    pub fn from_scenario(
        scenario: &Scenario,
        stream: u64,
    ) -> Result<(Self, Vec<f64>, LoopMode), AssembleError> {
        build::build(scenario, stream)
    }

    /// Verification only: thrusters deliver exactly the commands `c1`, `c2` (eq. 8),
    /// unbounded and bidirectional; not a physical valve. The thruster guards are dropped
    /// (inactive in every mode), so the flow is smooth between reference corners and, with
    /// `thrust_law = "consistent"` and exact masses, every error obeys
    /// `e_i'' = -K_i e_i' - K_i^2 e_i`. For the PD baseline thruster 1 delivers the whole
    /// `s` and thruster 2 nothing. The thrust quadratures (`|u|`, `|u v|`) are then not
    /// kink-resolved and the on-time integrals stay at zero: use this for trajectories only.
    pub fn with_proportional_thrusters(mut self) -> Self {
        self.proportional_thrusters = true;
        self
    }

    /// Verification only: the kinks of the energy and work integrands cut the step
    /// (`GuardKind::Kink`) instead of being handled inside it (`GuardKind::QuadratureKink`),
    /// which is how the closed loop first integrated them; the two must give the same
    /// integrals.
    pub fn with_cut_kinks(mut self) -> Self {
        self.cut_kinks = true;
        self
    }

    /// Verification only: the thrust commands `[c1, c2]` are the constants `c` (N) instead of
    /// the control law's (the manipulators keep theirs), so the valves, or the PWPF
    /// modulator, see a constant input: its pulse train has a closed form.
    pub fn with_constant_thrust_commands(mut self, c: [f64; 2]) -> Self {
        self.rows.fix_thrust_commands(c);
        self
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The control law.
    pub fn law(&self) -> &Law {
        &self.law
    }

    /// The reference trajectory.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// Controller sample period (s), 0 for continuous time.
    pub fn sample_period(&self) -> f64 {
        self.sample_period
    }

    /// Number of plant state components (6 or 2).
    pub fn plant_dim(&self) -> usize {
        match self.plant {
            Plant::FreeFlyers(_) => oosim_plants::free_flyers::DIM,
            Plant::Rigid(_) => oosim_plants::rigid_body::DIM,
        }
    }

    /// The quadratures carried after the plant state, in order.
    pub fn quadratures(&self) -> &'static [Quadrature] {
        match self.plant {
            Plant::FreeFlyers(_) => &Quadrature::FREE_FLYERS,
            Plant::Rigid(_) => &Quadrature::RIGID_BODY,
        }
    }

    /// The state index of quadrature `q`, if this plant carries it.
    pub fn quadrature_index(&self, q: Quadrature) -> Option<usize> {
        self.quadratures()
            .iter()
            .position(|&p| p == q)
            .map(|i| self.plant_dim() + self.filter_dim() + i)
    }

    /// Number of PWPF filter states (2 with `modulator = "pwpf"`, else 0); they follow the
    /// plant state, at indices `plant_dim()..plant_dim() + filter_dim()`.
    pub fn filter_dim(&self) -> usize {
        if self.pwpf.is_some() {
            2
        } else {
            0
        }
    }

    /// The PWPF modulator, if the valves switch on its filter outputs.
    pub fn pwpf(&self) -> Option<&oosim_controllers::Pwpf> {
        self.pwpf.as_ref()
    }

    /// What guard `i` watches.
    pub fn guard_id(&self, i: usize) -> GuardId {
        self.guards[i]
    }

    /// The rates `[d1', d2']` (m/s) of the robot-body distances (zero for the rigid body), from
    /// the integrated state (velocity differences are the same in the reference's frame).
    pub fn distance_rates(&self, x: &[f64]) -> [f64; 2] {
        use oosim_plants::free_flyers::{V0, V1, V2};
        match self.plant {
            Plant::FreeFlyers(_) => [x[V0] - x[V1], x[V2] - x[V0]],
            Plant::Rigid(_) => [0.0; 2],
        }
    }

    /// The contact model, if the stroke ends are stops.
    pub fn contacts(&self) -> Option<ContactModel> {
        self.contacts
    }

    /// The reach `xm` (m) of the manipulators, if the plant has them.
    pub fn reach(&self) -> Option<f64> {
        match self.plant {
            Plant::FreeFlyers(p) => Some(p.reach),
            Plant::Rigid(_) => None,
        }
    }
}
