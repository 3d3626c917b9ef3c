//! Short scenarios and sweep files written into a fresh temporary directory.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An 8 s trapezoid with the robustness case's four inaccuracies (smaller), sampled at 50 Hz.
pub const SHORT_ROBUST: &str = r#"name = "short_robust"
duration = 8.0

[plant]
kind = "free_flyers"

[thrusters]
lag = [0.1, 0.0]

[controller]
kind = "backstepping"
sample_period = 0.02
mass_errors = [0.1, 0.05, 0.0]
manipulator_efficiency = [0.95, 1.0]

[sensor]
velocity_noise_variance = 0.01
seed = 1

[reference]
kind = "trapezoid"
accel = 0.05
ramp_time = 2.0
cruise_time = 2.0
"#;

/// The same trapezoid on a rigid 580 kg assembly with on-off PD.
pub const SHORT_PD: &str = r#"name = "short_pd"
duration = 8.0

[plant]
kind = "rigid_body"
body_mass = 580.0

[thrusters]
min_on_time = 0.1

[controller]
kind = "pd_on_off"
kp = 1305.0
kd = 870.0

[reference]
kind = "trapezoid"
accel = 0.05
ramp_time = 2.0
cruise_time = 2.0
"#;

/// A Monte Carlo over SHORT_ROBUST with `runs` runs.
pub fn mc(runs: u64) -> String {
    format!(
        r#"base = "short_robust.toml"
runs = {runs}
seed = 7

[[param]]
name = "body_mass_error"
key = "controller.mass_errors[0]"
uniform = {{ low = -0.15, high = 0.15 }}

[[param]]
key = "thrusters.lag[0]"
normal = {{ mean = 0.1, std = 0.1, low = 0.0, high = 0.3 }}

[[param]]
key = "controller.thrust_law"
choice = ["paper", "consistent"]
"#
    )
}

/// A fresh directory holding short_robust.toml, short_pd.toml and the given sweep files.
pub fn dir_with(files: &[(&str, &str)]) -> PathBuf {
    static N: AtomicU64 = AtomicU64::new(0);
    let dir = std::env::temp_dir().join(format!(
        "oosim-sweep-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("short_robust.toml"), SHORT_ROBUST).unwrap();
    std::fs::write(dir.join("short_pd.toml"), SHORT_PD).unwrap();
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    dir
}

pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}
