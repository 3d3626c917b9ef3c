//! Building the planar closed loop from its parts: plume rule, allocations, valves, guards.

use oosim_controllers::planar::{
    AllocatedThruster, Allocation, AllocationConfig, PlanarBackstepping, PlanarPd, WheelLaw,
    WrenchShare, MAX_ALLOCATED,
};
use oosim_controllers::{ControllerError, Reference, Side, Thruster, ThrusterConfig};
use oosim_plants::planar::{
    plume_check, Disabled, PlanarError, PlanarPlant, PlumeCone, RigidAssembly, ThrusterMount,
};

use super::model::{PlanarGuard, PlanarMode};

/// One robot's thrusters: where they sit and their valves.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotThrusters {
    /// The mounts, in the robot frame.
    pub mounts: Vec<ThrusterMount>,
    /// One valve per mount: its `force` must equal the mount's; `trigger` and `hysteresis`
    /// feed the allocation's deadband and switching cost, `min_on_time`, `lag` and `isp` act
    /// on the valve.
    pub valves: Vec<ThrusterConfig>,
}

/// Everything the planar closed loop is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarSetup {
    /// The plant.
    pub plant: PlanarPlant,
    /// Thrusters per robot (same order as the plant's robots).
    pub thrusters: Vec<RobotThrusters>,
    /// The exhaust cone of the plume rule.
    pub plume: PlumeCone,
    /// The allocation's torque length and propellant weight (every robot).
    pub allocation: AllocationConfig,
    /// The control law.
    pub controller: PlanarControl,
    /// The body's references for `x`, `y` and `theta` (m, m, rad).
    pub references: [Reference; 3],
    /// Per robot: its wheel's unloading gain `ku` (1/s, >= 0; ignored without a wheel). Empty:
    /// every gain 0.
    pub wheel_unload_gains: Vec<f64>,
}

/// The planar control laws (docs/planar.md).
#[derive(Debug, Clone, PartialEq)]
pub enum PlanarControl {
    /// Backstepping: manipulators at the grasps, one allocation per robot.
    Backstepping(PlanarBackstepping),
    /// The on-off PD baseline: the body and robots locked into one rigid assembly, its wrench
    /// command allocated over every robot's enabled thrusters.
    Pd(PlanarPd),
}

/// The law as the loop runs it.
#[derive(Debug, Clone)]
pub(super) enum Law {
    Backstepping(PlanarBackstepping),
    Pd(Box<PdParts>),
}

/// The PD baseline's parts: the law, the locked assembly, and the split of its wrench per
/// robot when the robots keep more thrusters than one exhaustive allocation takes.
#[derive(Debug, Clone)]
pub(super) struct PdParts {
    pub(super) law: PlanarPd,
    pub(super) assembly: RigidAssembly,
    /// `None`: one allocation over all enabled thrusters (at most [`MAX_ALLOCATED`]);
    /// `Some`: one per robot, each on its share.
    pub(super) share: Option<WrenchShare>,
}

/// Why a planar setup cannot be assembled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// A plant parameter.
    #[error(transparent)]
    Plant(#[from] PlanarError),
    /// A controller, valve or allocation parameter, with the robot it belongs to.
    #[error("robot {robot}: {source}")]
    Controller {
        /// The robot (0-based).
        robot: usize,
        /// What is wrong.
        source: ControllerError,
    },
    /// The thruster lists do not match the robots.
    #[error("{0}")]
    Layout(String),
}

