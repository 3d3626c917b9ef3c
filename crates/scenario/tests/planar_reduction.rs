//! The reduction: the planar family laid along one line (two robots on the body's x axis,
//! thrusters along +-x, the inward ones disabled by the plume rule, theta held at 0) gives
//! the one-dimensional paper trapezoid runs: under backstepping (fig05_06) the same thruster
//! switching times and the same impulse, thruster work and manipulator energy; under the
//! on-off PD baseline on the locked assembly (fig11ac_pd_trapezoid) the same switching times,
//! impulse and thruster work.

#[path = "support/planar.rs"]
mod planar;
#[path = "support/switchings.rs"]
mod switchings;

use oosim_hybrid::{EventRecord, Observer, Simulator};
use oosim_plants::planar::{Disabled, PlumeHit};
use oosim_scenario::planar::{PlanarLoop, PlanarScenario};
use oosim_scenario::Scenario;
use planar::robot_pose_offsets;
use switchings::{after_start, max_gap, rel, thruster_switchings, Switching};

/// A planar file, loaded and checked as `oosim run` does.
fn collinear(name: &str) -> PlanarScenario {
    planar::load(name).0
}

/// Delivered switchings `(t, robot, on)` from the valves' states on both sides of each event.
#[derive(Default)]
struct Switchings(Vec<Switching>);

impl Observer<PlanarLoop> for Switchings {
    fn on_event(&mut self, e: &EventRecord<'_, PlanarLoop>) {
        for (j, (before, after)) in e
            .mode_before
            .valves
            .iter()
            .zip(&e.mode_after.valves)
            .enumerate()
        {
            for (b, a) in before.iter().zip(after) {
                if b.is_firing() != a.is_firing() {
                    self.0.push((e.t, j, a.is_firing()));
                }
            }
        }
    }
    fn wants_steps(&self) -> bool {
        false
    }
}

/// The 1-D paper file `name`'s switchings `(t, thruster, on)` and its impulse, thruster work
/// and manipulator energy, run at `rtol`, `atol`.
fn one_dimensional(name: &str, rtol: f64, atol: f64) -> (Vec<Switching>, [f64; 3]) {
    let text = std::fs::read_to_string(format!("../../scenarios/paper/{name}.toml")).unwrap();
    let mut s = Scenario::from_toml_str(&text, name)
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario;
    s.solver.rtol = rtol;
    s.solver.atol = atol;
    let (events, m) = thruster_switchings(&s);
    (
        events,
        [m.thruster_impulse, m.thruster_work, m.manipulator_energy],
    )
}

/// The planar run reduces to the 1-D one: the same switchings after `t = 0` in the same
/// order, within 1e-8 s, and each figure `(name, planar, 1-D)` (impulse N s, thruster work J,
/// manipulator energy J) within 1e-9 relative.
fn assert_reduces(
    label: &str,
    got: &[Switching],
    want: &[Switching],
    figures: &[(&str, f64, f64)],
) {
    let worst = max_gap(&after_start(got), &after_start(want));
    let rels: Vec<String> = figures
        .iter()
        .map(|&(name, a, b)| format!("{name} {:e}", rel(a, b)))
        .collect();
    eprintln!(
        "{label}: {} switchings, worst time difference {worst:e} s; relative: {}",
        got.len(),
        rels.join(", ")
    );
    assert!(worst < 1e-8, "worst switching-time difference {worst} s");
    for &(name, a, b) in figures {
        assert!(rel(a, b) < 1e-9, "{name} {a} vs {b}");
    }
}

#[test]
fn collinear_planar_run_reduces_to_the_one_dimensional_trapezoid() {
    let file = collinear("collinear_fig05_06");
    let (mut model, mut mode) = PlanarLoop::new(file.to_setup()).unwrap();
    assert_outward_thrusters_only(&model);
    let mut z = model.initial_state(0.0);
    let config = file.solver_config();
    let mut obs = Switchings::default();
    let mut sim = Simulator::new(config);
    sim.run(&mut model, 0.0, &mut z, &mut mode, 100.0, &mut obs)
        .unwrap();
    let (want, figures) = one_dimensional("fig05_06_trapezoid", file.solver.rtol, file.solver.atol);
    let impulse: f64 = (0..2).map(|j| z[model.impulse_index(j, 0)]).sum();
    assert_reduces(
        "backstepping",
        &obs.0,
        &want,
        &[
            ("impulse", impulse, figures[0]),
            ("work", z[model.work_index()], figures[1]),
            (
                "manipulator energy",
                z[model.manipulator_energy_index()],
                figures[2],
            ),
        ],
    );
}

/// The on-off PD baseline laid along x: the locked 580 kg assembly with its two enabled
/// thrusters in one allocation is the 1-D rigid body of Fig. 11 (a, c) on the same PD, with
/// the same 0.1 s minimum on-time.
#[test]
fn collinear_planar_pd_reduces_to_the_one_dimensional_pd_trapezoid() {
    let file = collinear("collinear_fig11ac_pd");
    let (mut model, mut mode) = PlanarLoop::new(file.to_setup()).unwrap();
    assert!(model.is_pd());
    assert_outward_thrusters_only(&model);
    // One allocation over both robots' enabled thrusters.
    assert_eq!(model.allocation_groups(), [vec![(0, 0), (1, 0)]]);
    let mut z = model.initial_state(0.0);
    let mut obs = Switchings::default();
    let mut sim = Simulator::new(file.solver_config());
    sim.run(&mut model, 0.0, &mut z, &mut mode, 100.0, &mut obs)
        .unwrap();
    let (want, figures) =
        one_dimensional("fig11ac_pd_trapezoid", file.solver.rtol, file.solver.atol);
    let impulse: f64 = (0..2).map(|j| z[model.impulse_index(j, 0)]).sum();
    assert_reduces(
        "PD",
        &obs.0,
        &want,
        &[
            ("impulse", impulse, figures[0]),
            ("work", z[model.work_index()], figures[1]),
        ],
    );
    // Locked arms: no manipulator energy, and every robot still on its nominal pose.
    assert_eq!(z[model.manipulator_energy_index()], 0.0);
    let offsets = robot_pose_offsets(&model, &z);
    assert_eq!(offsets.len(), 2);
    for (j, (off, _)) in offsets.into_iter().enumerate() {
        assert!(off < 1e-9, "robot {j} is {off} m off its locked pose");
    }
}

/// The plume rule leaves each robot its outward thruster, as in the 1-D model.
fn assert_outward_thrusters_only(model: &PlanarLoop) {
    assert_eq!(
        model.disabled(),
        [
            Disabled {
                robot: 0,
                thruster: 1,
                hits: PlumeHit::Body
            },
            Disabled {
                robot: 1,
                thruster: 0,
                hits: PlumeHit::Body
            },
        ]
    );
}
