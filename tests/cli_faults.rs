//! `oosim run` when a run cannot finish or its outputs cannot be written, through the real
//! binary: run faults (non-finite state, step-size underflow, Zeno, too many steps) exit 1 and
//! keep `*.partial.csv` with a failed `summary.json`; unusable output directories exit 2
//! before anything is simulated; reach violations are events and summary flags; identical
//! inputs give identical bytes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;

use common::{names_in, oosim, root, stderr, summary_json, FAILED_FILES, FINISHED_FILES};

/// A fresh, not yet existing directory for this suite.
fn fresh_dir(name: &str) -> PathBuf {
    common::fresh_dir("cli_faults", name)
}

fn run(scenario: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", scenario, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    oosim(&args)
}

/// The `t` column of a CSV file (first column, after the header).
fn times(path: &Path) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Run faults

/// (fixture stem, what the message must contain, the failure time range (s))
const FAULTS: &[(&str, &[&str], (f64, f64))] = &[
    (
        "zeno_min_on_time",
        &[
            "Zeno accumulation at t = 23.59",
            "201 jumps within 1e-6 s",
            "thruster1",
            "Try: `thrusters.hysteresis` > 0",
            "`solver.zeno_max_jumps` (now 200)",
        ],
        (20.0, 30.0),
    ),
    (
        "zeno_limits",
        &[
            "Zeno accumulation at t = ",
            "4 jumps within 10 s, the last on `thruster1`",
            "`solver.zeno_max_jumps` (now 3)",
        ],
        (1.0, 120.0),
    ),
    (
        "non_finite_sampled_gains",
        &[
            "non-finite state at t = 7.5",
            "component 13 `manipulator_energy_recuperated`",
            "the closed loop diverged",
            "Try: a sampled loop is unstable when a gain times `controller.sample_period` (= 0.1 s)",
        ],
        (5.0, 10.0),
    ),
    (
        "step_underflow_h_max",
        &[
            "step size underflow at t = 0 s: h = 1e-16 s",
            "Try: `solver.h_max` = 1e-16 s is below what the time t = 0 s can resolve",
        ],
        (0.0, 0.0),
    ),
    (
        "too_many_steps",
        &[
            "too many steps: 50 step attempts by t = ",
            "Try: raise `solver.max_steps`",
        ],
        (0.1, 60.0),
    ),
];

#[test]
fn every_fault_fixture_is_in_the_table() {
    let n = std::fs::read_dir(root().join("tests/fixtures/faults"))
        .unwrap()
        .count();
    assert_eq!(n, FAULTS.len());
}

