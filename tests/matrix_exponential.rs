//! The event times and integrals of `simulate` against an exact
//! matrix-exponential solution of the closed loop (continuous-time backstepping, paper thrust
//! law), built independently from the paper's equations in `support/exact.rs`.
//!
//! Between two switchings the closed loop is linear in the state augmented with the
//! reference's generator; the reference propagates each piece with `Matrix::exp`, finds every
//! switching by bisection on the exact switching functions and integrates the figures by
//! Gauss–Legendre quadrature split at the integrands' kinks.

#[path = "../crates/scenario/benches/support/exact.rs"]
mod exact;
#[path = "../crates/scenario/tests/support/switchings.rs"]
mod switchings;

use std::path::Path;

use oosim_scenario::Scenario;

/// Bound on every thruster switching time (s) at rtol 1e-10: 1e-8 s.
///
/// Measured (`event_time_error_against_rtol`, scenario defaults: max error norm, event
/// tolerance 1e-15 relative): max |dt| 8.3e-9 s (trapezoid, 12 switchings), 8.1e-9 s (sine,
/// 118 switchings), 2.0e-9 s (hold) at rtol 1e-10, with the same switchings in the same
/// order; 9.4e-11, 7.2e-10 and 1.9e-10 s at rtol 1e-12. A switching time moves by the
/// command's error divided by its rate at the crossing (2 to 30 N/s here, measured on the
/// exact solution), and the command weighs the robots' positions and velocities with
/// m K^2 ~ 60 N/m and m K ~ 70 N s/m, so the bound needs the global state error under about
/// 3e-10 m. Three choices got it there from 1.6e-8 / 4.4e-8 s: the energy and work kinks no
/// longer cut the step (`GuardKind::QuadratureKink`; every cut restarted the step sequence
/// and took the state from the interpolant), each state component meets its own tolerance
/// (`ErrorNorm::Max`, not the root mean square over 14 components, 8 of them quadratures),
/// and the event locator resolves crossings to a few ulps (the old 1e-12 relative let an
/// edge at 88 s sit 9e-11 s off, 4e-9 N s of impulse, which the later pulses amplify).
const EVENT_TOL: f64 = 1e-8;
/// Relative bound on every integral.
const INTEGRAL_RTOL: f64 = 1e-7;
/// Bound on the distance extrema (m): measured 1.3e-9 m (trapezoid) and 8.8e-9 m (sine) at
/// rtol 1e-10, the global position error of the run.
const DISTANCE_TOL: f64 = 2e-8;

