//! Contacts and end stops against closed forms (docs/contacts.md):
//! a two-body impact (momentum, Newton's restitution, the energy lost), the free separation of
//! a push contact at full extension, and the accumulation of a chattering stop against its
//! geometric series; each under both engines.

use oosim_scenario::assemble::ContactState;
use oosim_scenario::run::{simulate, EventRowKind, MemorySink, RunOptions, TrajectoryRow};
use oosim_scenario::Scenario;

const M0: f64 = 400.0;
const M1: f64 = 90.0;
/// Thrust on the left robot (N): the only force of consequence in these scenarios.
const FM: f64 = 50.0;

/// The left robot at `d1` (m) from the body, everything at rest, its thruster on throughout
/// (the reference holds 1 m ahead, so `c1` stays some 600 N above its trigger and `c2` never
/// reaches `-trigger`), the arms at an efficiency of 1e-12 (their forces are some 1e-9 N): the
/// robot closes on the body at the constant relative acceleration `FM / M1`.
fn pressing(d1: f64, restitution: f64, duration: f64, method: &str) -> Scenario {
    let src = format!(
        r#"
name = "pressing"
duration = {duration}
[plant]
kind = "free_flyers"
body_mass = {M0}
robot_masses = [{M1}, 90.0]
reach = 3.0
[thrusters]
force = {FM}
trigger = 40.0
[controller]
kind = "backstepping"
manipulator_efficiency = [1e-12, 1e-12]
[manipulators]
contact = "grasp"
restitution = {restitution}
[reference]
kind = "hold"
position = 1.0
[initial]
x1 = {x1}
[solver]
method = "{method}"
rtol = 1e-12
[output]
step = 0.25
"#,
        x1 = -d1
    );
    Scenario::from_toml_str(&src, "pressing.toml")
        .expect("valid scenario")
        .scenario
}

fn run(s: &Scenario) -> (MemorySink, oosim_scenario::run::Summary) {
    let mut sink = MemorySink::default();
    let r = simulate(s, RunOptions::default(), &mut sink).expect("assembles");
    assert!(r.failure.is_none(), "{:?}", r.failure);
    (sink, r.summary)
}

/// The trajectory rows just before and just after the event at `t` (s).
fn around(rows: &[TrajectoryRow], t: f64) -> (&TrajectoryRow, &TrajectoryRow) {
    let i = rows
        .iter()
        .position(|r| r.t == t)
        .expect("rows at every impact");
    (&rows[i], &rows[i + 1])
}

#[test]
fn a_two_body_impact_conserves_momentum_and_loses_one_minus_e_squared() {
    for method in ["dp5", "exact"] {
        for e in [0.0, 0.3, 1.0] {
            let (sink, _) = run(&pressing(0.02, e, 0.5, method));
            let impact = sink
                .events
                .iter()
                .find(|r| r.kind == EventRowKind::Impact)
                .expect("the robot hits the body");
            let (b, a) = around(&sink.trajectory, impact.t);
            // State [x0, v0, x1, v1, x2, v2]: the pair is the body and the left robot.
            let (w_before, w_after) = (b.state[1] - b.state[3], a.state[1] - a.state[3]);
            let p = |r: &TrajectoryRow| M0 * r.state[1] + M1 * r.state[3];
            let scale = M1 * w_before.abs();
            assert!(
                (p(a) - p(b)).abs() <= 1e-12 * scale,
                "{method} e={e}: momentum {} -> {}",
                p(b),
                p(a)
            );
            assert!(
                (w_after + e * w_before).abs() <= 1e-12 * w_before.abs(),
                "{method} e={e}: relative velocity {w_before} -> {w_after}"
            );
            let mu = M0 * M1 / (M0 + M1);
            let ke = |r: &TrajectoryRow| 0.5 * (M0 * r.state[1].powi(2) + M1 * r.state[3].powi(2));
            let lost = ke(b) - ke(a);
            let want = 0.5 * (1.0 - e * e) * mu * w_before * w_before;
            assert!(
                (lost - want).abs() <= 1e-10 * want.max(1e-3),
                "{method} e={e}: lost {lost} J, want {want} J"
            );
            // The closing speed from rest over 0.02 m at FM / M1, and the impulse mu (1 + e) w.
            let closing = (2.0 * 0.02 * FM / M1).sqrt();
            assert!(
                (impact.detail - closing).abs() < 1e-9,
                "{method}: {}",
                impact.detail
            );
            let impulse = mu * (1.0 + e) * w_before.abs();
            assert!(
                (impact.value - impulse).abs() <= 1e-12 * impulse,
                "{method}"
            );
            // The robot is at the stop afterwards, on its side by a rounding unit.
            let d = a.signals.distances[0];
            assert!((0.0..1e-15).contains(&d), "{method}: d1 = {d}");
        }
    }
}