/// The planar closed loop (the model the DP5 engine runs).
#[derive(Debug, Clone)]
pub struct PlanarLoop {
    pub(super) plant: PlanarPlant,
    pub(super) law: Law,
    pub(super) references: [Reference; 3],
    /// Per robot: the enabled thrusters' indices into its mount list.
    pub(super) enabled: Vec<Vec<usize>>,
    /// Per robot: the enabled mounts (same order as `enabled`).
    pub(super) mounts: Vec<Vec<ThrusterMount>>,
    /// Per allocation group: its thrusters as `(robot, enabled index)`. Backstepping and the
    /// PD's per-robot split: group `j` is robot `j`'s enabled thrusters; the PD's single
    /// allocation: one group of every enabled thruster, robot by robot.
    pub(super) groups: Vec<Vec<(usize, usize)>>,
    /// Per group: the precomputed allocation over its thrusters.
    pub(super) allocations: Vec<Allocation>,
    /// The thrusters the plume rule disabled, and why.
    pub(super) disabled: Vec<Disabled>,
    /// The guards, in index order.
    pub(super) guards: Vec<PlanarGuard>,
    /// Per robot: the first quadrature index of its enabled thrusters.
    pub(super) first_thruster: Vec<usize>,
    /// Number of enabled thrusters over all robots.
    pub(super) thruster_total: usize,
    /// Valve configs of the enabled thrusters, robot by robot, as given.
    pub(super) valve_configs: Vec<Vec<ThrusterConfig>>,
    /// Per robot: its wheel's law (torque limit and unloading gain), `None` without a wheel.
    pub(super) wheel_laws: Vec<Option<WheelLaw>>,
}

