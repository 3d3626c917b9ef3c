//! `oosim init [--kind free_flyers|rigid_body] FILE`: a complete scenario to start from, every
//! key with its default and a comment. The file is not written by hand: a seed of the keys
//! that have no default goes through the loader, which fills in every default, and the
//! resolved scenario is serialised by the serialiser of `scenario.toml`; so it cannot drift
//! from the schema. The comments come from one table ([`super::key_docs`]).

use std::fs::OpenOptions;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use oosim_scenario::run::resolved_toml;
use oosim_scenario::Scenario;

use super::key_docs::commented;
use crate::exit;

/// The keys without a default, per plant kind: a name, a duration, a reference (a hold at
/// 0.5 m) and, for the rigid body, the on-off PD's gains of the paper's Fig. 3 (kp = 1305 N/m,
/// kd = 870 N s/m for its 580 kg assembly).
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
        _ => None,
    }
}

/// The text `oosim init --kind KIND` writes: a comment header, then the resolved scenario.
pub fn text(kind: &str) -> Result<String, String> {
    let seed = seed(kind).ok_or_else(|| {
        format!("unknown kind `{kind}`: allowed: \"free_flyers\", \"rigid_body\"")
    })?;
    let loaded = Scenario::from_toml_str(seed, "seed").map_err(|e| e.to_string())?;
    Ok(format!(
        "# A complete oosim scenario ({kind}): every key with its default value, written by\n\
         # `oosim init`. Above each key: what it is, its unit, what is allowed (docs/scenarios.md\n\
         # has the details); keys whose absence means \"none\" are listed at the end of their\n\
         # section, commented out. Check an edit with `oosim validate FILE`, run it with\n\
         # `oosim run FILE`.\n\n{}",
        commented(&resolved_toml(&loaded.scenario))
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
