//! Output directories under contention and on a full disk, through the real binary and the
//! library's run path: a directory in use by another oosim process is refused with exit 2
//! (and a lock left by a killed process is not), an output name taken by a directory is
//! refused before anything is simulated, and a disk that fills up at any write leaves the
//! documented partial outputs and never an earlier run's "ok" summary.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{names_in, oosim, stderr, summary_json, BIN, FAILED_FILES};
use oosim_scenario::run::{
    claim, run_to_dir, run_to_dir_on, Layout, RunFailure, RunOptions, Storage, LOCK_FILE,
    RUN_FILES, SUMMARY_RESERVE,
};
use oosim_scenario::Scenario;

const GOOD: &str = "scenarios/examples/minimal.toml";

fn fresh_dir(name: &str) -> PathBuf {
    common::fresh_dir("cli_outdir", name)
}

fn status_of(dir: &Path) -> String {
    summary_json(dir)["status"].as_str().unwrap().to_owned()
}

/// A run of 20000 s sampled every 10 ms, events only: seconds of work, killed long before.
const LONG: &str = "name = \"long\"\nduration = 20000.0\n[controller]\nkind = \"backstepping\"\nsample_period = 0.01\n[reference]\nkind = \"hold\"\nposition = 0.5\n[output]\nstep = 0.0\n";

/// Spawns `oosim run long.toml --out out` and waits until it holds the lock of `out`.
fn spawn_long_run(base: &Path) -> (Child, PathBuf) {
    std::fs::create_dir_all(base).unwrap();
    std::fs::write(base.join("long.toml"), LONG).unwrap();
    let out = base.join("out");
    let child = Command::new(BIN)
        .args(["run", "long.toml", "--out", "out", "-q"])
        .current_dir(base)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let want = format!("{}\n", child.id());
    while std::fs::read_to_string(out.join(LOCK_FILE)).ok().as_deref() != Some(want.as_str()) {
        assert!(start.elapsed() < Duration::from_secs(60), "no lock taken");
        std::thread::sleep(Duration::from_millis(5));
    }
    (child, out)
}

#[cfg(unix)]
#[test]
fn regression_a_second_run_into_a_directory_in_use_is_refused_and_a_killed_run_s_lock_is_not() {
    // Before the lock, two runs into one --out corrupted each other's files.
    let base = fresh_dir("two-runs");
    let (mut first, out) = spawn_long_run(&base);
    let second = oosim(&["run", GOOD, "--out", out.to_str().unwrap()]);
    let err = stderr(&second);
    assert_eq!(second.status.code(), Some(2), "{err}");
    let want = format!(
        "output directory `{}` is in use by another oosim process: process {} holds the lock",
        out.display(),
        first.id()
    );
    assert!(err.contains(&want), "no {want:?} in {err}");
    assert!(err.contains("nothing was simulated"), "{err}");
    assert!(second.stdout.is_empty());
    // SIGKILL: no clean-up at all; the kernel drops the lock, the file stays.
    first.kill().unwrap();
    first.wait().unwrap();
    let mut rest = String::new();
    first
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut rest)
        .unwrap();
    assert!(
        out.join(LOCK_FILE).exists(),
        "a killed process leaves its lock file"
    );
    let again = oosim(&["run", GOOD, "--out", out.to_str().unwrap(), "-q"]);
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    assert_eq!(status_of(&out), "ok");
    assert!(
        !out.join(LOCK_FILE).exists(),
        "a finished run removes its lock file"
    );
}