impl PlanarLoop {
    /// Validates and assembles `setup`, applying the plume rule. Returns the loop and its
    /// initial mode (every valve closed, the empty subset, the first reference piece).
    pub fn new(setup: PlanarSetup) -> Result<(Self, PlanarMode), SetupError> {
        let PlanarSetup {
            plant,
            thrusters,
            plume,
            allocation,
            controller,
            references,
            wheel_unload_gains,
        } = setup;
        plant.validate()?;
        plume.validate()?;
        let n = plant.robot_count();
        if thrusters.len() != n {
            return Err(SetupError::Layout(format!(
                "{} thruster lists for {n} robots",
                thrusters.len()
            )));
        }
        let ctl_err = |source| SetupError::Controller { robot: 0, source };
        if matches!(controller, PlanarControl::Pd(_)) && plant.wheel_count() > 0 {
            return Err(SetupError::Layout(
                "reaction wheels need the backstepping controller (the on-off PD baseline allocates over thrusters only)".into(),
            ));
        }
        let mut wheel_laws = Vec::with_capacity(n);
        for (j, r) in plant.robots.iter().enumerate() {
            let law = r.wheel.map(|w| WheelLaw {
                torque_limit: w.torque_limit,
                unload_gain: wheel_unload_gains.get(j).copied().unwrap_or(0.0),
            });
            if let Some(l) = &law {
                l.validate()
                    .map_err(|source| SetupError::Controller { robot: j, source })?;
            }
            wheel_laws.push(law);
        }
        match &controller {
            PlanarControl::Backstepping(c) => c.validate(n).map_err(ctl_err)?,
            PlanarControl::Pd(c) => c.validate().map_err(ctl_err)?,
        }
        for r in &references {
            r.validate().map_err(ctl_err)?;
        }
        let mounts: Vec<Vec<ThrusterMount>> = thrusters.iter().map(|t| t.mounts.clone()).collect();
        let disabled = plume_check(&plant, &mounts, &plume);
        let mut enabled = Vec::with_capacity(n);
        let mut valve_configs = Vec::with_capacity(n);
        let mut valves = Vec::with_capacity(n);
        let mut first_thruster = Vec::with_capacity(n);
        let mut total = 0;
        for (j, t) in thrusters.iter().enumerate() {
            if t.valves.len() != t.mounts.len() {
                return Err(SetupError::Layout(format!(
                    "robot {j}: {} valves for {} thrusters",
                    t.valves.len(),
                    t.mounts.len()
                )));
            }
            let on: Vec<usize> = (0..t.mounts.len())
                .filter(|&k| !disabled.iter().any(|d| d.robot == j && d.thruster == k))
                .collect();
            let err = |source| SetupError::Controller { robot: j, source };
            let mut robot_valves = Vec::with_capacity(on.len());
            for &k in &on {
                let (m, v) = (&t.mounts[k], &t.valves[k]);
                v.validate().map_err(err)?;
                if v.force != m.force {
                    return Err(SetupError::Layout(format!(
                        "robot {j} thruster {k}: valve force {} N differs from the mount's {} N",
                        v.force, m.force
                    )));
                }
                robot_valves.push(Thruster::new(Self::valve_of(v), Side::Left).map_err(err)?);
            }
            valve_configs.push(on.iter().map(|&k| t.valves[k]).collect::<Vec<_>>());
            first_thruster.push(total);
            total += on.len();
            valves.push(robot_valves);
            enabled.push(on);
        }
        let enabled_mounts: Vec<Vec<ThrusterMount>> = enabled
            .iter()
            .zip(&thrusters)
            .map(|(on, t)| on.iter().map(|&k| t.mounts[k]).collect())
            .collect();
        let per_robot: Vec<Vec<(usize, usize)>> = enabled
            .iter()
            .enumerate()
            .map(|(j, on)| (0..on.len()).map(|k| (j, k)).collect())
            .collect();
        let (law, groups) = match controller {
            PlanarControl::Backstepping(c) => (Law::Backstepping(c), per_robot),
            PlanarControl::Pd(c) => {
                let assembly = RigidAssembly::new(&plant);
                if total <= MAX_ALLOCATED {
                    let union = per_robot.into_iter().flatten().collect();
                    let parts = PdParts {
                        law: c,
                        assembly,
                        share: None,
                    };
                    (Law::Pd(Box::new(parts)), vec![union])
                } else {
                    let share = Some(WrenchShare::new(&assembly));
                    let parts = PdParts {
                        law: c,
                        assembly,
                        share,
                    };
                    (Law::Pd(Box::new(parts)), per_robot)
                }
            }
        };
        // Each thruster's wrench as its group's allocation sees it: on its robot (robot
        // frame) per robot, on the assembly (body frame, about the combined centre) for the
        // PD's single allocation.
        let mut allocations = Vec::with_capacity(groups.len());
        for members in &groups {
            let robot = members.first().map_or(0, |m| m.0);
            let mut alloc_in = Vec::with_capacity(members.len());
            for &(j, k) in members {
                let (m, v) = (&enabled_mounts[j][k], &valve_configs[j][k]);
                let wrench = match &law {
                    Law::Pd(p) if p.share.is_none() => p.assembly.body_wrench(j, m.wrench()),
                    _ => m.wrench(),
                };
                alloc_in.push(AllocatedThruster {
                    wrench,
                    force: m.force,
                    trigger: v.trigger,
                    hysteresis: v.hysteresis,
                });
            }
            allocations.push(
                Allocation::new(&alloc_in, allocation)
                    .map_err(|source| SetupError::Controller { robot, source })?,
            );
        }
        let pd = matches!(law, Law::Pd(_));
        let mut guards = Vec::new();
        for (g, members) in groups.iter().enumerate() {
            if !members.is_empty() {
                guards.push(PlanarGuard::Allocation(g, 0));
                guards.push(PlanarGuard::Allocation(g, 1));
            }
        }
        // Locked arms (PD) carry no manipulator force and never change their reach.
        if !pd {
            for j in 0..n {
                guards.push(PlanarGuard::ManipulatorPower(j));
                guards.push(PlanarGuard::ForceLimit(j));
                if plant.robots[j].torque_limit.is_some() {
                    guards.push(PlanarGuard::TorqueLimit(j));
                }
            }
        }
        for (j, on) in enabled.iter().enumerate() {
            for k in 0..on.len() {
                guards.push(PlanarGuard::ThrusterPower(j, k));
            }
        }
        if !pd {
            for j in 0..n {
                guards.push(PlanarGuard::Reach(j));
            }
        }
        for (j, r) in plant.robots.iter().enumerate() {
            if let Some(w) = r.wheel {
                guards.push(PlanarGuard::WheelTorqueLimit(j));
                if w.momentum_limit.is_some() {
                    guards.push(PlanarGuard::WheelFull(j));
                    guards.push(PlanarGuard::WheelUnloads(j));
                }
            }
        }
        let mode = PlanarMode {
            subsets: vec![0; groups.len()],
            slots: vec![0; groups.len()],
            flipped: vec![false; groups.len()],
            valves,
            segment_end: f64::INFINITY,
            wheels_full: vec![0; n],
        };
        let lp = Self {
            plant,
            law,
            references,
            enabled,
            mounts: enabled_mounts,
            groups,
            allocations,
            disabled,
            guards,
            first_thruster,
            thruster_total: total,
            valve_configs,
            wheel_laws,
        };
        Ok((lp, mode))
    }

