//! Invariants of contacts and end stops over random scenarios (docs/contacts.md):
//! the distances stay in `[0, reach]` (a push arm beyond it only while open), the
//! total momentum changes only by the signed thruster impulse, an open arm delivers nothing,
//! and a push arm never pulls. The scenarios are the paper's plant under a sine started from
//! rest, fast enough that the robots are overrun and reach their stops, with random contact
//! kind, restitution, preload, thrust law, control sampling and engine.

use oosim_scenario::assemble::{ContactState, COMPRESSION};
use oosim_scenario::run::{simulate, MemorySink, RunOptions};
use oosim_scenario::Scenario;
use proptest::prelude::*;

const MASSES: [f64; 3] = [400.0, 90.0, 90.0];
const REACH: f64 = 3.0;

#[derive(Debug, Clone)]
struct Case {
    push: bool,
    restitution: f64,
    preload: f64,
    amplitude: f64,
    omega: f64,
    consistent: bool,
    sampled: bool,
    exact: bool,
}

fn case() -> impl Strategy<Value = Case> {
    (
        any::<bool>(),
        prop_oneof![Just(0.0), Just(1.0), 0.0..1.0f64],
        0.0..40.0f64,
        (1.0..6.0f64, 0.05..0.2f64),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(
            |(push, restitution, preload, (amplitude, omega), consistent, sampled, exact)| Case {
                push,
                restitution,
                preload,
                amplitude,
                omega,
                consistent,
                sampled,
                exact,
            },
        )
}

fn scenario(c: &Case) -> Scenario {
    let src = format!(
        r#"
name = "invariants"
duration = 20.0
[controller]
kind = "backstepping"
thrust_law = "{law}"
sample_period = {period}
preload = {preload}
[manipulators]
contact = "{contact}"
restitution = {e}
[reference]
kind = "sine"
amplitude = {a}
omega = {w}
[solver]
method = "{method}"
[output]
step = 0.25
"#,
        law = if c.consistent { "consistent" } else { "paper" },
        period = if c.sampled { 0.05 } else { 0.0 },
        preload = c.preload,
        contact = if c.push { "push" } else { "grasp" },
        e = c.restitution,
        a = c.amplitude,
        w = c.omega,
        method = if c.exact { "exact" } else { "dp5" },
    );
    Scenario::from_toml_str(&src, "invariants.toml")
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario
}

fn momentum(state: &[f64]) -> f64 {
    MASSES[0] * state[1] + MASSES[1] * state[3] + MASSES[2] * state[5]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn stops_keep_the_distances_in_the_stroke_and_conserve_momentum(c in case()) {
        let s = scenario(&c);
        let mut sink = MemorySink::default();
        let r = simulate(&s, RunOptions::default(), &mut sink).expect("assembles");
        prop_assert!(r.failure.is_none(), "{:?}: {:?}", c, r.failure);
        for row in &sink.trajectory {
            let sig = &row.signals;
            for (k, &compression) in COMPRESSION.iter().enumerate() {
                let d = sig.distances[k];
                let open = sig.contact[k] == ContactState::Open;
                prop_assert!(d >= -1e-9, "{c:?} t={}: d{} = {d}", row.t, k + 1);
                prop_assert!(open || d <= REACH + 1e-9, "{c:?} t={}: d{} = {d}", row.t, k + 1);
                prop_assert!(!open || d >= REACH - 1e-9, "{c:?} t={}: open at d{} = {d}", row.t, k + 1);
                if open {
                    prop_assert_eq!(sig.manipulators[k], 0.0, "{:?} t={}", c, row.t);
                }
                if c.push {
                    prop_assert!(
                        compression * sig.manipulators[k] >= 0.0,
                        "{c:?} t={}: arm {} pulls with {} N", row.t, k + 1, sig.manipulators[k]
                    );
                }
            }
        }
        // Thruster 1 pushes +x, thruster 2 -x: the signed impulse is the difference.
        let (first, last) = (&sink.trajectory[0], sink.trajectory.last().unwrap());
        prop_assert_eq!(last.t, 20.0);
        let [i1, i2] = r.summary.thruster_impulse_each;
        let change = momentum(&last.state) - momentum(&first.state);
        let scale = i1 + i2;
        prop_assert!(
            (change - (i1 - i2)).abs() <= 1e-9 * scale,
            "{c:?}: momentum changed by {change} N s, the thrusters gave {} N s", i1 - i2
        );
    }
}

/// Regression: a push arm's robot that met the body plastically without locking (the
/// constraint would have pulled) co-moved with it at exactly `d2 = 0`, its stop guard starting
/// every step at zero and so never armed; when arm 1's contact closed again and pushed the body
/// into it, d2 went to -0.17 m unseen. Found by the property test above.
#[test]
fn regression_a_robot_resting_on_the_body_is_not_pushed_through_it() {
    let c = Case {
        push: true,
        restitution: 0.0,
        preload: 0.0,
        amplitude: 4.0930891456614305,
        omega: 0.14850677145090505,
        consistent: false,
        sampled: false,
        exact: false,
    };
    let mut s = scenario(&c);
    s.duration = 12.0;
    let mut sink = MemorySink::default();
    let r = simulate(&s, RunOptions::default(), &mut sink).expect("assembles");
    assert!(r.failure.is_none());
    let worst = sink
        .trajectory
        .iter()
        .map(|row| row.signals.distances[1])
        .fold(f64::INFINITY, f64::min);
    assert!(worst >= -1e-9, "d2 reached {worst} m");
    // The case does what the regression needs: arm 2 meets the body, arm 1 closes again.
    let kinds: Vec<_> = sink.events.iter().map(|e| (e.kind, e.actuator)).collect();
    use oosim_scenario::run::EventRowKind::{ContactMade, Impact};
    assert!(kinds.contains(&(Impact, "arm2")), "{kinds:?}");
    assert!(kinds.contains(&(ContactMade, "arm1")), "{kinds:?}");
}
