//! One line of documentation per scenario key: what it is, its unit, what is allowed (the
//! short form of docs/scenarios.md). `oosim init` puts each above its key; keys that are
//! absent by default (absence is their value) are listed as comments at the end of their
//! section, so a new user sees that they exist.
//!
//! Planar files (`[plant] kind = "planar"`) share the top-level, `[solver]`, `[controller]`
//! and reference keys where their meaning is the same; a key whose planar meaning differs has
//! its own line (`of("planar", ...)`), and a 1-D key the planar schema does not have is marked
//! `unless("planar")`. A planar file's `[reference.x]`, `[reference.y]` and
//! `[reference.theta]` take the lines of `[reference]` (on `theta` in radians).

/// The documentation of one key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyDoc {
    /// Dotted path: `section.key`, or `key` at the top level.
    pub path: &'static str,
    /// Only where this kind is in the file (a section's `kind`: `free_flyers`,
    /// `backstepping`, ...); `None`: everywhere the key appears.
    pub only: Option<&'static str>,
    /// Not where this kind is in the file (a key the schema of that kind does not have).
    pub unless: Option<&'static str>,
    /// Absent by default (its absence means "none"): listed, commented out.
    pub optional: bool,
    /// What it is, unit, allowed values: one line.
    pub doc: &'static str,
}

const fn key(path: &'static str, doc: &'static str) -> KeyDoc {
    KeyDoc {
        path,
        only: None,
        unless: None,
        optional: false,
        doc,
    }
}

const fn of(kind: &'static str, path: &'static str, doc: &'static str) -> KeyDoc {
    KeyDoc {
        path,
        only: Some(kind),
        unless: None,
        optional: false,
        doc,
    }
}

const fn optional(kind: Option<&'static str>, path: &'static str, doc: &'static str) -> KeyDoc {
    KeyDoc {
        path,
        only: kind,
        unless: None,
        optional: true,
        doc,
    }
}

impl KeyDoc {
    /// The same line, not used where `kind` is in the file.
    const fn unless(self, kind: &'static str) -> KeyDoc {
        KeyDoc {
            unless: Some(kind),
            ..self
        }
    }

    /// Whether the line applies in a file with the kinds `kinds`.
    fn applies(&self, kinds: &[String]) -> bool {
        self.only.is_none_or(|k| kinds.iter().any(|s| s == k))
            && self.unless.is_none_or(|k| kinds.iter().all(|s| s != k))
    }
}

mod planar;

/// Every line of both tables: the 1-D and shared keys, then the planar ones.
fn all_docs() -> impl Iterator<Item = &'static KeyDoc> {
    KEY_DOCS.iter().chain(planar::PLANAR_KEY_DOCS)
}

