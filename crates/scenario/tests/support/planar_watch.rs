//! What a planar run showed, watched at every accepted step's end and midpoint and at every
//! event: reach and limit events, the least reach margin, the body's largest pose error, the
//! robots' largest departures from their nominal poses and the impulse (shared by the planar
//! integration tests).
#![allow(dead_code)]

use oosim_hybrid::{EventKind, EventRecord, Observer, Simulator, StepView};
use oosim_scenario::planar::{PlanarGuard, PlanarLoop, PlanarScenario};

/// What a run showed: reach events, manipulator force and torque limit crossings, the least reach margin (m) and the largest body pose
/// error (m for x and y, rad for theta) over every accepted step's end and midpoint.
#[derive(Debug, Clone, Default)]
pub struct Bounds {
    pub reach_events: u64,
    pub limit_events: u64,
    pub min_reach_margin: f64,
    pub max_pose_error: [f64; 3],
    /// The largest distance (m) and attitude difference (rad) of a robot from its nominal pose.
    pub max_robot_offset: f64,
    pub max_robot_attitude: f64,
    /// The thrusters' total impulse at the end (N s).
    pub impulse: f64,
    pub t_end: f64,
}

struct Watch {
    reach: Vec<f64>,
    bounds: Bounds,
    buf: Vec<f64>,
}

impl Watch {
    fn look(&mut self, model: &PlanarLoop, t: f64, x: &[f64]) {
        for (j, reach) in self.reach.iter().enumerate() {
            let lever = model.plant().grasp_lever(x, j);
            let margin = reach - lever[0].hypot(lever[1]);
            self.bounds.min_reach_margin = self.bounds.min_reach_margin.min(margin);
        }
        let d = model.desired_at(t, x);
        for (e, (xi, di)) in self.bounds.max_pose_error.iter_mut().zip(x.iter().zip(d)) {
            *e = e.max((xi - di).abs());
        }
        let plant = model.plant();
        for j in 0..plant.robot_count() {
            let nominal = plant.nominal_robot_pose([x[0], x[1], x[2]], j);
            let k = 6 * (j + 1);
            let b = &mut self.bounds;
            b.max_robot_offset = b
                .max_robot_offset
                .max((x[k] - nominal[0]).hypot(x[k + 1] - nominal[1]));
            b.max_robot_attitude = b.max_robot_attitude.max((x[k + 2] - nominal[2]).abs());
        }
    }
}

impl Observer<PlanarLoop> for Watch {
    fn on_step(&mut self, s: &StepView<'_, PlanarLoop>) {
        let mut buf = std::mem::take(&mut self.buf);
        for t in [0.5 * (s.t0() + s.t1()), s.t1()] {
            s.state_at(t, &mut buf);
            self.look(s.model(), t, &buf);
        }
        self.buf = buf;
    }

    fn on_event(&mut self, e: &EventRecord<'_, PlanarLoop>) {
        if let EventKind::Guard { guard, .. } = e.kind {
            match e.model.guard_ids()[guard] {
                PlanarGuard::Reach(_) => self.bounds.reach_events += 1,
                PlanarGuard::ForceLimit(_) | PlanarGuard::TorqueLimit(_) => {
                    self.bounds.limit_events += 1
                }
                _ => {}
            }
        }
        self.look(e.model, e.t, e.x_after);
    }
}

/// Runs `s` to its end (or to the solver's failure) and reports what [`Watch`] saw.
pub fn run(s: &PlanarScenario) -> Result<Bounds, String> {
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).expect("assembles");
    let mut z = model.initial_state(0.0);
    let mut watch = Watch {
        reach: s.plant.robots.iter().map(|r| r.reach).collect(),
        bounds: Bounds {
            min_reach_margin: f64::INFINITY,
            ..Bounds::default()
        },
        buf: vec![0.0; z.len()],
    };
    let mut sim = Simulator::new(s.solver_config());
    let out = sim.run(&mut model, 0.0, &mut z, &mut mode, s.duration, &mut watch);
    watch.bounds.t_end = match out {
        Ok(o) => o.t,
        Err(e) => return Err(format!("{e}")),
    };
    watch.bounds.impulse = (0..model.enabled().len())
        .flat_map(|j| (0..model.enabled()[j].len()).map(move |k| (j, k)))
        .map(|(j, k)| z[model.impulse_index(j, k)])
        .sum();

    Ok(watch.bounds)
}