#[test]
fn regression_every_writing_command_refuses_a_directory_in_use() {
    // The lock held by this test process stands for another oosim: the binary must refuse
    // it with exit 2 whatever the command, and write nothing.
    let dir = fresh_dir("held");
    let lock = claim(&dir, Layout::default()).unwrap();
    let d = dir.to_str().unwrap();
    let cases: [&[&str]; 4] = [
        &["run", GOOD, "--out", d],
        &["compare", GOOD, "--out", d],
        &["paper", "--out", d],
        &["merge", d, "--out", d],
    ];
    for args in cases {
        let o = oosim(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("is in use by another oosim process")
                || err.contains("never writes over an input"),
            "{args:?}: {err}"
        );
        assert_eq!(names_in(&dir), [LOCK_FILE], "{args:?} wrote into it");
    }
    let o = oosim(&["merge", d, "--out", &format!("{d}-merged")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is in use by another oosim process"),
        "a shard being written is not merged: {}",
        stderr(&o)
    );
    drop(lock);
}

/// Runs `args` (with `--out dir` inside) into `dir` where `name` is an empty directory:
/// exit 2 before any work, and nothing left behind but the obstacle.
fn assert_name_refused(args: &[&str], dir: &Path, name: &str, kind: &str) {
    let o = oosim(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    let want = format!("cannot hold its outputs: `{name}` is a {kind}");
    assert!(err.contains(&want), "{args:?}: no {want:?} in {err}");
    assert!(o.stdout.is_empty(), "{args:?} ran");
    assert_eq!(names_in(dir), [name], "{args:?} left files");
}

#[test]
fn regression_output_names_taken_by_directories_are_refused_before_simulating() {
    // events.csv/ as a directory used to be found only after the run (exit 1, .tmp files
    // left). The class: every file name of every command, checked up front.
    for name in RUN_FILES {
        let dir = fresh_dir(&format!("name-{name}"));
        std::fs::create_dir_all(dir.join(name)).unwrap();
        let d = dir.to_str().unwrap();
        assert_name_refused(&["run", GOOD, "--out", d], &dir, name, "directory");
    }
    for name in ["report.md", "report.html", "report.md.tmp"] {
        let dir = fresh_dir(&format!("report-{name}"));
        std::fs::create_dir_all(dir.join(name)).unwrap();
        let d = dir.to_str().unwrap();
        assert_name_refused(&["compare", GOOD, "--out", d], &dir, name, "directory");
        assert_name_refused(&["paper", "--out", d], &dir, name, "directory");
    }
    let dir = fresh_dir("figures-file");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("figures"), "").unwrap();
    let d = dir.to_str().unwrap();
    assert_name_refused(&["compare", GOOD, "--out", d], &dir, "figures", "file");
}

// ---------------------------------------------------------------------------------------------
// A full disk

/// A run with a few thousand trajectory rows: 60 s on a 10 ms grid.
fn disk_scenario() -> Scenario {
    let text = "name = \"disk\"\nduration = 60.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n[output]\nstep = 0.01\n";
    Scenario::from_toml_str(text, "disk.toml")
        .expect("a valid scenario")
        .scenario
}

fn temporaries(dir: &Path) -> Vec<String> {
    names_in(dir)
        .into_iter()
        .filter(|n| n.ends_with(".tmp") || n == LOCK_FILE || n.starts_with(".oosim"))
        .collect()
}

#[test]
fn regression_a_full_disk_at_any_write_keeps_partial_outputs_and_no_stale_ok_result() {
    // Before: a disk filling mid-run gave exit 1 with no partial files and no failed summary,
    // and an earlier complete result in the directory still said "ok".
    let scenario = disk_scenario();
    let options = RunOptions {
        stream: 0,
        reproducible: true,
    };
    let reference = fresh_dir("disk-reference");
    let (r, files) = run_to_dir(&scenario, &reference, options).unwrap();
    assert!(r.failure.is_none());
    let full_events = std::fs::read(&files.events).unwrap();
    let full_traj = std::fs::read(&files.trajectory).unwrap();
    let headers = 2 * 64;
    let total = (full_events.len() + full_traj.len() + SUMMARY_RESERVE) as u64;
    let mut budgets: Vec<u64> = vec![0, 1, 100, SUMMARY_RESERVE as u64];
    budgets.extend((0..=40).map(|i| SUMMARY_RESERVE as u64 + headers + i * (total / 40)));
    budgets.push(total + 10);
    let (mut refused, mut failed, mut finished) = (0, 0, 0);
    for budget in budgets {
        let dir = fresh_dir("disk-budget");
        // An earlier complete run in the same directory.
        run_to_dir(&scenario, &dir, options).unwrap();
        let result = run_to_dir_on(&scenario, &dir, options, &Storage::full_after(budget));
        assert_eq!(temporaries(&dir), Vec::<String>::new(), "budget {budget}");
        match result {
            Err(oosim_scenario::run::RunError::OutputDir { problem, .. }) => {
                // Nothing simulated: the earlier run's outputs are still the truth.
                assert_eq!(problem, "cannot hold the temporary output files");
                assert_eq!(status_of(&dir), "ok", "budget {budget}");
                assert_eq!(std::fs::read(dir.join("events.csv")).unwrap(), full_events);
                refused += 1;
            }
            Ok((r, out)) if r.failure.is_some() => {
                assert!(
                    matches!(r.failure, Some(RunFailure::Io(_))),
                    "budget {budget}"
                );
                assert_eq!(status_of(&dir), "failed", "budget {budget}");
                let error = r.summary.error.unwrap();
                assert!(error.contains("No space left on device"), "{error}");
                assert_eq!(names_in(&dir), FAILED_FILES, "budget {budget}");
                // Every byte that reached the disk is the complete run's.
                let ev = std::fs::read(&out.events).unwrap();
                let tr = std::fs::read(&out.trajectory).unwrap();
                assert!(full_events.starts_with(&ev) && full_traj.starts_with(&tr));
                assert!(ev.len() + tr.len() < full_events.len() + full_traj.len());
                failed += 1;
            }
            Ok((r, _)) => {
                assert!(budget >= total, "budget {budget} < {total} finished: {r:?}");
                assert_eq!(
                    std::fs::read(dir.join("trajectory.csv")).unwrap(),
                    full_traj
                );
                finished += 1;
            }
            Err(e) => panic!("budget {budget}: {e}"),
        }
    }
    assert!(
        refused >= 2 && failed >= 30 && finished >= 1,
        "{refused} {failed} {finished}"
    );
}

/// A 64 KiB tmpfs at a fresh mount point, unmounted on drop; `None` (after saying why) where
/// mounting is not permitted.
struct SmallTmpfs(PathBuf);

impl SmallTmpfs {
    fn mount(name: &str) -> Option<Self> {
        let dir = fresh_dir(name);
        std::fs::create_dir_all(&dir).unwrap();
        let st = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
            .arg(&dir)
            .output();
        match st {
            Ok(o) if o.status.success() => Some(Self(dir)),
            Ok(o) => {
                eprintln!("skipped: cannot mount a tmpfs here: {}", stderr(&o).trim());
                None
            }
            Err(e) => {
                eprintln!("skipped: cannot run mount: {e}");
                None
            }
        }
    }
}

impl Drop for SmallTmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[cfg(target_os = "linux")]
#[test]
fn regression_a_run_that_fills_a_small_tmpfs_fails_with_partial_outputs() {
    let Some(fs) = SmallTmpfs::mount("tmpfs") else {
        return;
    };
    let out = fs.0.join("out");
    std::fs::create_dir_all(&out).unwrap();
    // What an earlier complete run left (small, so that it fits).
    std::fs::write(out.join("events.csv"), "t\n").unwrap();
    std::fs::write(out.join("trajectory.csv"), "t\n").unwrap();
    std::fs::write(out.join("summary.json"), "{\"status\": \"ok\"}\n").unwrap();
    std::fs::write(
        fs.0.join("big.toml"),
        "name = \"big\"\nduration = 600.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n[output]\nstep = 0.01\n",
    )
    .unwrap();
    let o = Command::new(BIN)
        .args(["run", "big.toml", "--out", "out", "-q"])
        .current_dir(&fs.0)
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("No space left on device"), "{err}");
    assert!(err.contains("events.partial.csv"), "{err}");
    assert_eq!(names_in(&out), FAILED_FILES);
    assert_eq!(status_of(&out), "failed");
}