/// Every key of a scenario file (the planar-only lines are in [`planar::PLANAR_KEY_DOCS`]).
pub const KEY_DOCS: &[KeyDoc] = &[
    key(
        "name",
        "scenario name; names the output directory out/NAME (a plain file name)",
    ),
    key("duration", "run length, s; > 0"),
    optional(None, "description", "free text about the scenario"),
    key(
        "plant.kind",
        "\"free_flyers\" (body held by two robots), \"rigid_body\" (one rigid assembly) or \"planar\" (a body and 1 to 6 robots in the plane, docs/planar.md)",
    ),
    of(
        "free_flyers",
        "plant.body_mass",
        "passive body mass m0, kg; > 0",
    ),
    of(
        "rigid_body",
        "plant.body_mass",
        "mass of the whole assembly, kg; > 0",
    ),
    key(
        "plant.robot_masses",
        "robot masses [left m1, right m2], kg; each > 0",
    ),
    key(
        "plant.reach",
        "manipulator reach xm, m; > 0; the grasp needs 0 < d < reach",
    ),
    key(
        "thrusters.force",
        "thrust fm, N; > 0; one number for both or [thruster1, thruster2]",
    ),
    key(
        "thrusters.trigger",
        "relay threshold ft of the command, N; > 0; one number or [thruster1, thruster2]",
    ),
    key(
        "thrusters.hysteresis",
        "Schmitt half-width h, N; >= 0 and < trigger (on at ft + h, off at ft - h)",
    ),
    key(
        "thrusters.min_on_time",
        "minimum on-time of a firing, s; >= 0",
    ),
    key(
        "thrusters.lag",
        "valve lag [thruster1, thruster2], s; each >= 0",
    ),
    optional(
        None,
        "thrusters.isp",
        "specific impulse, s; > 0; gives propellant_mass = impulse / (isp g0)",
    ),
    key(
        "thrusters.modulator",
        "\"relay\" (valves switch on the command) or \"pwpf\" (pulse-width pulse-frequency modulator; continuous control only)",
    ),
    key(
        "thrusters.km",
        "PWPF filter gain km, dimensionless; > 0 (\"pwpf\" only; keep 1 with \"relay\")",
    ),
    key(
        "thrusters.tau",
        "PWPF filter time constant, s; > 0 (\"pwpf\" only)",
    ),
    key(
        "thrusters.u_on",
        "PWPF Schmitt on-threshold on the filter output, N; > u_off (\"pwpf\" only)",
    ),
    key(
        "thrusters.u_off",
        "PWPF Schmitt off-threshold, N; > 0 (\"pwpf\" only)",
    ),
    key(
        "controller.kind",
        "\"backstepping\" (free flyers) or \"pd_on_off\" (rigid body)",
    ),
    key(
        "controller.gains",
        "backstepping gains [K0, K1, K2], 1/s; each > 0",
    ),
    key(
        "controller.thrust_law",
        "\"paper\" (eq. 8 as printed) or \"consistent\" (re-derived, docs/model.md)",
    ),
    key(
        "controller.sample_period",
        "controller sample period, s; >= 0 and < duration; 0 = continuous time",
    ),
    key(
        "controller.mass_errors",
        "relative mass-estimate errors [body, left, right], 1; each > -1",
    ),
    optional(
        Some("backstepping"),
        "controller.mass_estimates",
        "mass estimates [m0, m1, m2], kg; each > 0; in place of mass_errors",
    ),
    key(
        "controller.manipulator_efficiency",
        "delivered / commanded manipulator force [left, right], 1; each in (0, 1]",
    ),
    optional(
        Some("backstepping"),
        "controller.manipulator_force_limit",
        "manipulator force limit, N; > 0; absent = unlimited",
    ),
    key(
        "controller.preload",
        "internal squeeze on both arms in compression, N; finite; >= 0 with push contacts; efficiency x |preload| below the force limit",
    ),
    key(
        "manipulators.contact",
        "\"grasp\" (pulls and pushes; holds at full extension) or \"push\" (presses only; needs stops = true)",
    ),
    key(
        "manipulators.restitution",
        "Newton's coefficient at the stops, d' after = -e d' before, 1; in [0, 1]",
    ),
    key(
        "manipulators.stops",
        "true: d = 0 and (grasp) d = reach are physical stops (impacts, locks); false: the paper's flag-only reach",
    ),
    key("controller.kp", "on-off PD stiffness kp, N/m; > 0"),
    of(
        "planar",
        "controller.kind",
        "\"backstepping\" (manipulators at the grasps) or \"pd_on_off\" (body and robots locked rigidly)",
    ),
    of(
        "planar",
        "controller.body_gain",
        "backstepping body gain K0 on x, y and theta, 1/s; > 0",
    ),
    of(
        "planar",
        "controller.robot_gains",
        "backstepping robot gains Kj, 1/s; one per robot, each > 0",
    ),
    of(
        "planar",
        "controller.kp",
        "on-off PD stiffness [x, y, theta], N/m, N/m, N m/rad; each >= 0",
    ),
    of(
        "planar",
        "controller.kd",
        "on-off PD damping [x, y, theta], N s/m, N s/m, N m s/rad; each >= 0",
    ),
    key("controller.kd", "on-off PD damping kd, N s/m; >= 0"),
    key(
        "sensor.velocity_noise_variance",
        "velocity measurement noise variance, m^2/s^2; >= 0; > 0 needs sample_period > 0",
    ),
    key("sensor.seed", "noise seed, integer >= 0"),
    key(
        "sensor.stream",
        "noise stream of the seed, integer >= 0 (a Monte Carlo sweep writes its sample here)",
    ),
    key(
        "reference.kind",
        "desired body trajectory: \"trapezoid\", \"sine\", \"hold\" or \"waypoints\"",
    ),
    key(
        "reference.accel",
        "trapezoid acceleration, m/s^2; finite, negative moves towards -x",
    ),
    key("reference.ramp_time", "trapezoid ramp length, s; > 0"),
    key(
        "reference.cruise_time",
        "trapezoid constant-velocity length, s; >= 0",
    ),
    key("reference.start", "time the trapezoid starts, s; >= 0"),
    key(
        "reference.origin",
        "position held before the trapezoid starts, m; finite",
    ),
    key("reference.amplitude", "sine amplitude, m; finite"),
    key("reference.omega", "sine angular frequency, rad/s; > 0"),
    key("reference.phase", "sine phase at t = 0, rad; finite"),
    key("reference.offset", "sine centre, m; finite"),
    key("reference.position", "position held, m; finite"),
    key(
        "reference.times",
        "waypoint times, s; at least 2, strictly increasing (unless file)",
    ),
    key(
        "reference.positions",
        "waypoint positions, m; finite, as many as times (unless file)",
    ),
    optional(
        Some("waypoints"),
        "reference.velocities",
        "waypoint velocities, m/s; finite, as many as times; absent = estimated",
    ),
    optional(
        None,
        "initial.x0",
        "initial body position, m; finite; absent = 0",
    ),
    optional(
        None,
        "initial.v0",
        "initial body velocity, m/s; finite; absent = 0",
    ),
    optional(
        Some("free_flyers"),
        "initial.x1",
        "initial left robot position, m; absent = x0 - reach/2; 0 < x0 - x1 < reach",
    ),
    optional(
        Some("free_flyers"),
        "initial.v1",
        "initial left robot velocity, m/s; absent = 0",
    ),
    optional(
        Some("free_flyers"),
        "initial.x2",
        "initial right robot position, m; absent = x0 + reach/2; 0 < x2 - x0 < reach",
    ),
    optional(
        Some("free_flyers"),
        "initial.v2",
        "initial right robot velocity, m/s; absent = 0",
    ),
    key("solver.rtol", "relative tolerance, 1; in [1e-14, 1e-2]"),
    key("solver.atol", "absolute tolerance, state units; in (0, 1]"),
    optional(
        None,
        "solver.h_max",
        "largest step, s; > 0; absent = bounded by the run",
    ),
    key(
        "solver.max_steps",
        "most step attempts before the run fails, integer >= 1",
    ),
    key(
        "solver.zeno_max_jumps",
        "most jumps within zeno_window before the run fails (Zeno), integer >= 1",
    ),
    key("solver.zeno_window", "window of the Zeno check, s; >= 0"),
    key(
        "solver.guard_samples",
        "interior points per step where guards are sampled, integer in [0, 64]",
    ),
    key(
        "solver.error_norm",
        "step error norm: \"max\" (every component) or \"rms\"",
    ),
    key(
        "solver.method",
        "engine: \"exact\" (matrix exponential), \"dp5\" (Dormand-Prince) or \"auto\"",
    ),
    key(
        "output.step",
        "trajectory.csv grid spacing, s; >= 0; 0 = events only",
    ),
    optional(
        None,
        "output.settling_band",
        "settling band of the body error, m; > 0; absent = 2 % of the step, or 0.01 m",
    )
    .unless("planar"),
];

