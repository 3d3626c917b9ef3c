//! `oosim init [--kind free_flyers|rigid_body|planar] FILE`: a complete scenario to start from, every
//! key with its default and a comment. The file is not written by hand: a seed of the keys
//! that have no default goes through the loader, which fills in every default, and the
//! resolved scenario is serialised by the serialiser of `scenario.toml`; so it cannot drift
//! from the schema. The comments come from one table ([`super::key_docs`]).

use std::fs::OpenOptions;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use oosim_scenario::planar::PlanarScenario;
use oosim_scenario::run::resolved_toml;
use oosim_scenario::Scenario;

use super::key_docs::commented;
use crate::exit;

/// The keys without a default, per plant kind: a name, a duration, a reference (a hold at
/// 0.5 m) and, for the rigid body, the on-off PD's gains of the paper's Fig. 3 (kp = 1305 N/m,
/// kd = 870 N s/m for its 580 kg assembly). The planar seed is a 400 kg disc of radius 1 m
/// held by two 90 kg robots on its x axis (firm grasps, the default thruster layout, whose
/// inner faces the plume rule disables), under backstepping with the slew file's gains, held
/// at x = 0.5 m.
pub fn seed(kind: &str) -> Option<&'static str> {
    match kind {
        "free_flyers" => Some(
            "name = \"my_study\"\nduration = 30.0\n\n[reference]\nkind = \"hold\"\nposition = 0.5\n",
        ),
        "rigid_body" => Some(
            "name = \"my_study\"\nduration = 30.0\n\n[plant]\nkind = \"rigid_body\"\n\n\
             [controller]\nkind = \"pd_on_off\"\nkp = 1305.0\nkd = 870.0\n\n\
             [reference]\nkind = \"hold\"\nposition = 0.5\n",
        ),
        "planar" => Some(PLANAR_SEED),
        _ => None,
    }
}

const PLANAR_SEED: &str = "name = \"my_study\"\nduration = 30.0\n\n\
[plant]\nkind = \"planar\"\n\n\
[plant.body]\nmass = 400.0\ninertia = 200.0\nshape = \"circle\"\nradius = 1.0\n\n\
[[plant.robots]]\nmass = 90.0\ninertia = 10.0\nfootprint_radius = 0.4\ngrasp = [-1.0, 0.0]\n\
base_offset = [-1.0, 0.0]\nattitude_deg = 180.0\nreach = 3.0\nforce_limit = 400.0\n\
torque_limit = 200.0\n\n\
[[plant.robots]]\nmass = 90.0\ninertia = 10.0\nfootprint_radius = 0.4\ngrasp = [1.0, 0.0]\n\
base_offset = [1.0, 0.0]\nreach = 3.0\nforce_limit = 400.0\ntorque_limit = 200.0\n\n\
[controller]\nkind = \"backstepping\"\nbody_gain = 1.0\nrobot_gains = [2.0, 2.0]\n\n\
[reference.x]\nkind = \"hold\"\nposition = 0.5\n\n\
[reference.y]\nkind = \"hold\"\nposition = 0.0\n\n\
[reference.theta]\nkind = \"hold\"\nposition = 0.0\n";

/// The seed of `kind` loaded (every default filled in) and serialised as `scenario.toml` is.
fn resolved(kind: &str, seed: &str) -> Result<String, String> {
    if kind == "planar" {
        let s = PlanarScenario::from_toml_str(seed, "seed").map_err(|e| e.to_string())?;
        return Ok(oosim_scenario::planar::resolved_toml(&s));
    }
    let loaded = Scenario::from_toml_str(seed, "seed").map_err(|e| e.to_string())?;
    Ok(resolved_toml(&loaded.scenario))
}

/// The text `oosim init --kind KIND` writes: a comment header, then the resolved scenario.
pub fn text(kind: &str) -> Result<String, String> {
    let seed = seed(kind).ok_or_else(|| {
        format!("unknown kind `{kind}`: allowed: \"free_flyers\", \"rigid_body\", \"planar\"")
    })?;
    let resolved = resolved(kind, seed)?;
    Ok(format!(
        "# A complete oosim scenario ({kind}): every key with its default value, written by\n\
         # `oosim init`. Above each key: what it is, its unit, what is allowed (docs/scenarios.md\n\
         # has the details); keys whose absence means \"none\" are listed at the end of their\n\
         # section, commented out. Check an edit with `oosim validate FILE`, run it with\n\
         # `oosim run FILE`.\n\n{}",
        commented(&resolved)
    ))
}

/// Writes the scenario of `kind` to `path`; refuses an existing file unless `force`.
pub fn init(path: &Path, kind: &str, force: bool) -> ExitCode {
    let text = match text(kind) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: --kind: {e}");
            return ExitCode::from(exit::USAGE);
        }
    };
    let mut options = OpenOptions::new();
    options.write(true);
    if force {
        options.create(true).truncate(true);
    } else {
        options.create_new(true);
    }
    let written = options
        .open(path)
        .and_then(|mut f| f.write_all(text.as_bytes()));
    match written {
        Ok(()) => {
            println!(
                "wrote {} ({kind}); edit it, then `oosim run {}`",
                path.display(),
                path.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            eprintln!(
                "error: {}: the file exists; nothing was written (pass --force to overwrite it)",
                path.display()
            );
            ExitCode::from(exit::USAGE)
        }
        Err(e) => {
            eprintln!("error: {}: cannot write: {e}", path.display());
            ExitCode::from(exit::USAGE)
        }
    }
}
