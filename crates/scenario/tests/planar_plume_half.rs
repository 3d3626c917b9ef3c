//! `scenarios/planar/plume_half_disabled.toml`: a 6 m translation of a plate by three robots
//! where the plume rule leaves robot 1 only its `+x` and `+y` thrusters (no pure torque, no
//! `-x` or `-y` force) and robots 2 and 3 without `+y`. The body still rides its reference (it
//! feels only the manipulators, whose wrench the law sets exactly, and no limit is crossed),
//! each robot stays near its nominal pose, and the impulse is within 1.5 of the momentum
//! bound: the assembly of 570 kg must reach 0.2 m/s and stop, `2 M v = 228 N s`
//! (docs/planar.md, "The plume-half case").

use oosim_hybrid::{EventKind, EventRecord, Observer, Simulator, StepView};
use oosim_scenario::planar::{PlanarGuard, PlanarLoop, PlanarScenario};

#[derive(Default)]
struct Watch {
    body_error: [f64; 3],
    robot_offset: f64,
    robot_attitude: f64,
    limit_events: u64,
    buf: Vec<f64>,
}

impl Watch {
    fn look(&mut self, model: &PlanarLoop, t: f64, x: &[f64]) {
        let d = model.desired_at(t, x);
        for (e, (xi, di)) in self.body_error.iter_mut().zip(x.iter().zip(d)) {
            *e = e.max((xi - di).abs());
        }
        let plant = model.plant();
        for j in 0..plant.robot_count() {
            let nominal = plant.nominal_robot_pose([x[0], x[1], x[2]], j);
            let k = 6 * (j + 1);
            let offset = (x[k] - nominal[0]).hypot(x[k + 1] - nominal[1]);
            self.robot_offset = self.robot_offset.max(offset);
            self.robot_attitude = self.robot_attitude.max((x[k + 2] - nominal[2]).abs());
        }
    }
}

impl Observer<PlanarLoop> for Watch {
    fn on_step(&mut self, s: &StepView<'_, PlanarLoop>) {
        let mut buf = std::mem::take(&mut self.buf);
        buf.resize(s.model().initial_state(0.0).len(), 0.0);
        for t in [0.5 * (s.t0() + s.t1()), s.t1()] {
            s.state_at(t, &mut buf);
            self.look(s.model(), t, &buf);
        }
        self.buf = buf;
    }

    fn on_event(&mut self, e: &EventRecord<'_, PlanarLoop>) {
        if let EventKind::Guard { guard, .. } = e.kind {
            if matches!(
                e.model.guard_ids()[guard],
                PlanarGuard::ForceLimit(_) | PlanarGuard::TorqueLimit(_) | PlanarGuard::Reach(_)
            ) {
                self.limit_events += 1;
            }
        }
        self.look(e.model, e.t, e.x_after);
    }
}

#[test]
fn plume_half_case_tracks_its_reference_within_the_momentum_bound() {
    let path = "../../scenarios/planar/plume_half_disabled.toml";
    let text = std::fs::read_to_string(path).unwrap();
    let s = PlanarScenario::from_toml_str(&text, path).unwrap_or_else(|e| panic!("{e}"));
    let (mut model, mut mode) = PlanarLoop::new(s.to_setup()).unwrap();
    assert_eq!(
        model.enabled()[0],
        vec![2, 3, 6, 7],
        "robot 1 keeps +x and +y"
    );
    let mut z = model.initial_state(0.0);
    let mut watch = Watch::default();
    let mut sim = Simulator::new(s.solver_config());
    let out = sim
        .run(&mut model, 0.0, &mut z, &mut mode, s.duration, &mut watch)
        .unwrap();
    assert_eq!(out.t, s.duration);
    assert_eq!(watch.limit_events, 0);
    assert!(
        watch.body_error.iter().all(|e| *e < 1e-9),
        "{:?}",
        watch.body_error
    );
    assert!(
        watch.robot_offset < 0.15 && watch.robot_attitude < 0.06,
        "robots {} m, {} rad from nominal",
        watch.robot_offset,
        watch.robot_attitude
    );
    let impulse: f64 = (0..3)
        .flat_map(|j| (0..model.enabled()[j].len()).map(move |k| (j, k)))
        .map(|(j, k)| z[model.impulse_index(j, k)])
        .sum();
    let bound = 2.0 * 570.0 * 0.2;
    assert!(
        impulse >= bound && impulse < 1.5 * bound,
        "impulse {impulse} N s against {bound}"
    );
}