#[test]
fn a_chattering_stop_accumulates_at_the_geometric_series_time_then_locks() {
    let (d, e) = (0.01, 0.5);
    let a = FM / M1;
    // From rest over d: the first impact at sqrt(2 d / a) with speed sqrt(2 d a); the flights
    // after it last 2 e r / (a (1 - e)) in all.
    let t1 = (2.0 * d / a).sqrt();
    let r1 = (2.0 * d * a).sqrt();
    let t_acc = t1 + 2.0 * e * r1 / (a * (1.0 - e));
    for method in ["dp5", "exact"] {
        let (sink, summary) = run(&pressing(d, e, 2.0, method));
        let acc: Vec<_> = sink
            .events
            .iter()
            .filter(|r| r.kind == EventRowKind::Accumulation)
            .collect();
        assert_eq!(acc.len(), 1, "{method}");
        assert!(
            (acc[0].value - t_acc).abs() < 1e-9,
            "{method}: accumulation at {} s, the series gives {t_acc} s",
            acc[0].value
        );
        // The impacts simulated one by one: every one of them a row, their speeds halving.
        let impacts: Vec<_> = sink
            .events
            .iter()
            .filter(|r| r.kind == EventRowKind::Impact)
            .collect();
        assert_eq!(acc[0].detail, impacts.len() as f64, "{method}: impacts");
        assert!(impacts.len() >= 10, "{method}: {} impacts", impacts.len());
        for (k, i) in impacts.iter().enumerate() {
            let want = r1 * e.powi(k as i32);
            assert!(
                (i.detail - want).abs() < 1e-9,
                "{method}: impact {k} at {}",
                i.detail
            );
        }
        let contacts = summary.contacts.expect("stops");
        assert_eq!(contacts.impacts[0], impacts.len() as u64, "{method}");
        assert_eq!(contacts.accumulations, [1, 0], "{method}");
        // Locked from then on: the robot at the body, moving with it, and the lock held.
        let locked = sink
            .events
            .iter()
            .find(|r| r.kind == EventRowKind::StopLocked)
            .expect("locks");
        assert!(locked.t == acc[0].t && acc[0].value >= locked.t && acc[0].value - locked.t < 1e-4);
        assert!(!sink
            .events
            .iter()
            .any(|r| r.kind == EventRowKind::StopReleased));
        let last = sink.trajectory.last().unwrap();
        assert_eq!(last.signals.contact[0], ContactState::LockedZero);
        assert!(last.signals.distances[0].abs() < 1e-12, "{method}");
        assert!((last.state[1] - last.state[3]).abs() < 1e-12, "{method}");
        // The constraint carries the thrust's share of the pair: m0 / (m0 + m1) of it, pressing.
        let lambda = last.signals.constraints[0];
        let want = -FM * M0 / (M0 + M1);
        assert!((lambda - want).abs() < 1e-6, "{method}: lambda {lambda}");
        assert!(
            (contacts.time_locked[0] - (2.0 - locked.t)).abs() < 1e-12,
            "{method}"
        );
    }
}

/// Push contacts, no force of consequence: the body drifts away from the left robot at
/// 0.08 m/s from `d1 = 2.9` m, the right robot riding along; both arms' commands are tensile
/// (the left robot far from its nominal distance), so push arms deliver nothing, and the
/// thrusters never fire (trigger 1e6 N). The contact opens when d1 reaches the reach, at
/// `(3 - 2.9) / 0.08 = 1.25` s.
fn drifting(method: &str) -> Scenario {
    let src = format!(
        r#"
name = "drifting"
duration = 1.4
[thrusters]
force = 50.0
trigger = 1e6
[manipulators]
contact = "push"
[reference]
kind = "hold"
position = 0.0
[initial]
x1 = -2.9
v0 = 0.08
v2 = 0.08
[solver]
method = "{method}"
[output]
step = 0.05
"#
    );
    Scenario::from_toml_str(&src, "drifting.toml")
        .expect("valid scenario")
        .scenario
}

#[test]
fn a_push_contact_opens_at_full_extension_at_the_exact_time() {
    for method in ["dp5", "exact"] {
        let (sink, summary) = run(&drifting(method));
        let lost: Vec<_> = sink
            .events
            .iter()
            .filter(|r| r.kind == EventRowKind::ContactLost)
            .collect();
        assert_eq!(lost.len(), 1, "{method}");
        assert_eq!(lost[0].actuator, "arm1");
        assert!(
            (lost[0].t - 1.25).abs() < 1e-9,
            "{method}: opened at {} s",
            lost[0].t
        );
        // Nothing pulls and nothing acts once open: uniform motion throughout.
        for r in &sink.trajectory {
            assert_eq!(r.signals.manipulators, [0.0, 0.0], "{method} t={}", r.t);
            assert_eq!(r.signals.thrust, [0.0, 0.0]);
            let d1 = 2.9 + 0.08 * r.t;
            assert!(
                (r.signals.distances[0] - d1).abs() < 1e-12,
                "{method} t={}",
                r.t
            );
            if r.t > lost[0].t {
                assert_eq!(
                    r.signals.contact[0],
                    ContactState::Open,
                    "{method} t={}",
                    r.t
                );
            }
        }
        let c = summary.contacts.expect("stops");
        assert_eq!(c.contact_losses, [1, 0]);
        assert!((c.time_out_of_contact[0] - 0.15).abs() < 1e-9, "{method}");
    }
}