#[test]
fn run_faults_exit_1_with_a_typed_message_and_keep_partial_outputs() {
    let mut problems = Vec::new();
    for &(stem, needles, (t_lo, t_hi)) in FAULTS {
        let file = format!("tests/fixtures/faults/{stem}.toml");
        let out = fresh_dir(&format!("fault-{stem}"));
        let o = run(&file, &out, &[]);
        let text = stderr(&o);
        if o.status.code() != Some(1) {
            problems.push(format!("{stem}: exit {:?}\n{text}", o.status.code()));
            continue;
        }
        if !text.contains(&format!("error: {file}: the run failed: ")) {
            problems.push(format!("{stem}: no headline in\n{text}"));
        }
        for n in needles {
            if !text.contains(n) {
                problems.push(format!("{stem}: no {n:?} in\n{text}"));
            }
        }
        // Only partial outputs, no file that looks finished, no temporary left behind.
        let names = names_in(&out);
        if names != FAILED_FILES {
            problems.push(format!("{stem}: files {names:?}"));
            continue;
        }
        let s = summary_json(&out);
        let t_end = s["t_end"].as_f64().unwrap();
        if s["status"] != "failed" || !(t_lo..=t_hi).contains(&t_end) {
            problems.push(format!(
                "{stem}: summary status {} t_end {t_end}",
                s["status"]
            ));
        }
        // The summary's error is the message printed.
        let err = s["error"].as_str().unwrap_or("");
        if err.is_empty() || !text.contains(err) {
            problems.push(format!("{stem}: summary error {err:?}"));
        }
        // The partial trajectory runs from 0 up to the failure, in order.
        let t = times(&out.join("trajectory.partial.csv"));
        let ordered = t.windows(2).all(|w| w[0] <= w[1]);
        if t.first() != Some(&0.0) || !ordered || *t.last().unwrap() > t_end {
            problems.push(format!(
                "{stem}: trajectory times {:?}..{:?} (t_end {t_end})",
                t.first(),
                t.last()
            ));
        }
        if t_end > 1.0 && *t.last().unwrap() < t_end - 0.2 {
            problems.push(format!("{stem}: trajectory stops at {:?}", t.last()));
        }
        let ev = times(&out.join("events.partial.csv"));
        if ev.iter().any(|&te| te > t_end) {
            problems.push(format!("{stem}: an event after the failure"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn regression_failed_run_removes_the_complete_outputs_of_an_earlier_run() {
    // Before the fix a failed run into the directory of an earlier good run left that run's
    // events.csv and trajectory.csv next to the new summary.json saying "failed".
    let out = fresh_dir("stale");
    let good = run(
        "tests/fixtures/warnings/trigger_above_force.toml",
        &out,
        &["-q"],
    );
    assert_eq!(good.status.code(), Some(0), "{}", stderr(&good));
    assert_eq!(names_in(&out), FINISHED_FILES);
    let bad = run("tests/fixtures/faults/too_many_steps.toml", &out, &["-q"]);
    assert_eq!(bad.status.code(), Some(1));
    assert_eq!(names_in(&out), FAILED_FILES);
    assert_eq!(summary_json(&out)["status"], "failed");
    // And back: a good run removes the partial files of the failed one.
    let good = run(
        "tests/fixtures/warnings/trigger_above_force.toml",
        &out,
        &["-q"],
    );
    assert_eq!(good.status.code(), Some(0));
    assert_eq!(names_in(&out), FINISHED_FILES);
    assert_eq!(summary_json(&out)["status"], "ok");
}

// ---------------------------------------------------------------------------------------------
// Output directory

const GOOD: &str = "scenarios/examples/minimal.toml";

/// An output directory that cannot be used: exit 2, a message naming it, nothing simulated
/// (no summary on stdout, no summary.json).
fn assert_unusable(out: &Path, problem: &str) -> String {
    let o = run(GOOD, out, &[]);
    let text = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{text}");
    assert!(
        o.stdout.is_empty(),
        "simulated: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    let headline = format!(
        "error: {GOOD}: output directory `{}` {problem}",
        out.display()
    );
    assert!(text.contains(&headline), "no {headline:?} in {text}");
    assert!(text.contains("nothing was simulated"), "{text}");
    text
}

#[test]
fn an_output_dir_under_a_regular_file_is_bad_input() {
    // Works as root too: no permission bit is involved, a file cannot have children.
    let base = fresh_dir("under-file");
    std::fs::create_dir_all(&base).unwrap();
    let file = base.join("plain");
    std::fs::write(&file, "not a directory\n").unwrap();
    let out = file.join("x");
    assert_unusable(
        &out,
        "cannot be created: a component of its path is a file, not a directory",
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a directory\n");
}

#[test]
fn an_output_dir_that_is_a_file_is_bad_input() {
    let base = fresh_dir("is-file");
    std::fs::create_dir_all(&base).unwrap();
    let out = base.join("out");
    std::fs::write(&out, "x").unwrap();
    assert_unusable(&out, "is not a directory");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "x");
}

#[cfg(target_os = "linux")]
#[test]
fn an_output_dir_on_a_filesystem_that_refuses_it_is_bad_input() {
    // sysfs refuses new directories to everyone, root included.
    let out = Path::new("/sys/oosim-cli-faults-test");
    assert_unusable(out, "cannot be created");
    assert!(!out.exists());
}

/// A directory that refuses new files: `chmod` for ordinary users; as root, whom permission
/// bits do not stop, the immutable attribute (`chattr +i`, ext4 and most Linux filesystems).
/// Returns `None` (after saying why) if neither can be arranged here.
struct ReadOnlyDir {
    path: PathBuf,
    immutable: bool,
}

impl ReadOnlyDir {
    fn new(path: PathBuf) -> Option<Self> {
        use std::os::unix::fs::PermissionsExt;
        std::fs::create_dir_all(&path).unwrap();
        let probe = path.join("probe");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o555)).unwrap();
        if std::fs::write(&probe, "").is_err() {
            return Some(Self {
                path,
                immutable: false,
            });
        }
        let _ = std::fs::remove_file(&probe);
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
        let chattr = Command::new("chattr").arg("+i").arg(&path).status();
        if chattr.is_ok_and(|s| s.success()) && std::fs::write(&probe, "").is_err() {
            return Some(Self {
                path,
                immutable: true,
            });
        }
        eprintln!("cannot make a read-only directory here (neither chmod nor chattr +i works)");
        None
    }
}

impl Drop for ReadOnlyDir {
    fn drop(&mut self) {
        use std::os::unix::fs::PermissionsExt;
        if self.immutable {
            let _ = Command::new("chattr").arg("-i").arg(&self.path).status();
        }
        let _ = std::fs::set_permissions(&self.path, std::fs::Permissions::from_mode(0o755));
    }
}

#[cfg(unix)]
#[test]
fn a_read_only_output_dir_is_bad_input() {
    let Some(dir) = ReadOnlyDir::new(fresh_dir("read-only")) else {
        return;
    };
    assert_unusable(&dir.path, "is not writable");
    assert!(names_in(&dir.path).is_empty());
}

#[test]
fn an_output_dir_whose_temporary_name_is_taken_is_bad_input() {
    // A directory where the temporary file should go: found before any file is created
    // (tests/cli_outdir.rs checks every output name of every command).
    let out = fresh_dir("tmp-taken");
    std::fs::create_dir_all(out.join(".trajectory.csv.tmp")).unwrap();
    let err = assert_unusable(&out, "cannot hold its outputs");
    assert!(
        err.contains("`.trajectory.csv.tmp` is a directory"),
        "{err}"
    );
    // No temporary file was created; the obstacle is untouched.
    assert_eq!(names_in(&out), [".trajectory.csv.tmp"]);
}

#[test]
fn a_finished_run_leaves_only_its_four_files() {
    let out = fresh_dir("clean");
    let o = run(GOOD, &out, &["-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(names_in(&out), FINISHED_FILES);
}

// ---------------------------------------------------------------------------------------------
// Reach violations

#[test]
fn reach_violations_are_events_and_summary_flags() {
    let out = fresh_dir("reach");
    let o = run("scenarios/examples/sine_from_rest.toml", &out, &["-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    let rows: Vec<Vec<&str>> = events
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let violations: Vec<&Vec<&str>> = rows.iter().filter(|r| r[1] == "reach_violation").collect();
    let restored: Vec<&Vec<&str>> = rows.iter().filter(|r| r[1] == "reach_restored").collect();
    assert!(!violations.is_empty(), "no reach_violation rows");
    let s = summary_json(&out);
    assert_eq!(s["within_reach"], false);
    assert_eq!(s["reach"], 3.0);
    assert_eq!(
        s["reach_violations"].as_u64().unwrap(),
        violations.len() as u64
    );
    // Each row is on the boundary of (0, reach) and names its distance; the summary's extrema
    // agree that the distance went outside.
    for r in violations.iter().chain(&restored) {
        let d: f64 = r[3].parse().unwrap();
        assert!(d.abs() < 1e-6 || (d - 3.0).abs() < 1e-6, "{r:?}");
        assert!(r[2] == "distance1" || r[2] == "distance2", "{r:?}");
    }
    let (dmin, dmax) = (&s["distance_min"], &s["distance_max"]);
    let outside =
        (0..2).any(|k| dmin[k].as_f64().unwrap() <= 0.0 || dmax[k].as_f64().unwrap() >= 3.0);
    assert!(outside, "{dmin} {dmax}");
    // Violations and restorations alternate per distance, starting with a violation.
    for name in ["distance1", "distance2"] {
        let kinds: Vec<&str> = rows
            .iter()
            .filter(|r| r[2] == name && r[1].starts_with("reach_"))
            .map(|r| r[1])
            .collect();
        for (i, k) in kinds.iter().enumerate() {
            let want = if i % 2 == 0 {
                "reach_violation"
            } else {
                "reach_restored"
            };
            assert_eq!(*k, want, "{name}: {kinds:?}");
        }
    }
}

#[test]
fn a_run_within_reach_says_so() {
    let out = fresh_dir("within");
    let o = run("scenarios/paper/fig07_08_sine.toml", &out, &["-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = summary_json(&out);
    assert_eq!(s["within_reach"], true);
    assert_eq!(s["reach_violations"], 0);
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(!events.contains("reach_violation"));
}

// ---------------------------------------------------------------------------------------------
// Determinism

fn bytes(dir: &Path) -> Vec<Vec<u8>> {
    FINISHED_FILES
        .iter()
        .map(|f| std::fs::read(dir.join(f)).unwrap())
        .collect()
}

#[test]
fn same_scenario_same_seed_gives_identical_bytes() {
    let scenario = "scenarios/paper/fig09_10_robust.toml";
    let (a, b) = (fresh_dir("det-a"), fresh_dir("det-b"));
    for dir in [&a, &b] {
        let o = run(scenario, dir, &["-q", "--reproducible"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let (ba, bb) = (bytes(&a), bytes(&b));
    for (k, f) in FINISHED_FILES.iter().enumerate() {
        assert!(ba[k] == bb[k], "{f} differs between two identical runs");
    }
    assert_eq!(summary_json(&a)["solver_seconds"], 0.0);
    // Not vacuous: the noise matters, so another seed gives other bytes.
    let src = std::fs::read_to_string(root().join(scenario)).unwrap();
    assert!(src.contains("seed = 1\n"));
    let other = fresh_dir("det-seed");
    std::fs::create_dir_all(&other).unwrap();
    let reseeded = other.join("reseeded.toml");
    std::fs::write(&reseeded, src.replace("seed = 1\n", "seed = 2\n")).unwrap();
    let out = other.join("out");
    let o = run(reseeded.to_str().unwrap(), &out, &["-q", "--reproducible"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let bo = bytes(&out);
    assert!(bo[0] != ba[0] && bo[1] != ba[1], "the seed changes nothing");
}

#[test]
fn without_reproducible_only_solver_seconds_differ() {
    let scenario = "scenarios/paper/fig05_06_trapezoid.toml";
    let (a, b) = (fresh_dir("wall-a"), fresh_dir("wall-b"));
    for dir in [&a, &b] {
        let o = run(scenario, dir, &["-q"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let (ba, bb) = (bytes(&a), bytes(&b));
    assert!(ba[0] == bb[0] && ba[1] == bb[1]);
    let (mut sa, mut sb) = (summary_json(&a), summary_json(&b));
    assert!(sa["solver_seconds"].as_f64().unwrap() > 0.0);
    sa["solver_seconds"] = 0.0.into();
    sb["solver_seconds"] = 0.0.into();
    assert_eq!(sa, sb);
}
