//! What the planar tests share: loading a shipped planar file, and how far each robot ended
//! from its nominal pose on the body.
#![allow(dead_code)]

use oosim_scenario::planar::{PlanarLoop, PlanarScenario};

/// The planar file `scenarios/planar/{name}.toml`, loaded and checked as `oosim run` does,
/// and its text.
pub fn load(name: &str) -> (PlanarScenario, String) {
    let path = format!("../../scenarios/planar/{name}.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let s = PlanarScenario::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    (s, text)
}

/// For each robot of `model` in the state `z`: its distance (m) from the nominal pose the
/// body's pose `z[0..3]` puts it at (`ri = r0 + R(theta0)(gi + bi)`), and its attitude's
/// difference from the nominal `theta0 + phi_i` (rad, signed).
pub fn robot_pose_offsets(model: &PlanarLoop, z: &[f64]) -> Vec<(f64, f64)> {
    let plant = model.plant();
    let body = [z[0], z[1], z[2]];
    (0..plant.robot_count())
        .map(|j| {
            let nominal = plant.nominal_robot_pose(body, j);
            let k = 6 * (j + 1);
            (
                (z[k] - nominal[0]).hypot(z[k + 1] - nominal[1]),
                z[k + 2] - nominal[2],
            )
        })
        .collect()
}
