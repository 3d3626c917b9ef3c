//! The reduction: the planar family laid along one line (two robots on the body's x axis,
//! thrusters along +-x, the inward ones disabled by the plume rule, theta held at 0) gives
//! the one-dimensional paper trapezoid run (fig05_06): the same thruster switching times and
//! the same impulse, thruster work and manipulator energy.

use oosim_hybrid::{EventRecord, HybridModel, Observer, Simulator};
use oosim_plants::planar::{Disabled, PlumeHit};
use oosim_scenario::planar::{PlanarLoop, PlanarScenario};
use oosim_scenario::run::{simulate, EventRowKind, MemorySink, RunOptions};
use oosim_scenario::Scenario;

/// The planar file, loaded and checked as `oosim run` does.
fn collinear() -> PlanarScenario {
    let text = std::fs::read_to_string("../../scenarios/planar/collinear_fig05_06.toml").unwrap();
    PlanarScenario::from_toml_str(&text, "collinear_fig05_06.toml")
        .unwrap_or_else(|e| panic!("{e}"))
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

fn one_dimensional(rtol: f64, atol: f64) -> (Vec<(f64, usize, bool)>, [f64; 3]) {
    let text = std::fs::read_to_string("../../scenarios/paper/fig05_06_trapezoid.toml").unwrap();
    let mut s = Scenario::from_toml_str(&text, "fig05_06_trapezoid.toml")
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
    let file = collinear();
    let (mut model, mut mode) = PlanarLoop::new(file.to_setup()).unwrap();
    // The plume rule leaves each robot its outward thruster, as in the 1-D model.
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
    let mut z = model.initial_state(0.0);
    let config = file.solver_config();
    let mut obs = Switchings::default();
    let mut sim = Simulator::new(config);
    sim.run(&mut model, 0.0, &mut z, &mut mode, 100.0, &mut obs)
        .unwrap();
    let (want, figures) = one_dimensional(file.solver.rtol, file.solver.atol);
    let got: Vec<_> = obs.0.iter().copied().filter(|e| e.0 > 0.0).collect();
    let want: Vec<_> = want.into_iter().filter(|e| e.0 > 0.0).collect();
    assert_eq!(got.len(), want.len(), "got {got:?}\nwant {want:?}");
    let mut worst = 0.0f64;
    for (g, w) in got.iter().zip(&want) {
        assert_eq!((g.1, g.2), (w.1, w.2));
        worst = worst.max((g.0 - w.0).abs());
    }
    let impulse: f64 = (0..2).map(|j| z[model.impulse_index(j, 0)]).sum();
    let work = z[model.work_index()];
    let energy = z[model.manipulator_energy_index()];
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    eprintln!(
        "{} switchings, worst time difference {worst:e} s; relative: impulse {:e}, work {:e}, manipulator energy {:e}",
        got.len(),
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
    let _ = model.dim();
}
