//! The thruster work of the on-off PD baseline (rigid body) against a closed form built from
//! the run's own switchings: between two thruster events the rigid body's acceleration is
//! the constant `(u1 + u2) / m`, so `v` is linear and `integral f_m |v| dt` over each interval
//! is exact given `v` at its ends. The summary's work is a quadrature with `|v|`'s kinks
//! handled as `QuadratureKink`s; a branch decided by rounding noise (the body at rest while
//! the reference starts, then a thrust from rest) once put it 1.06 J (0.7 %) off.

use std::path::Path;

use oosim_hybrid::ErrorNorm;
use oosim_scenario::config::PlantConfig;
use oosim_scenario::run::{simulate, EventRowKind, MemorySink, RunOptions};
use oosim_scenario::Scenario;

/// `integral_a^b |v| dt` for `v` linear from `va` to `vb`.
fn abs_linear(va: f64, vb: f64, dt: f64) -> f64 {
    if va * vb >= 0.0 {
        0.5 * (va.abs() + vb.abs()) * dt
    } else {
        (va * va + vb * vb) / (2.0 * (va - vb).abs()) * dt
    }
}

fn check(path: &str, rtol: f64, norm: ErrorNorm) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut s = Scenario::from_path(&root.join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .scenario;
    assert!(matches!(s.plant, PlantConfig::RigidBody(_)), "{path}");
    s.solver.rtol = rtol;
    s.solver.error_norm = norm;
    // Rows at both sides of every event and on a grid of one step: the start and the end.
    s.output.step = s.duration;
    let mut sink = MemorySink::default();
    let r = simulate(&s, RunOptions::default(), &mut sink).expect("assembles");
    assert!(r.failure.is_none(), "{path}: {:?}", r.failure);

    let fm = s
        .thrusters
        .force
        .uniform()
        .expect("one force for both thrusters");
    let mut firing = [false; 2];
    let (mut t_prev, mut v_prev) = (0.0, s.initial_state().v0);
    let mut work = 0.0;
    let mut switchings = 0;
    for e in &sink.events {
        let k = usize::from(e.actuator == "thruster2");
        let on = match e.kind {
            EventRowKind::ThrusterOn => true,
            EventRowKind::ThrusterOff => false,
            _ => continue,
        };
        let v = e.state[1];
        let n_on = firing.iter().filter(|&&f| f).count() as f64;
        work += n_on * fm * abs_linear(v_prev, v, e.t - t_prev);
        firing[k] = on;
        (t_prev, v_prev) = (e.t, v);
        switchings += 1;
    }
    let last = sink.trajectory.last().expect("rows");
    assert_eq!(last.t, s.duration);
    let v_end = last.state[1];
    let n_on = firing.iter().filter(|&&f| f).count() as f64;
    work += n_on * fm * abs_linear(v_prev, v_end, s.duration - t_prev);

    assert!(switchings > 100, "{path}: {switchings} switchings");
    let rel = (r.summary.thruster_work - work).abs() / work;
    assert!(
        rel < 1e-8,
        "{path} rtol {rtol:e} {norm:?}: summary {} J, closed form {work} J (rel {rel:e})",
        r.summary.thruster_work
    );
}

#[test]
fn pd_trapezoid_work_matches_the_piecewise_linear_velocity() {
    for (rtol, norm) in [
        (1e-9, ErrorNorm::Max),
        (1e-9, ErrorNorm::Rms),
        (1e-11, ErrorNorm::Max),
        (1e-11, ErrorNorm::Rms),
    ] {
        check("scenarios/paper/fig11ac_pd_trapezoid.toml", rtol, norm);
    }
}

/// The body at rest while the reference starts (`v = w + vd`, rounding noise of 1e-21 m/s):
/// no velocity kink event before the first thrust (there were about 20 spurious ones in the
/// first 0.6 s before the kink guards showed noise as zero).
#[test]
fn a_body_at_rest_does_not_cross_its_velocity_kink_on_noise() {
    use oosim_hybrid::{EventKind, EventRecord, Observer, Simulator};
    use oosim_scenario::assemble::ClosedLoop;

    #[derive(Default)]
    struct Kinks {
        first_thrust: Option<f64>,
        before: usize,
        after: usize,
    }
    impl Observer<ClosedLoop> for Kinks {
        fn wants_steps(&self) -> bool {
            false
        }
        fn on_event(&mut self, e: &EventRecord<'_, ClosedLoop>) {
            if let EventKind::Guard { name, .. } = e.kind {
                if name.starts_with("thruster") && self.first_thrust.is_none() {
                    self.first_thrust = Some(e.t);
                } else if name.starts_with("velocity") {
                    if self.first_thrust.is_none() {
                        self.before += 1;
                    } else {
                        self.after += 1;
                    }
                }
            }
        }
    }

    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let s = Scenario::from_path(&root.join("scenarios/paper/fig11ac_pd_trapezoid.toml"))
        .expect("loads")
        .scenario;
    let (mut model, mut x, mut mode) = ClosedLoop::from_scenario(&s, 0).expect("assembles");
    let mut kinks = Kinks::default();
    Simulator::new(s.to_solver_config())
        .run(&mut model, 0.0, &mut x, &mut mode, s.duration, &mut kinks)
        .expect("runs");
    let first = kinks.first_thrust.expect("the PD fires");
    assert!(first > 0.5, "first thrust at {first} s");
    assert_eq!(kinks.before, 0, "kink events at rest before {first} s");
    // Later the body does stop and turn back, for real, once (the hold's limit cycle keeps
    // a drift velocity of one sign).
    assert!(
        kinks.after >= 1,
        "{} kink events after the first thrust",
        kinks.after
    );
}
