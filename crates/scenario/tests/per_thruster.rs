//! `thrusters.force` and `thrusters.trigger` per thruster (`[thruster1, thruster2]`): the
//! loader takes a number or a two-element array, checks each element at its own key, and the
//! closed loop (its one affine description, so both engines) gives each thruster its own force
//! and trigger. Checked against the closed form of an asymmetric on-off P loop.

#[path = "support/switchings.rs"]
mod switchings;

use oosim_scenario::config::PerThruster;
use oosim_scenario::{ErrorClass, Scenario, WarningClass};
use switchings::{after_start, max_gap, thruster_switchings, Switching};

/// A rigid 100 kg body under s = kp e (kd = 0), held at 1 m from rest at 0.
fn scenario(force: &str, trigger: &str, method: &str) -> String {
    format!(
        "name = \"asym\"\nduration = 40.0\n\n[plant]\nkind = \"rigid_body\"\nbody_mass = 100.0\n\n\
         [thrusters]\nforce = {force}\ntrigger = {trigger}\n\n[controller]\nkind = \"pd_on_off\"\n\
         kp = 20.0\nkd = 0.0\n\n[reference]\nkind = \"hold\"\nposition = 1.0\n\n[initial]\nx0 = 0.0\n\
         v0 = 0.0\n\n[solver]\nmethod = \"{method}\"\nrtol = 1e-10\natol = 1e-12\n"
    )
}

/// The switchings `(t, thruster index, on)` of the closed form up to `duration`.
///
/// With kd = 0 the command is s = kp (1 - x). Thruster1 (force F1, +x) is on while s >= ft1,
/// i.e. x <= xa = 1 - ft1 / kp; thruster2 (force F2, -x) while s <= -ft2, i.e.
/// x >= xb = 1 + ft2 / kp; between them the body coasts. From rest at 0 thruster1 is on from
/// the start, and off at t1 = sqrt(2 xa m / F1) with speed w = F1 t1 / m. The motion is then a
/// conservative cycle at speed +-w between the two bands: a coast of (xb - xa) / w, thruster2
/// on for 2 w m / F2 (it reverses the speed), a coast back, thruster1 on for 2 w m / F1.
fn closed_form(m: f64, kp: f64, f: [f64; 2], ft: [f64; 2], duration: f64) -> Vec<Switching> {
    let (xa, xb) = (1.0 - ft[0] / kp, 1.0 + ft[1] / kp);
    let t1 = (2.0 * xa * m / f[0]).sqrt();
    let w = f[0] * t1 / m;
    let coast = (xb - xa) / w;
    let burn = [2.0 * w * m / f[0], 2.0 * w * m / f[1]];
    let mut out = vec![(t1, 0, false)];
    let mut t = t1;
    loop {
        for (k, on, dt) in [
            (1usize, true, coast),
            (1, false, burn[1]),
            (0, true, coast),
            (0, false, burn[0]),
        ] {
            t += dt;
            if t > duration {
                return out;
            }
            out.push((t, k, on));
        }
    }
}

fn switchings(text: &str) -> Vec<Switching> {
    let s = Scenario::from_toml_str(text, "asym.toml")
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario;
    after_start(&thruster_switchings(&s).0)
}

/// `got` switches as `want` does, every time within `tol` (s).
fn assert_matches(got: &[Switching], want: &[Switching], tol: f64) {
    let gap = max_gap(got, want);
    assert!(gap < tol, "worst switching {gap:e} s off the closed form");
}

#[test]
fn asymmetric_thrusters_switch_at_the_closed_form_times_under_both_engines() {
    let want = closed_form(100.0, 20.0, [50.0, 30.0], [10.0, 6.0], 40.0);
    assert!(want.len() >= 12, "{want:?}");
    for method in ["dp5", "exact"] {
        let got = switchings(&scenario("[50.0, 30.0]", "[10.0, 6.0]", method));
        assert_matches(&got, &want, 1e-9);
    }
    // The same forces swapped give other times: the loop reads each thruster's own value.
    let swapped = closed_form(100.0, 20.0, [30.0, 50.0], [6.0, 10.0], 40.0);
    let got = switchings(&scenario("[30.0, 50.0]", "[6.0, 10.0]", "dp5"));
    assert_matches(&got, &swapped, 1e-9);
    assert!((swapped[0].0 - want[0].0).abs() > 0.1);
}

#[test]
fn a_number_and_an_array_of_two_equal_numbers_give_the_same_run() {
    let a = switchings(&scenario("50.0", "10.0", "dp5"));
    let b = switchings(&scenario("[50.0, 50.0]", "[10.0, 10.0]", "dp5"));
    assert_eq!(a, b);
    let s = Scenario::from_toml_str(&scenario("50", "[10.0, 6.0]", "dp5"), "a.toml")
        .unwrap()
        .scenario;
    assert_eq!(s.thrusters.force, PerThruster::Both(50.0));
    assert_eq!(s.thrusters.trigger, PerThruster::Each([10.0, 6.0]));
    // Written back as read.
    let text = toml::to_string(&s).unwrap();
    assert!(
        text.contains("force = 50.0") && text.contains("trigger = [10.0, 6.0]"),
        "{text}"
    );
}

#[test]
fn each_element_is_checked_at_its_own_key() {
    for (force, trigger, path, class) in [
        (
            "[50.0, 0.0]",
            "10.0",
            "thrusters.force[1]",
            ErrorClass::OutOfRange,
        ),
        (
            "[nan, 30.0]",
            "10.0",
            "thrusters.force[0]",
            ErrorClass::NotFinite,
        ),
        (
            "50.0",
            "[10.0, -1.0]",
            "thrusters.trigger[1]",
            ErrorClass::OutOfRange,
        ),
        ("-5.0", "10.0", "thrusters.force", ErrorClass::OutOfRange),
        (
            "[50.0, 30.0, 20.0]",
            "10.0",
            "thrusters.force",
            ErrorClass::WrongLength,
        ),
        (
            "\"strong\"",
            "10.0",
            "thrusters.force",
            ErrorClass::WrongType,
        ),
    ] {
        let text = scenario(force, trigger, "dp5");
        let e = Scenario::from_toml_str(&text, "a.toml").expect_err(force);
        assert_eq!(
            (e.class(), e.path()),
            (class, Some(path)),
            "{force} {trigger}: {e}"
        );
        assert_eq!(
            e.line(),
            Some(9 + usize::from(path.starts_with("thrusters.trigger"))),
            "{e}"
        );
    }
    let e = Scenario::from_toml_str(&scenario("[50.0]", "10.0", "dp5"), "a.toml").expect_err("one");
    assert_eq!(e.path(), Some("thrusters.force"), "{e}");
}

#[test]
fn a_trigger_above_its_own_thruster_force_warns_at_that_element() {
    let loaded =
        Scenario::from_toml_str(&scenario("[50.0, 30.0]", "[10.0, 35.0]", "dp5"), "a.toml")
            .unwrap();
    let w: Vec<_> = loaded
        .warnings
        .iter()
        .filter(|w| w.class == WarningClass::TriggerAboveForce)
        .collect();
    assert_eq!(w.len(), 1, "{:?}", loaded.warnings);
    assert_eq!(w[0].location.path, "thrusters.trigger[1]");
    assert!(
        w[0].message.contains("`thrusters.force[1]` = 30 N"),
        "{}",
        w[0].message
    );
}
