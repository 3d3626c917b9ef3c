//! `oosim sweep` and `oosim merge` end to end: thread-count independence, shards merged
//! back to the same bytes, `--only` and `--emit`, bad sweep files (exit 2 with the line and
//! the closest key), Ctrl-C followed by `--resume`, a second sweep or merge into a directory
//! in use, output names taken by directories, `merge --force`, and `--run-timeout`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

const BASE: &str = r#"name = "cli_short"
duration = 6.0
[thrusters]
lag = [0.1, 0.0]
[controller]
kind = "backstepping"
sample_period = 0.02
mass_errors = [0.1, 0.05, 0.0]
[sensor]
velocity_noise_variance = 0.01
[reference]
kind = "trapezoid"
accel = 0.05
ramp_time = 2.0
cruise_time = 1.0
"#;

fn sweep_text(runs: u64) -> String {
    format!(
        "base = \"base.toml\"\nruns = {runs}\nseed = 11\n\n[[param]]\nkey = \"controller.mass_errors[0]\"\nuniform = {{ low = -0.15, high = 0.15 }}\n\n[[param]]\nkey = \"sensor.velocity_noise_variance\"\nuniform = {{ low = 0.0, high = 0.04 }}\n"
    )
}

fn temp_dir(sweep: &str) -> PathBuf {
    static N: AtomicU64 = AtomicU64::new(0);
    let dir = std::env::temp_dir().join(format!(
        "oosim-cli-sweep-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("base.toml"), BASE).unwrap();
    std::fs::write(dir.join("mc.toml"), sweep).unwrap();
    dir
}

fn oosim(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oosim"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "status {:?}\nstdout {}\nstderr {}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn threads_shards_and_merge_give_the_same_runs_csv() {
    let dir = temp_dir(&sweep_text(8));
    ok(&oosim(
        &dir,
        &["sweep", "mc.toml", "--jobs", "1", "--out", "j1"],
    ));
    ok(&oosim(
        &dir,
        &["sweep", "mc.toml", "--jobs", "2", "--out", "j2", "--quiet"],
    ));
    let one = read(dir.join("j1/runs.csv"));
    assert_eq!(one, read(dir.join("j2/runs.csv")));
    assert_eq!(one.lines().count(), 9);
    for f in ["report.md", "report.html", "timing.json", "sweep.json"] {
        assert!(dir.join("j1").join(f).exists(), "{f}");
    }
    for k in 1..=2 {
        let shard = format!("{k}/2");
        let out = format!("shard_{k}");
        ok(&oosim(
            &dir,
            &["sweep", "mc.toml", "--shard", &shard, "--out", &out, "-q"],
        ));
    }
    let o = oosim(&dir, &["merge", "shard_1", "shard_2", "--out", "merged"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("merged 8 runs"));
    assert_eq!(read(dir.join("merged/runs.csv")), one);
    assert_eq!(
        read(dir.join("merged/sweep.json")),
        read(dir.join("j1/sweep.json"))
    );
    assert_eq!(
        read(dir.join("merged/report.md")),
        read(dir.join("j1/report.md"))
    );

    // Merging one shard alone names the missing runs.
    let o = oosim(&dir, &["merge", "shard_1", "--out", "half"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("4 of 8 runs are missing: 1, 3, 5, 7"));

    // An existing sweep directory is not overwritten.
    let o = oosim(&dir, &["sweep", "mc.toml", "--out", "j1", "-q"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
}

#[test]
fn only_re_runs_one_run_with_its_row_s_numbers_and_emit_prints_its_scenario() {
    let dir = temp_dir(&sweep_text(4));
    ok(&oosim(&dir, &["sweep", "mc.toml", "--out", "all", "-q"]));
    ok(&oosim(
        &dir,
        &["sweep", "mc.toml", "--only", "2", "--out", "run2", "-q"],
    ));
    let summary: serde_json::Value =
        serde_json::from_str(&read(dir.join("run2/summary.json"))).unwrap();
    let csv = read(dir.join("all/runs.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(3).unwrap().split(',').collect();
    assert_eq!(row[0], "2");
    // The metrics located on the steps too: the sweep's run records no trajectory, the
    // --only run does (output.step of the base), and the figures are the same.
    for metric in [
        "max_abs_body_error",
        "thruster_impulse",
        "rhs_evals",
        "settling_band",
        "settling_time",
        "overshoot",
        "opposing_firing_time",
        "opposing_impulse",
        "impulse_manoeuvre",
        "impulse_hold",
    ] {
        let c = header.iter().position(|h| *h == metric).unwrap();
        let want = match &summary[metric] {
            serde_json::Value::Null => String::new(),
            v => v.to_string(),
        };
        assert_eq!(row[c], want, "{metric}");
    }
    for (k, column) in ["peak_manipulator_force_1", "peak_manipulator_force_2"]
        .iter()
        .enumerate()
    {
        let c = header.iter().position(|h| h == column).unwrap();
        assert_eq!(
            row[c],
            summary["peak_manipulator_force"][k].to_string(),
            "{column}"
        );
    }
    assert!(dir.join("run2/trajectory.csv").exists());
    let o = oosim(&dir, &["sweep", "mc.toml", "--emit", "2"]);
    ok(&o);
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text, read(dir.join("run2/scenario.toml")));
    let c = header
        .iter()
        .position(|h| *h == "controller.mass_errors[0]")
        .unwrap();
    assert!(
        text.contains(&format!("mass_errors = [{}, ", row[c])),
        "{text}"
    );
    let o = oosim(&dir, &["sweep", "mc.toml", "--emit", "4"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("runs 0 to 3"));
}

/// Regression: a Monte Carlo run's scenario.toml named its noise stream only in a comment, so
/// `oosim run` on that file alone drew other noise than the sweep's row. It now carries
/// `sensor.stream` and replays the row's numbers.
#[test]
fn a_monte_carlo_run_s_scenario_toml_replays_its_noise_alone() {
    let dir = temp_dir(&sweep_text(4));
    ok(&oosim(&dir, &["sweep", "mc.toml", "--out", "all", "-q"]));
    ok(&oosim(
        &dir,
        &["sweep", "mc.toml", "--only", "3", "--out", "run3", "-q"],
    ));
    let text = read(dir.join("run3/scenario.toml"));
    assert!(text.contains("stream = 3"), "{text}");
    std::fs::write(dir.join("replay.toml"), &text).unwrap();
    ok(&oosim(
        &dir,
        &[
            "run",
            "replay.toml",
            "--out",
            "replay",
            "--reproducible",
            "-q",
        ],
    ));
    let summary: serde_json::Value =
        serde_json::from_str(&read(dir.join("replay/summary.json"))).unwrap();
    let csv = read(dir.join("all/runs.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(4).unwrap().split(',').collect();
    assert_eq!(row[0], "3");
    for metric in [
        "max_abs_body_error",
        "rms_body_error",
        "thruster_impulse",
        "firings",
    ] {
        let c = header.iter().position(|h| *h == metric).unwrap();
        assert_eq!(row[c], summary[metric].to_string(), "{metric}");
    }
}

#[test]
fn a_bad_sweep_file_exits_2_naming_line_and_key() {
    let dir = temp_dir(&sweep_text(4).replace(
        "sensor.velocity_noise_variance",
        "sensor.velocity_noise_varience",
    ));
    let o = oosim(&dir, &["sweep", "mc.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("mc.toml:10:"), "{err}");
    assert!(
        err.contains("did you mean `sensor.velocity_noise_variance`?"),
        "{err}"
    );
    assert!(!dir.join("out").exists(), "nothing written");
    let o = oosim(&dir, &["sweep", "mc.toml", "--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2));
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_cleanly_and_resume_finishes_with_the_same_bytes() {
    let runs = 300;
    let dir = temp_dir(&sweep_text(runs));
    let child = Command::new(env!("CARGO_BIN_EXE_oosim"))
        .current_dir(&dir)
        .args(["sweep", "mc.toml", "--out", "out", "--jobs", "2"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let csv = dir.join("out/runs.csv");
    let start = Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 4 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no rows appeared"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted:") && err.contains("--resume"),
        "{err}"
    );
    let kept = read(csv.clone()).lines().count() as u64 - 1;
    assert!(kept >= 3 && kept < runs, "{kept} rows kept");
    assert!(
        !dir.join("out/report.md").exists(),
        "no report for an unfinished sweep"
    );

    ok(&oosim(
        &dir,
        &["sweep", "mc.toml", "--out", "out", "--resume", "-q"],
    ));
    ok(&oosim(&dir, &["sweep", "mc.toml", "--out", "fresh", "-q"]));
    assert_eq!(read(csv), read(dir.join("fresh/runs.csv")));
}

/// Spawns `oosim sweep mc.toml --out out` in `dir` and waits until rows appear (it then holds
/// the lock of `out`).
fn spawn_sweep(dir: &Path) -> std::process::Child {
    let child = Command::new(env!("CARGO_BIN_EXE_oosim"))
        .current_dir(dir)
        .args(["sweep", "mc.toml", "--out", "out", "--jobs", "1", "-q"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let csv = dir.join("out/runs.csv");
    let start = Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 2 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no rows appeared"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child
}

#[cfg(unix)]
#[test]
fn regression_a_second_sweep_or_merge_into_a_directory_in_use_is_refused_with_exit_2() {
    // Before: the loser of two sweeps into one --out exited 1 with "runs.csv: No such file
    // or directory", after both had written into it.
    let dir = temp_dir(&sweep_text(300));
    let mut first = spawn_sweep(&dir);
    let held = format!("process {} holds the lock", first.id());
    for args in [
        &["sweep", "mc.toml", "--out", "out"][..],
        &["sweep", "mc.toml", "--out", "out", "--resume"],
        &["merge", "out", "--out", "merged"],
        &["run", "base.toml", "--out", "out"],
    ] {
        let o = oosim(&dir, args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("is in use by another oosim process") && err.contains(&held),
            "{args:?}: {err}"
        );
    }
    assert!(!dir.join("merged/runs.csv").exists());
    assert!(
        !dir.join("out/summary.json").exists(),
        "the run wrote nothing"
    );
    Command::new("kill")
        .args(["-INT", &first.id().to_string()])
        .status()
        .unwrap();
    assert_eq!(first.wait().unwrap().code(), Some(130));
    // The interrupted sweep resumes to the bytes of an undisturbed one.
    ok(&oosim(
        &dir,
        &["sweep", "mc.toml", "--out", "out", "--resume", "-q"],
    ));
    ok(&oosim(&dir, &["sweep", "mc.toml", "--out", "fresh", "-q"]));
    assert_eq!(
        read(dir.join("out/runs.csv")),
        read(dir.join("fresh/runs.csv"))
    );
}

#[test]
fn regression_sweep_and_merge_output_names_taken_by_the_wrong_kind_are_refused_up_front() {
    let dir = temp_dir(&sweep_text(4));
    ok(&oosim(&dir, &["sweep", "mc.toml", "--out", "src", "-q"]));
    for (name, is_dir) in [
        ("runs.csv", true),
        ("sweep.json", true),
        ("report.html", true),
        (".runs.csv.tmp", true),
        ("plots", false),
    ] {
        for cmd in ["sweep", "merge"] {
            let out = dir.join(format!("{cmd}-{name}"));
            std::fs::create_dir_all(&out).unwrap();
            if is_dir {
                std::fs::create_dir_all(out.join(name)).unwrap();
            } else {
                std::fs::write(out.join(name), "").unwrap();
            }
            let o = match cmd {
                "sweep" => oosim(&dir, &["sweep", "mc.toml", "--out", out.to_str().unwrap()]),
                _ => oosim(&dir, &["merge", "src", "--out", out.to_str().unwrap()]),
            };
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{cmd} {name}: {err}");
            assert!(
                err.contains(&format!("cannot hold its outputs: `{name}` is a")),
                "{err}"
            );
            let left: Vec<_> = std::fs::read_dir(&out).unwrap().collect();
            assert_eq!(left.len(), 1, "{cmd} {name}: {left:?}");
        }
    }
}

#[test]
fn regression_merge_needs_force_over_a_sweep_and_never_writes_over_an_input() {
    let dir = temp_dir(&sweep_text(4));
    ok(&oosim(&dir, &["sweep", "mc.toml", "--out", "all", "-q"]));
    for k in 1..=2 {
        let (shard, out) = (format!("{k}/2"), format!("s{k}"));
        ok(&oosim(
            &dir,
            &["sweep", "mc.toml", "--shard", &shard, "--out", &out, "-q"],
        ));
    }
    let before = read(dir.join("s1/runs.csv"));
    let o = oosim(&dir, &["merge", "s1", "s2", "--out", "all"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("already holds a sweep"));
    assert!(dir.join("all/timing.json").exists(), "refused: untouched");
    ok(&oosim(
        &dir,
        &["merge", "s1", "s2", "--out", "all", "--force", "-q"],
    ));
    assert!(
        !dir.join("all/timing.json").exists(),
        "the old sweep's timing is gone"
    );
    assert!(dir.join("all/report.html").exists(), "a fresh report");
    for out in ["s1", "./s2/../s1"] {
        let o = oosim(&dir, &["merge", "s1", "s2", "--out", out, "--force"]);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("never writes over an input"));
    }
    assert_eq!(read(dir.join("s1/runs.csv")), before);
}

#[test]
fn run_timeout_must_be_a_positive_number_of_seconds() {
    let dir = temp_dir(&sweep_text(2));
    for bad in ["0", "-1", "nan", "inf", "soon"] {
        let arg = format!("--run-timeout={bad}");
        let o = oosim(&dir, &["sweep", "mc.toml", &arg]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("is not a number of seconds > 0"));
    }
    ok(&oosim(
        &dir,
        &[
            "sweep",
            "mc.toml",
            "--run-timeout",
            "60",
            "--out",
            "t",
            "-q",
        ],
    ));
    ok(&oosim(&dir, &["sweep", "mc.toml", "--out", "u", "-q"]));
    assert_eq!(read(dir.join("t/runs.csv")), read(dir.join("u/runs.csv")));
}
