//! From a validated [`Scenario`] to the closed loop, its initial state and mode.

use oosim_controllers::{
    Backstepping, ControllerError, Manipulator, OnOffPd, Pwpf, Reference, Side, Thruster,
    ThrusterConfig, VelocityNoise,
};
use oosim_plants::{FreeFlyers, PlantError, RigidBody};

use super::contact::ContactModel;
use super::{ClosedLoop, GuardId, Law, LoopMode, Plant};
use crate::config::{Contact, ControllerConfig, Modulator, PlantConfig, ReferenceConfig, Scenario};

/// Why a scenario could not be assembled. The loader's validation catches these first with a
/// file position; this is the backstop for scenarios built in code.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AssembleError {
    /// A plant parameter is out of range.
    #[error("plant: {0}")]
    Plant(#[from] PlantError),
    /// A controller, valve, manipulator, reference or sensor parameter is out of range.
    #[error("controller: {0}")]
    Controller(#[from] ControllerError),
    /// A combination the closed loop does not define.
    #[error("{0}")]
    Combination(&'static str),
}

pub(super) fn build(
    s: &Scenario,
    stream: u64,
) -> Result<(ClosedLoop, Vec<f64>, LoopMode), AssembleError> {
    let plant = match &s.plant {
        PlantConfig::FreeFlyers(p) => {
            Plant::FreeFlyers(FreeFlyers::new(p.body_mass, p.robot_masses, p.reach)?)
        }
        PlantConfig::RigidBody(p) => Plant::Rigid(RigidBody::new(p.body_mass)?),
    };
    let reference = match &s.reference {
        ReferenceConfig::Trapezoid(r) => {
            Reference::trapezoid(r.accel, r.ramp_time, r.cruise_time, r.start, 0.0)?
        }
        ReferenceConfig::Sine(r) => Reference::sine(r.amplitude, r.omega, r.phase, r.offset)?,
        ReferenceConfig::Hold(r) => Reference::hold(r.position)?,
        ReferenceConfig::Waypoints(r) => match (&r.times, &r.positions) {
            (Some(t), Some(x)) => Reference::waypoints(t.clone(), x.clone(), r.velocities.clone())?,
            _ => {
                return Err(AssembleError::Combination(
                    "reference.kind = \"waypoints\" needs `times` and `positions` (the loader reads `file` into them)",
                ))
            }
        },
    };
    let mut preload = 0.0;
    let (law, sample_period, limit) = match (&s.controller, &plant) {
        (ControllerConfig::Backstepping(c), Plant::FreeFlyers(p)) => {
            let estimates = c.estimates(p.masses())?;
            preload = c.preload;
            let manipulators = [
                Manipulator::new(c.manipulator_efficiency[0], c.manipulator_force_limit)?,
                Manipulator::new(c.manipulator_efficiency[1], c.manipulator_force_limit)?,
            ];
            let law = Law::Backstepping {
                controller: Backstepping::new(c.gains, c.thrust_law)?,
                estimates,
                manipulators,
            };
            (law, c.sample_period, c.manipulator_force_limit)
        }
        (ControllerConfig::PdOnOff(c), Plant::Rigid(_)) => (Law::Pd(OnOffPd::new(c.kp, c.kd)?), c.sample_period, None),
        (ControllerConfig::Backstepping(_), Plant::Rigid(_)) => {
            return Err(AssembleError::Combination(
                "backstepping needs manipulators: use plant.kind = \"free_flyers\" (or pd_on_off for a rigid body)",
            ))
        }
        (ControllerConfig::PdOnOff(_), Plant::FreeFlyers(_)) => {
            return Err(AssembleError::Combination(
                "pd_on_off drives a rigid assembly: use plant.kind = \"rigid_body\" (or backstepping for free flyers)",
            ))
        }
    };
    if !(sample_period.is_finite() && sample_period >= 0.0) {
        return Err(AssembleError::Combination(
            "sample_period must be finite and >= 0 s",
        ));
    }
    let t = &s.thrusters;
    let valve = |i: usize| ThrusterConfig {
        force: t.force.get(i),
        trigger: t.trigger.get(i),
        hysteresis: t.hysteresis,
        min_on_time: t.min_on_time,
        lag: t.lag[i],
        isp: t.isp,
    };
    let pwpf = match t.modulator {
        Modulator::Relay => None,
        Modulator::Pwpf => {
            if sample_period > 0.0 {
                return Err(AssembleError::Combination(
                    "thrusters.modulator = \"pwpf\" needs continuous-time control (controller.sample_period = 0)",
                ));
            }
            Some(Pwpf::new(t.km, t.tau, t.u_on, t.u_off)?)
        }
    };
    // With the PWPF modulator the valve's Schmitt trigger acts on the filter output.
    let valve = |i: usize| pwpf.map_or(valve(i), |p| p.valve(valve(i)));
    let thrusters = [
        Thruster::new(valve(0), Side::Left)?,
        Thruster::new(valve(1), Side::Right)?,
    ];
    let variance = s.sensor.velocity_noise_variance;
    let noise = if variance > 0.0 {
        if sample_period == 0.0 {
            return Err(AssembleError::Combination(
                "velocity noise needs a sampled controller: set controller.sample_period > 0",
            ));
        }
        // The run's extra stream (an API caller's) is added to the scenario's own.
        let stream = s.sensor.stream.wrapping_add(stream);
        Some(VelocityNoise::new(variance, s.sensor.seed, stream)?)
    } else {
        None
    };

    let m = &s.manipulators;
    let contacts = match plant {
        Plant::FreeFlyers(_) if m.stops => {
            if !(0.0..=1.0).contains(&m.restitution) {
                return Err(AssembleError::Combination(
                    "manipulators.restitution must be in [0, 1]",
                ));
            }
            Some(ContactModel {
                push: m.contact == Contact::Push,
                restitution: m.restitution,
            })
        }
        Plant::FreeFlyers(_) if m.contact == Contact::Push => {
            return Err(AssembleError::Combination(
                "manipulators.contact = \"push\" needs manipulators.stops = true",
            ))
        }
        _ => None,
    };
    if !preload.is_finite() {
        return Err(AssembleError::Combination(
            "controller.preload must be finite",
        ));
    }
    let push = contacts.is_some_and(|c| c.push);
    let continuous = sample_period == 0.0;
    let mut guards = Vec::new();
    if continuous {
        guards.extend([GuardId::Thruster(0), GuardId::Thruster(1)]);
    }
    let init = s.initial_state();
    let mut x = match plant {
        Plant::FreeFlyers(_) => {
            guards.extend([
                GuardId::ForceSign(0),
                GuardId::ForceSign(1),
                GuardId::RelativeVelocitySign(0),
                GuardId::RelativeVelocitySign(1),
                GuardId::VelocityKink(0),
                GuardId::VelocityKink(1),
            ]);
            if limit.is_some() {
                guards.extend([GuardId::Saturation(0), GuardId::Saturation(1)]);
            }
            if push {
                guards.extend([GuardId::Push(0), GuardId::Push(1)]);
            }
            guards.push(GuardId::BodyErrorExtremum);
            if contacts.is_some() {
                guards.extend([GuardId::Stop(0), GuardId::Stop(1)]);
            } else {
                guards.extend([GuardId::Reach(0), GuardId::Reach(1)]);
            }
            vec![init.x0, init.v0, init.x1, init.v1, init.x2, init.v2]
        }
        Plant::Rigid(_) => {
            guards.extend([GuardId::VelocityKink(0), GuardId::BodyErrorExtremum]);
            vec![init.x0, init.v0]
        }
    };
    let kinks = super::Kinks {
        saturation: (0..guards.len())
            .filter(|&i| matches!(guards[i], GuardId::Saturation(_) | GuardId::Push(_)))
            .collect(),
        others: (0..guards.len())
            .filter(|&i| {
                matches!(
                    guards[i],
                    GuardId::ForceSign(_)
                        | GuardId::RelativeVelocitySign(_)
                        | GuardId::VelocityKink(_)
                )
            })
            .collect(),
    };
    let mut rows = super::describe::ControlRows::new(&plant, &law);
    if preload != 0.0 {
        rows.add_preload(preload, &law);
    }
    let model = ClosedLoop {
        rows,
        plant,
        law,
        reference,
        sample_period,
        t0: 0.0,
        guards,
        noise,
        proportional_thrusters: false,
        cut_kinks: false,
        kinks,
        pwpf,
        contacts,
    };
    let mode = LoopMode {
        thrusters,
        held: None,
        samples: 0,
        segment_end: f64::INFINITY,
        force_positive: [true; 2],
        relative_velocity_positive: [true; 2],
        velocity_positive: [true; 2],
        saturation: [0; 2],
        contact: [super::ContactState::Stroke; 2],
        pressing: [true; 2],
        series: [0; 2],
        accumulation: [None; 2],
    };
    // The integrator carries the state relative to the reference (see `plant_state`).
    // PWPF filter states (at rest) and quadratures start at zero.
    x.resize(oosim_hybrid::HybridModel::dim(&model), 0.0);
    let x = model.integrated_state(0.0, &x, &mode);
    Ok((model, x, mode))
}