fn load(path: &str) -> Scenario {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::from_path(&root.join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .scenario;
    s.solver.rtol = 1e-10;
    s.solver.atol = 1e-12;
    s.output.step = 0.0;
    s
}

/// Compares one scenario; returns the largest event-time difference (s) and the largest
/// relative integral difference, for the report printed with `--nocapture`.
fn compare(path: &str, check_rms: bool) -> (f64, f64) {
    let s = load(path);
    let reference = exact::solve(&s);
    let (events, summary) = switchings::thruster_switchings(&s);
    assert_eq!(
        events.len(),
        reference.events.len(),
        "{path}: event count\nsimulated {events:?}\nexact     {:?}",
        reference.events
    );
    let mut max_dt: f64 = 0.0;
    for (sim, ex) in events.iter().zip(&reference.events) {
        assert_eq!(
            (sim.1, sim.2),
            (ex.1, ex.2),
            "{path}: {sim:?} vs exact {ex:?}"
        );
        let dt = (sim.0 - ex.0).abs();
        assert!(dt <= EVENT_TOL, "{path}: {sim:?} vs exact {ex:?}: {dt:e} s");
        max_dt = max_dt.max(dt);
    }
    let integrals = [
        (
            "thruster_impulse",
            summary.thruster_impulse,
            reference.impulse[0] + reference.impulse[1],
        ),
        (
            "thruster_on_time[0]",
            summary.thruster_on_time[0],
            reference.on_time[0],
        ),
        (
            "thruster_on_time[1]",
            summary.thruster_on_time[1],
            reference.on_time[1],
        ),
        (
            "thruster_work",
            summary.thruster_work,
            reference.thruster_work,
        ),
        (
            "manipulator_energy",
            summary.manipulator_energy,
            reference.manipulator_energy,
        ),
        (
            "manipulator_energy_recuperated",
            summary.manipulator_energy_recuperated,
            reference.manipulator_energy_recuperated,
        ),
    ];
    let mut max_rel: f64 = 0.0;
    let mut lines = Vec::new();
    for (name, got, want) in integrals {
        let r = switchings::rel(got, want);
        lines.push(format!("{name}: {got:.15e} vs {want:.15e} (rel {r:.2e})"));
        assert!(
            r <= INTEGRAL_RTOL,
            "{path}: {name}: {got:e} vs exact {want:e}, rel {r:e}"
        );
        max_rel = max_rel.max(r);
    }
    let rms = (reference.e0_squared / s.duration).sqrt();
    if check_rms {
        let r = switchings::rel(summary.rms_body_error, rms);
        lines.push(format!(
            "rms_body_error: {:.15e} vs {rms:.15e} (rel {r:.2e})",
            summary.rms_body_error
        ));
        assert!(
            r <= INTEGRAL_RTOL,
            "{path}: rms {} vs exact {rms}",
            summary.rms_body_error
        );
        max_rel = max_rel.max(r);
    } else {
        // The run starts on its reference and e0'' = -K0 S0 holds for any thrust: e0 is
        // identically zero, so a relative comparison means nothing; both must be tiny.
        assert!(rms < 1e-12, "{path}: exact rms {rms}");
        assert!(
            summary.max_abs_body_error < 1e-8,
            "{path}: max |e0| {}",
            summary.max_abs_body_error
        );
    }
    for k in 0..2 {
        let d = summary.distance_min.expect("free flyers")[k];
        let e = reference.d_min[k];
        assert!(
            (d - e).abs() < DISTANCE_TOL,
            "{path}: d_min[{k}] {d} vs {e}"
        );
        let d = summary.distance_max.expect("free flyers")[k];
        let e = reference.d_max[k];
        assert!(
            (d - e).abs() < DISTANCE_TOL,
            "{path}: d_max[{k}] {d} vs {e}"
        );
    }
    println!(
        "{path}: {} switchings, max |dt| = {max_dt:.2e} s, max rel integral diff = {max_rel:.2e}\n  {}",
        events.len(),
        lines.join("\n  ")
    );
    (max_dt, max_rel)
}

#[test]
fn paper_trapezoid_events_and_integrals_match_the_matrix_exponential() {
    compare("scenarios/paper/fig05_06_trapezoid.toml", false);
}

#[test]
fn paper_sine_events_and_integrals_match_the_matrix_exponential() {
    compare("scenarios/paper/fig07_08_sine.toml", false);
}

/// A run with a real body error (hold 0.5 m away, from rest), where the RMS means something.
#[test]
fn hold_from_rest_events_integrals_and_rms_match_the_matrix_exponential() {
    compare("scenarios/examples/minimal.toml", true);
}

/// The reference must itself be sensitive: a 1 % error in one mass moves the switchings by far
/// more than the bound, so agreement is not an accident of a loose comparison.
#[test]
fn the_reference_notices_a_one_percent_mass_change() {
    let s = load("scenarios/paper/fig05_06_trapezoid.toml");
    let base = exact::solve(&s);
    let mut t = s.clone();
    if let oosim_scenario::config::PlantConfig::FreeFlyers(p) = &mut t.plant {
        p.robot_masses[0] *= 1.01;
    }
    let moved = exact::solve(&t);
    let worst = base
        .events
        .iter()
        .zip(&moved.events)
        .map(|(a, b)| (a.0 - b.0).abs())
        .fold(0.0, f64::max);
    assert!(
        worst > 1e3 * EVENT_TOL || base.events.len() != moved.events.len(),
        "{worst}"
    );
}

/// The measured event-time error against rtol, printed (`cargo test --release --test
/// matrix_exponential -- --ignored --nocapture`): the figures behind the bound.
#[test]
#[ignore = "prints a table; run by hand"]
fn event_time_error_against_rtol() {
    for path in [
        "scenarios/paper/fig05_06_trapezoid.toml",
        "scenarios/paper/fig07_08_sine.toml",
        "scenarios/examples/minimal.toml",
    ] {
        let base = load(path);
        let reference = exact::solve(&base);
        for rtol in [1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11, 3e-12, 1e-12] {
            let mut s = base.clone();
            s.solver.rtol = rtol;
            let (events, summary) = switchings::thruster_switchings(&s);
            let same = events.len() == reference.events.len()
                && events
                    .iter()
                    .zip(&reference.events)
                    .all(|(a, b)| (a.1, a.2) == (b.1, b.2));
            let dt = if same {
                events
                    .iter()
                    .zip(&reference.events)
                    .map(|(a, b)| (a.0 - b.0).abs())
                    .fold(0.0, f64::max)
            } else {
                f64::NAN
            };
            let impulse = switchings::rel(
                summary.thruster_impulse,
                reference.impulse[0] + reference.impulse[1],
            );
            let energy = switchings::rel(summary.manipulator_energy, reference.manipulator_energy);
            println!(
                "{path} rtol {rtol:.0e}: {} switchings (exact {}), max |dt| {dt:.2e} s, impulse rel {impulse:.1e}, energy rel {energy:.1e}, {} steps",
                events.len(),
                reference.events.len(),
                summary.steps
            );
        }
    }
}
