//! `run_to_dir_until`: a run its caller stops (Ctrl-C in the Python package) renames nothing
//! into place, removes its temporary files and leaves the directory as it was; a run never
//! stopped writes the bytes of `run_to_dir`.

use std::cell::Cell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use oosim_scenario::run::{run_to_dir, run_to_dir_until, Provenance, RunError, RunOptions};
use oosim_scenario::Scenario;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "oosim-run-interrupted-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Every file in `dir` (hidden ones included), by name, with its bytes.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

fn trapezoid() -> Scenario {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper/fig05_06_trapezoid.toml");
    Scenario::from_path(&path).unwrap().scenario
}

const OPTIONS: RunOptions = RunOptions {
    stream: 0,
    reproducible: true,
};

#[test]
fn an_interrupted_run_leaves_an_earlier_runs_outputs_as_they_were() {
    let s = trapezoid();
    let dir = scratch("earlier");
    run_to_dir(&s, &dir, OPTIONS).unwrap();
    let before = contents(&dir);
    assert!(before.contains_key("summary.json") && before.contains_key("events.csv"));
    // Stopped at the 200th accepted step of some thousands: part-way.
    let polls = Cell::new(0u32);
    let stop = || {
        polls.set(polls.get() + 1);
        polls.get() >= 200
    };
    let r = run_to_dir_until(&s, &dir, OPTIONS, &Provenance::default(), &stop);
    assert!(matches!(r, Err(RunError::Interrupted)), "{r:?}");
    assert_eq!(contents(&dir), before, "no temporary, partial or lock file");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_run_into_a_new_directory_leaves_it_empty() {
    let dir = scratch("new");
    let r = run_to_dir_until(&trapezoid(), &dir, OPTIONS, &Provenance::default(), &|| {
        true
    });
    assert!(matches!(r, Err(RunError::Interrupted)), "{r:?}");
    assert!(contents(&dir).is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_never_interrupted_writes_the_bytes_of_run_to_dir() {
    let s = trapezoid();
    let (a, b) = (scratch("plain"), scratch("until"));
    run_to_dir(&s, &a, OPTIONS).unwrap();
    run_to_dir_until(&s, &b, OPTIONS, &Provenance::default(), &|| false).unwrap();
    assert_eq!(contents(&a), contents(&b));
    for d in [a, b] {
        std::fs::remove_dir_all(d).unwrap();
    }
}