/// The sections of a planar file's references, one per axis: their keys are those of
/// `[reference]`, with radians in place of metres on `theta`.
const AXES: [&str; 3] = ["reference.x.", "reference.y.", "reference.theta."];

/// The path whose documentation applies to `path`: a planar axis's reference key is
/// documented as the `[reference]` key.
fn documented_path(path: &str) -> std::borrow::Cow<'_, str> {
    match AXES.iter().find_map(|a| path.strip_prefix(a)) {
        Some(rest) => format!("reference.{rest}").into(),
        None => path.into(),
    }
}

/// The documentation of `path` where the file has the kinds `kinds`.
pub fn doc_of(path: &str, kinds: &[String]) -> Option<&'static KeyDoc> {
    let path = documented_path(path);
    let fits = |d: &&KeyDoc| d.path == path && d.applies(kinds);
    all_docs()
        .filter(fits)
        .find(|d| d.only.is_some())
        .or_else(|| all_docs().find(fits))
}

/// The `[reference]` section an axis section of a planar file stands for (`reference.x` and
/// the others), or the section itself.
fn documented_section(section: &str) -> &str {
    if AXES.iter().any(|a| a.strip_suffix('.') == Some(section)) {
        "reference"
    } else {
        section
    }
}

/// The comment line of `doc` for a key of `section`: on a planar file's `y` and `theta`
/// reference axes, the 1-D line's direction (`-x`) is that axis's.
fn doc_line(section: &str, doc: &str) -> String {
    match section {
        "reference.y" => format!("# {}\n", doc.replace("towards -x", "towards -y")),
        "reference.theta" => format!(
            "# (theta: rad in place of m) {}\n",
            doc.replace("towards -x", "towards negative theta")
        ),
        _ => format!("# {doc}\n"),
    }
}

