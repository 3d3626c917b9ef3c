//! The reduction: the planar family laid along one line (two robots on the body's x axis,
//! thrusters along +-x, the inward ones disabled by the plume rule, theta held at 0) gives
//! the one-dimensional paper trapezoid runs: under backstepping (fig05_06) the same thruster
//! switching times and the same impulse, thruster work and manipulator energy; under the
//! on-off PD baseline on the locked assembly (fig11ac_pd_trapezoid) the same switching times,
//! impulse and thruster work.

use oosim_hybrid::{EventRecord, Observer, Simulator};
use oosim_plants::planar::{Disabled, PlumeHit};
use oosim_scenario::planar::{PlanarLoop, PlanarScenario};
use oosim_scenario::run::{simulate, EventRowKind, MemorySink, RunOptions};
use oosim_scenario::Scenario;

/// A planar file, loaded and checked as `oosim run` does.
fn collinear(name: &str) -> PlanarScenario {
    let text = std::fs::read_to_string(format!("../../scenarios/planar/{name}.toml")).unwrap();
    PlanarScenario::from_toml_str(&text, name).unwrap_or_else(|e| panic!("{e}"))
}

/// Delivered switchings `(t, robot, on)` from the valves' states on both sides of each event.
#[derive(Default)]
struct Switchings(Vec<(f64, usize, bool)>);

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
fn one_dimensional(name: &str, rtol: f64, atol: f64) -> (Vec<(f64, usize, bool)>, [f64; 3]) {
    let text = std::fs::read_to_string(format!("../../scenarios/paper/{name}.toml")).unwrap();
    let mut s = Scenario::from_toml_str(&text, name)
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario;
    s.solver.rtol = rtol;
    s.solver.atol = atol;
    let mut sink = MemorySink::default();
    let r = simulate(&s, RunOptions::default(), &mut sink).unwrap();
    assert!(r.failure.is_none());
    let events = sink
        .events
        .iter()
        .filter_map(|e| {
            let on = match e.kind {
                EventRowKind::ThrusterOn => true,
                EventRowKind::ThrusterOff => false,
                _ => return None,
            };
            Some((e.t, usize::from(e.actuator == "thruster2"), on))
        })
        .collect();
    let m = &r.summary;
    (
        events,
        [m.thruster_impulse, m.thruster_work, m.manipulator_energy],
    )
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
    let worst = worst_switching_difference(&obs.0, want);
    let impulse: f64 = (0..2).map(|j| z[model.impulse_index(j, 0)]).sum();
    let work = z[model.work_index()];
    let energy = z[model.manipulator_energy_index()];
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    eprintln!(
        "{} switchings, worst time difference {worst:e} s; relative: impulse {:e}, work {:e}, manipulator energy {:e}",
        obs.0.len(),
        rel(impulse, figures[0]),
        rel(work, figures[1]),
        rel(energy, figures[2])
    );
    assert!(worst < 1e-8, "worst switching-time difference {worst} s");
    assert!(
        rel(impulse, figures[0]) < 1e-9,
        "impulse {impulse} vs {}",
        figures[0]
    );
    assert!(
        rel(work, figures[1]) < 1e-9,
        "work {work} vs {}",
        figures[1]
    );
    assert!(
        rel(energy, figures[2]) < 1e-9,
        "manipulator energy {energy} vs {}",
        figures[2]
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
    let worst = worst_switching_difference(&obs.0, want);
    let impulse: f64 = (0..2).map(|j| z[model.impulse_index(j, 0)]).sum();
    let work = z[model.work_index()];
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    eprintln!(
        "PD: {} switchings, worst time difference {worst:e} s; relative: impulse {:e}, work {:e}",
        obs.0.len(),
        rel(impulse, figures[0]),
        rel(work, figures[1]),
    );
    assert!(worst < 1e-8, "worst switching-time difference {worst} s");
    assert!(
        rel(impulse, figures[0]) < 1e-9,
        "impulse {impulse} vs {}",
        figures[0]
    );
    assert!(
        rel(work, figures[1]) < 1e-9,
        "work {work} vs {}",
        figures[1]
    );
    // Locked arms: no manipulator energy, and every robot still on its nominal pose.
    assert_eq!(z[model.manipulator_energy_index()], 0.0);
    let body = [z[0], z[1], z[2]];
    for j in 0..2 {
        let nominal = model.plant().nominal_robot_pose(body, j);
        let k = 6 * (j + 1);
        let off = (z[k] - nominal[0]).hypot(z[k + 1] - nominal[1]);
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

/// The worst difference (s) between the planar switchings `got` (after `t = 0`) and the 1-D
/// ones `want`, which must be the same switchings in the same order.
fn worst_switching_difference(got: &[(f64, usize, bool)], want: Vec<(f64, usize, bool)>) -> f64 {
    let got: Vec<_> = got.iter().copied().filter(|e| e.0 > 0.0).collect();
    let want: Vec<_> = want.into_iter().filter(|e| e.0 > 0.0).collect();
    assert_eq!(got.len(), want.len(), "got {got:?}\nwant {want:?}");
    let mut worst = 0.0f64;
    for (g, w) in got.iter().zip(&want) {
        assert_eq!((g.1, g.2), (w.1, w.2));
        worst = worst.max((g.0 - w.0).abs());
    }
    worst
}