    /// The allocation groups: per group, its thrusters as `(robot, enabled index)` (0-based).
    /// Backstepping, and the PD baseline with more than 12 enabled thrusters in all, have one
    /// group per robot (group `j` = robot `j`'s enabled thrusters); the PD baseline with at
    /// most 12 has one group of every enabled thruster.
    pub fn allocation_groups(&self) -> &[Vec<(usize, usize)>] {
        &self.groups
    }

    /// Whether the loop runs the on-off PD baseline (the body and robots locked rigidly).
    pub fn is_pd(&self) -> bool {
        matches!(self.law, Law::Pd(_))
    }

    /// The valve the closed loop drives for a thruster: the allocation decides its command
    /// (0 or 1), so the valve keeps the force, minimum on-time, lag and Isp and compares the
    /// command with 1/2 (its own trigger and hysteresis are the allocation's).
    fn valve_of(v: &ThrusterConfig) -> ThrusterConfig {
        ThrusterConfig {
            trigger: 0.5,
            hysteresis: 0.0,
            ..*v
        }
    }

    /// The plant.
    pub fn plant(&self) -> &PlanarPlant {
        &self.plant
    }

    /// The thrusters the plume rule disabled, and what their plumes meet.
    pub fn disabled(&self) -> &[Disabled] {
        &self.disabled
    }

    /// Per robot, the indices (into its thruster list) of the enabled thrusters.
    pub fn enabled(&self) -> &[Vec<usize>] {
        &self.enabled
    }

    /// The guards in index order.
    pub fn guard_ids(&self) -> &[PlanarGuard] {
        &self.guards
    }

    /// The valve configuration of robot `j`'s `k`-th enabled thruster, as given.
    pub fn valve_config(&self, j: usize, k: usize) -> &ThrusterConfig {
        &self.valve_configs[j][k]
    }

    /// The body's desired pose `(x, y, theta)` (m, m, rad) at `t` (s), from the references.
    pub fn desired_at(&self, t: f64, _z: &[f64]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.references[a].position(t))
    }

    /// The nominal initial state (body at rest at the references' start, robots at their
    /// nominal poses), with the quadratures at zero; length [`oosim_hybrid::HybridModel::dim`].
    pub fn initial_state(&self, t0: f64) -> Vec<f64> {
        let pose = [0, 1, 2].map(|a| self.references[a].position(t0));
        let mut z = self.plant.nominal_state(pose);
        z.resize(self.plant.dim() + self.quadrature_count(), 0.0);
        z
    }

    /// Number of quadratures: impulse and on-time per enabled thruster, then thruster work,
    /// manipulator energy (without and with recuperation) and the squared body errors
    /// (position, attitude).
    pub fn quadrature_count(&self) -> usize {
        2 * self.thruster_total + 5
    }

    /// Index of enabled thruster `(j, k)`'s impulse (N s); its on-time (s) follows.
    pub fn impulse_index(&self, j: usize, k: usize) -> usize {
        self.plant.dim() + 2 * (self.first_thruster[j] + k)
    }

    /// Index of the thruster work `integral sum |p_k| dt` (J).
    pub fn work_index(&self) -> usize {
        self.plant.dim() + 2 * self.thruster_total
    }

    /// Index of the manipulator energy `integral sum max(P_j, 0) dt` (J); the recuperated
    /// `integral sum P_j dt` follows, then `integral ex^2 + ey^2 dt` (m^2 s) and
    /// `integral etheta^2 dt` (rad^2 s).
    pub fn manipulator_energy_index(&self) -> usize {
        self.work_index() + 1
    }
}