/// `toml` (as the serialiser of scenario.toml writes it: `[section]` and `[[array]]` headers
/// and `key = value` lines) with each key's documentation on the line above it, and the
/// optional keys a section does not set listed as comments at its end. A key without
/// documentation is left bare (the tests check that none is). Each `[[array]]` element is a
/// section of its own (its optional keys are listed per element); a reference axis's kind
/// counts for its own section only.
pub fn commented(toml: &str) -> String {
    let mut out = String::new();
    let mut section = String::new();
    let mut kinds: Vec<String> = Vec::new();
    let mut seen: Vec<String> = Vec::new();
    // Where the kinds stood when the current reference axis section began.
    let mut axis_mark: Option<usize> = None;
    let close = |section: &str, seen: &[String], kinds: &[String], out: &mut String| {
        let prefix = match documented_section(section) {
            "" => String::new(),
            s => format!("{s}."),
        };
        let own = if section.is_empty() {
            String::new()
        } else {
            format!("{section}.")
        };
        let missing: Vec<&KeyDoc> = all_docs()
            .filter(|d| {
                d.optional
                    && d.path
                        .strip_prefix(&prefix)
                        .is_some_and(|k| !k.contains('.'))
            })
            .filter(|d| {
                let key = &d.path[prefix.len()..];
                !seen.iter().any(|s| *s == format!("{own}{key}"))
            })
            .filter(|d| d.applies(kinds))
            .collect();
        for d in missing {
            let key = &d.path[prefix.len()..];
            out.push_str(&format!("# {key} (optional, absent here): {}\n", d.doc));
        }
    };
    for line in toml.lines() {
        let trimmed = line.trim();
        let header = trimmed
            .strip_prefix("[[")
            .and_then(|s| s.strip_suffix("]]"))
            .map(|n| (n, true))
            .or_else(|| {
                trimmed
                    .strip_prefix('[')
                    .and_then(|s| s.strip_suffix(']'))
                    .map(|n| (n, false))
            });
        if let Some((name, array)) = header {
            // A sub-table is its parent's key: present.
            seen.push(name.to_owned());
            // The blank line the serialiser puts before a header stays before it.
            let blank = out.ends_with("\n\n");
            if blank {
                out.pop();
            }
            close(&section, &seen, &kinds, &mut out);
            if blank {
                out.push('\n');
            }
            if let Some(n) = axis_mark.take() {
                kinds.truncate(n);
            }
            if documented_section(name) != name {
                axis_mark = Some(kinds.len());
            }
            if array {
                let inner = format!("{name}.");
                seen.retain(|p| !p.starts_with(&inner));
            }
            section = name.to_owned();
            out.push_str(line);
            out.push('\n');
            continue;
        }
        if let Some((k, v)) = trimmed.split_once(" = ") {
            let path = if section.is_empty() {
                k.to_owned()
            } else {
                format!("{section}.{k}")
            };
            if k == "kind" {
                kinds.push(v.trim_matches('"').to_owned());
            }
            if let Some(d) = doc_of(&path, &kinds) {
                out.push_str(&doc_line(&section, d.doc));
            }
            seen.push(path);
        }
        out.push_str(line);
        out.push('\n');
    }
    close(&section, &seen, &kinds, &mut out);
    out
}

#[cfg(test)]
mod tests;
