//! trajectory.csv's thruster commands `c1`, `c2` against independent references: the on-off
//! PD's switching function in closed form, and the ideal relay's rule between command and
//! delivered force for the backstepping law.

use std::collections::HashMap;
use std::fs;

mod common;

use common::{fresh_dir, oosim};

fn table(dir: &std::path::Path) -> Vec<HashMap<String, f64>> {
    let text = fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(|v| v.parse::<f64>().unwrap()))
                .collect()
        })
        .collect()
}

fn run(scenario: &str, name: &str) -> Vec<HashMap<String, f64>> {
    let dir = fresh_dir("commands", name);
    let out = oosim(&["run", scenario, "--out", dir.to_str().unwrap(), "--quiet"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    table(&dir)
}

/// The rigid body on the on-off PD holding 1 m: both commands are the switching function
/// `s = -(kp e0 + kd v)` with kp = 1305 N/m, kd = 870 N s/m (the file's gains).
#[test]
fn pd_commands_are_the_switching_function() {
    let rows = run("scenarios/paper/fig03_pd_limit_cycle.toml", "pd");
    assert!(rows.len() > 1000);
    for r in &rows {
        let s = -(1305.0 * r["e0"] + 870.0 * r["v"]);
        let tol = 1e-9 * (1.0 + s.abs());
        assert!(
            (r["c1"] - s).abs() < tol,
            "t = {}: c1 {} vs {s}",
            r["t"],
            r["c1"]
        );
        assert_eq!(r["c1"], r["c2"], "t = {}", r["t"]);
    }
}

/// The backstepping trapezoid with an ideal valve (no hysteresis, no minimum on-time, no lag)
/// and trigger 40 N: thruster 1 delivers 50 N exactly where `c1 > 40`, thruster 2 delivers
/// -50 N exactly where `c2 < -40`, away from the switching instants themselves.
#[test]
fn backstepping_commands_drive_the_ideal_relay() {
    let rows = run("scenarios/paper/fig05_06_trapezoid.toml", "backstepping");
    let (mut on1, mut on2) = (0, 0);
    for r in &rows {
        let (c1, c2, u1, u2) = (r["c1"], r["c2"], r["u1"], r["u2"]);
        if (c1 - 40.0).abs() > 1e-6 {
            assert_eq!(u1 == 50.0, c1 > 40.0, "t = {}: c1 {c1}, u1 {u1}", r["t"]);
            on1 += usize::from(u1 == 50.0);
        }
        if (c2 + 40.0).abs() > 1e-6 {
            assert_eq!(u2 == -50.0, c2 < -40.0, "t = {}: c2 {c2}, u2 {u2}", r["t"]);
            on2 += usize::from(u2 == -50.0);
        }
    }
    assert!(on1 > 10 && on2 > 10, "both thrusters fire: {on1} {on2}");
}
