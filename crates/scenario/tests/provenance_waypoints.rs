//! The provenance hash (`scenario_sha256` in `summary.json`) covers the waypoint CSV file a
//! scenario references (`reference.file`), not only the scenario file's bytes: the same TOML
//! with a changed CSV has another hash, and a scenario without a referenced file keeps the
//! plain SHA-256 of its bytes.

use oosim_scenario::run::{sha256_hex, Provenance};
use oosim_scenario::Scenario;

const TOML: &str =
    "name = \"w\"\nduration = 2.0\n\n[reference]\nkind = \"waypoints\"\nfile = \"points.csv\"\n";

/// `scenario_sha256` of the scenario `TOML` next to a `points.csv` holding `csv`.
fn hash_with(csv: &str, dir_name: &str) -> String {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir_name);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("points.csv"), csv).unwrap();
    let path = dir.join("w.toml");
    std::fs::write(&path, TOML).unwrap();
    let loaded = Scenario::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.referenced, vec![csv.as_bytes().to_vec()]);
    Provenance::of_inputs(TOML.as_bytes(), &loaded.referenced, &[])
        .scenario_sha256
        .expect("a file's provenance has a hash")
}

#[test]
fn changing_the_waypoint_file_changes_the_hash() {
    let a = hash_with("t,x\n0,0\n1,0.5\n2,1\n", "provenance-waypoints-a");
    let b = hash_with("t,x\n0,0\n1,0.6\n2,1\n", "provenance-waypoints-b");
    assert_ne!(a, b);
    // Neither is the hash of the scenario file alone.
    assert_ne!(a, sha256_hex(TOML.as_bytes()));
    // The same inputs, the same hash.
    assert_eq!(
        a,
        hash_with("t,x\n0,0\n1,0.5\n2,1\n", "provenance-waypoints-c")
    );
}

#[test]
fn without_a_referenced_file_the_hash_is_that_of_the_scenario_bytes() {
    let src = "name = \"m\"\nduration = 2.0\n\n[reference]\nkind = \"hold\"\nposition = 0.5\n";
    let loaded = Scenario::from_toml_str(src, "m.toml").expect("loads");
    assert!(loaded.referenced.is_empty());
    let p = Provenance::of_inputs(src.as_bytes(), &loaded.referenced, &[]);
    assert_eq!(p.scenario_sha256, Some(sha256_hex(src.as_bytes())));
    assert_eq!(p, Provenance::of_file(src.as_bytes(), &[]));
}
