//! Provenance of `oosim run`: `scenario.toml` (the scenario as resolved) reproduces the
//! summary when run again; `summary.json` records the version, the input's SHA-256 and the
//! loader's warnings; the same input gives the same bytes.

use std::fs;
use std::path::Path;

use oosim_scenario::Scenario;
use serde_json::Value;

mod common;

use common::{fresh_dir, oosim, root, FINISHED_FILES};

fn run(scenario: &Path, dir: &Path) -> Value {
    let out = oosim(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--reproducible",
        "--quiet",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Every key but the input-dependent provenance (`scenario_sha256`: the written file is not
/// the input file; `warnings`: none of the ones below raise any).
fn figures(mut v: Value) -> Value {
    let m = v.as_object_mut().unwrap();
    m.remove("scenario_sha256");
    v
}

#[test]
fn the_resolved_scenario_reproduces_the_summary() {
    for name in [
        "scenarios/paper/fig05_06_trapezoid.toml",
        "scenarios/paper/fig03_pd_limit_cycle.toml",
        "scenarios/paper/fig09_10_robust.toml",
        "scenarios/examples/minimal.toml",
    ] {
        let stem = Path::new(name).file_stem().unwrap().to_str().unwrap();
        let (a, b) = (
            fresh_dir("prov", &format!("{stem}-a")),
            fresh_dir("prov", &format!("{stem}-b")),
        );
        let first = run(Path::new(name), &a);
        let resolved = a.join("scenario.toml");
        // The resolved file loads to the same scenario as the input.
        let input = Scenario::from_path(&root().join(name)).unwrap().scenario;
        let again = Scenario::from_path(&resolved).unwrap();
        assert_eq!(again.scenario, input, "{name}");
        assert!(again.warnings.is_empty(), "{name}");
        let second = run(&resolved, &b);
        assert_eq!(figures(first), figures(second), "{name}");
        // ... and says every section, defaults included.
        let text = fs::read_to_string(&resolved).unwrap();
        for key in ["[solver]", "max_steps", "zeno_window", "method", "[output]"] {
            assert!(text.contains(key), "{name}: {key} in\n{text}");
        }
    }
}

#[test]
fn summary_records_version_sha256_and_warnings() {
    let name = "tests/fixtures/warnings/trigger_above_force.toml";
    let dir = fresh_dir("prov", "warnings");
    let s = run(Path::new(name), &dir);
    assert_eq!(s["oosim_version"], env!("CARGO_PKG_VERSION"));
    // SHA-256 checked against the standard's "abc" vector through the same function, and
    // the recorded value against the file's bytes.
    assert_eq!(
        oosim_scenario::run::sha256_hex(b"abc"),
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    );
    let bytes = fs::read(root().join(name)).unwrap();
    assert_eq!(
        s["scenario_sha256"],
        oosim_scenario::run::sha256_hex(&bytes)
    );
    let w = s["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0]["code"], "trigger_above_force");
    assert_eq!(w[0]["key"], "thrusters.trigger");
    assert!(w[0]["message"].as_str().unwrap().contains("trigger"));
}

#[test]
fn the_same_input_gives_the_same_bytes() {
    let name = Path::new("scenarios/paper/fig07_08_sine.toml");
    let (a, b) = (fresh_dir("prov", "bytes-a"), fresh_dir("prov", "bytes-b"));
    run(name, &a);
    run(name, &b);
    for f in FINISHED_FILES {
        assert_eq!(
            fs::read(a.join(f)).unwrap(),
            fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

/// A sweep's sweep.json records the version, the SHA-256 of the sweep file and of each base,
/// and the bases' loader warnings (which are printed, too, as `oosim run` prints them).
#[test]
fn sweep_json_records_version_hashes_and_base_warnings() {
    let dir = fresh_dir("prov", "sweep");
    let inputs = dir.join("inputs");
    fs::create_dir_all(&inputs).unwrap();
    let base = fs::read(root().join("tests/fixtures/warnings/trigger_above_force.toml")).unwrap();
    fs::write(inputs.join("base.toml"), &base).unwrap();
    let sweep = "name = \"warned\"\n\n[[bases]]\nlabel = \"b\"\nscenario = \"base.toml\"\n\n\
                 [[param]]\nname = \"force\"\nkey = \"thrusters.force\"\nvalues = [20.0, 30.0]\n";
    fs::write(inputs.join("sweep.toml"), sweep).unwrap();
    let out_dir = dir.join("out");
    let out = oosim(&[
        "sweep",
        inputs.join("sweep.toml").to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("trigger_above_force"),
        "the base's warning is printed: {err}"
    );
    let meta: Value =
        serde_json::from_str(&fs::read_to_string(out_dir.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(meta["oosim_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(
        meta["sweep_sha256"],
        oosim_scenario::run::sha256_hex(sweep.as_bytes())
    );
    let bases = meta["base_files"].as_array().unwrap();
    assert_eq!(bases.len(), 1);
    assert_eq!(bases[0]["label"], "b");
    assert_eq!(bases[0]["sha256"], oosim_scenario::run::sha256_hex(&base));
    assert_eq!(bases[0]["warnings"][0]["code"], "trigger_above_force");
    assert_eq!(bases[0]["warnings"][0]["key"], "thrusters.trigger");
}
