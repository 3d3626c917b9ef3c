//! `oosim init --kind planar`: the file it writes validates, loads to the planar schema's
//! defaults (the seed's keys plus every default the loader fills in), and has the planar key
//! documentation above every key.

use std::fs;

use oosim_scenario::planar::PlanarScenario;

mod common;

use common::{fresh_dir, oosim};

/// The seed's keys, written independently of `oosim init`: a 400 kg disc held by two robots on
/// its x axis, backstepping, every axis held.
const SEED: &str = r#"
name = "my_study"
duration = 30.0
[plant]
kind = "planar"
[plant.body]
mass = 400.0
inertia = 200.0
shape = "circle"
radius = 1.0
[[plant.robots]]
mass = 90.0
inertia = 10.0
footprint_radius = 0.4
grasp = [-1.0, 0.0]
base_offset = [-1.0, 0.0]
attitude_deg = 180.0
reach = 3.0
force_limit = 400.0
torque_limit = 200.0
[[plant.robots]]
mass = 90.0
inertia = 10.0
footprint_radius = 0.4
grasp = [1.0, 0.0]
base_offset = [1.0, 0.0]
reach = 3.0
force_limit = 400.0
torque_limit = 200.0
[controller]
kind = "backstepping"
body_gain = 1.0
robot_gains = [2.0, 2.0]
[reference.x]
kind = "hold"
position = 0.5
[reference.y]
kind = "hold"
position = 0.0
[reference.theta]
kind = "hold"
position = 0.0
"#;

#[test]
fn init_planar_writes_a_documented_planar_scenario_with_the_defaults() {
    let dir = fresh_dir("init", "planar");
    fs::create_dir_all(&dir).unwrap();
    let file = dir.join("planar.toml");
    let out = oosim(&["init", "--kind", "planar", file.to_str().unwrap()]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (written, _) = PlanarScenario::from_path(&file).unwrap_or_else(|e| panic!("{e}"));
    let defaults = PlanarScenario::from_toml_str(SEED, "seed").unwrap();
    assert_eq!(written, defaults);
    let text = fs::read_to_string(&file).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut keys = 0;
    for (i, line) in lines.iter().enumerate() {
        if line.contains(" = ") && !line.starts_with('#') {
            keys += 1;
            assert!(
                lines[i - 1].starts_with("# ") && lines[i - 1].len() > 10,
                "`{line}` has no comment above it"
            );
        }
    }
    assert!(keys >= 40, "{keys} keys");
    for listed in [
        "# thrusters (optional, absent here)",
        "# isp (optional, absent here)",
        "plume_half_angle = 15.0",
        "torque_length = 1.0",
    ] {
        assert!(text.contains(listed), "{listed} in\n{text}");
    }
    assert!(!text.contains("settling_band"), "{text}");
    let v = oosim(&["validate", file.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0));
}
