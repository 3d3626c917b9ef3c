//! Running sweeps: byte-identical runs.csv on 1 and 2 threads, shards that partition the runs
//! and merge back to the unsharded bytes, resume after an interruption, failed runs as rows.

mod sweep_support;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use oosim_report::sweep::{
    execute, merge, merge_with, ExecError, ExecOptions, MergeError, RunsTable, Shard, Sweep,
};
use oosim_scenario::run::Storage;
use sweep_support::{dir_with, mc, read};

const RUNS: u64 = 12;

fn setup() -> (PathBuf, Sweep) {
    let sweep_text = mc(RUNS).replace(
        "choice = [\"paper\", \"consistent\"]",
        "choice = [\"paper\", \"consistent\"]\n\n[[param]]\nkey = \"thrusters.trigger\"\nchoice = [40.0, 40.0, -5.0]",
    );
    let dir = dir_with(&[("mc.toml", &sweep_text)]);
    let s = Sweep::from_path(&dir.join("mc.toml")).unwrap();
    (dir, s)
}

fn run(
    s: &Sweep,
    out: &Path,
    jobs: usize,
    shard: Option<Shard>,
) -> oosim_report::sweep::ExecOutcome {
    let opts = ExecOptions {
        jobs: Some(jobs),
        shard,
        ..ExecOptions::default()
    };
    execute(s, out, &opts, &AtomicBool::new(false), &|_| {}).unwrap()
}

#[test]
fn one_and_two_threads_write_the_same_bytes() {
    let (dir, s) = setup();
    let o1 = run(&s, &dir.join("t1"), 1, None);
    let o2 = run(&s, &dir.join("t2"), 2, None);
    assert_eq!((o1.jobs, o2.jobs), (1, 2));
    assert_eq!((o1.ran, o2.ran), (RUNS, RUNS));
    let a = read(&dir.join("t1/runs.csv"));
    assert_eq!(a, read(&dir.join("t2/runs.csv")));
    assert_eq!(
        read(&dir.join("t1/sweep.json")),
        read(&dir.join("t2/sweep.json"))
    );
    assert_eq!(a.lines().count() as u64, RUNS + 1);
    // Sorted by run index, noise and parameters actually vary.
    let t = RunsTable::read(&dir.join("t1/runs.csv")).unwrap();
    assert_eq!(t.run_indices().unwrap(), (0..RUNS).collect::<Vec<_>>());
    let c = t.column("max_abs_body_error").unwrap();
    let ok: Vec<&str> = t
        .rows
        .iter()
        .map(|r| r[c].as_str())
        .filter(|v| !v.is_empty())
        .collect();
    assert!(ok.len() >= 2);
    assert!(ok.windows(2).any(|w| w[0] != w[1]));
    // The timing is kept apart.
    let timing: serde_json::Value =
        serde_json::from_str(&read(&dir.join("t1/timing.json"))).unwrap();
    assert_eq!(timing["jobs"], 1);
    assert!(timing["wall_seconds"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_rejected_value_is_a_row_with_its_message() {
    let (dir, s) = setup();
    let o = run(&s, &dir.join("out"), 2, None);
    let t = RunsTable::read(&dir.join("out/runs.csv")).unwrap();
    let (st, er, trig) = (
        t.column("status").unwrap(),
        t.column("error").unwrap(),
        t.column("thrusters.trigger").unwrap(),
    );
    let invalid: Vec<&Vec<String>> = t.rows.iter().filter(|r| r[st] == "invalid").collect();
    assert!(!invalid.is_empty(), "the -5 N trigger is drawn in 12 runs");
    assert_eq!(o.invalid, invalid.len() as u64);
    for r in &invalid {
        assert_eq!(r[trig], "-5");
        assert!(
            r[er].contains("`thrusters.trigger`") && r[er].contains("> 0"),
            "{}",
            r[er]
        );
        assert_eq!(r[t.column("max_abs_body_error").unwrap()], "");
    }
    assert!(t.rows.iter().any(|r| r[st] == "ok" && r[er].is_empty()));
}

#[test]
fn shards_partition_the_runs_and_merge_to_the_unsharded_bytes() {
    let (dir, s) = setup();
    run(&s, &dir.join("all"), 2, None);
    let mut seen = Vec::new();
    let shards: Vec<PathBuf> = (1..=3).map(|k| dir.join(format!("shard_{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        let o = run(
            &s,
            d,
            1,
            Some(Shard {
                index: k as u64 + 1,
                count: 3,
            }),
        );
        assert_eq!(o.planned, RUNS / 3);
        let idx = RunsTable::read(&d.join("runs.csv"))
            .unwrap()
            .run_indices()
            .unwrap();
        assert!(idx.iter().all(|i| i % 3 == k as u64));
        seen.extend(idx);
    }
    seen.sort_unstable();
    assert_eq!(seen, (0..RUNS).collect::<Vec<_>>());
    // Order of the directories does not matter.
    let merged = dir.join("merged");
    merge(
        &[shards[2].clone(), shards[0].clone(), shards[1].clone()],
        &merged,
    )
    .unwrap();
    assert_eq!(
        read(&merged.join("runs.csv")),
        read(&dir.join("all/runs.csv"))
    );
    assert_eq!(
        read(&merged.join("sweep.json")),
        read(&dir.join("all/sweep.json"))
    );

    // A missing shard is named by its runs.
    match merge(&shards[..2], &dir.join("m2")) {
        Err(MergeError::Missing { missing, .. }) => assert_eq!(missing, vec![2, 5, 8, 11]),
        other => panic!("{other:?}"),
    }
    // Duplicates are named.
    match merge(
        &[
            shards[0].clone(),
            shards[0].clone(),
            shards[1].clone(),
            shards[2].clone(),
        ],
        &dir.join("m3"),
    ) {
        Err(MergeError::Duplicate(d)) => {
            assert_eq!(d.iter().map(|x| x.0).collect::<Vec<_>>(), vec![0, 3, 6, 9])
        }
        other => panic!("{other:?}"),
    }
    // Another sweep is refused.
    let other_dir = dir_with(&[("mc.toml", &mc(RUNS).replace("seed = 7", "seed = 9"))]);
    let other = Sweep::from_path(&other_dir.join("mc.toml")).unwrap();
    run(
        &other,
        &other_dir.join("s1"),
        1,
        Some(Shard { index: 1, count: 3 }),
    );
    match merge(&[shards[1].clone(), other_dir.join("s1")], &dir.join("m4")) {
        Err(e @ MergeError::Different { .. }) => {
            assert!(e.to_string().contains("different sweeps"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_interrupted_sweep_keeps_its_rows_and_resume_finishes_it() {
    let (dir, s) = setup();
    run(&s, &dir.join("full"), 2, None);
    let out = dir.join("out");
    // Stop after 4 runs, as Ctrl-C does.
    let stop = AtomicBool::new(false);
    let n = AtomicU64::new(0);
    let opts = ExecOptions {
        jobs: Some(1),
        ..ExecOptions::default()
    };
    let o = execute(&s, &out, &opts, &stop, &|_| {
        if n.fetch_add(1, Ordering::SeqCst) + 1 == 4 {
            stop.store(true, Ordering::SeqCst);
        }
    })
    .unwrap();
    assert!(o.interrupted);
    assert_eq!(o.ran, 4);
    assert_eq!(
        read(&out.join("runs.csv")).lines().count(),
        5,
        "header and the 4 finished rows"
    );
    assert!(read(&out.join("sweep.json")).contains("\"complete\": false"));
    // A row cut short by a hard kill is dropped on resume.
    let mut text = read(&out.join("runs.csv"));
    text.push_str("4,4,short_robust,0.01");
    std::fs::write(out.join("runs.csv"), text).unwrap();

    // Without --resume the directory is refused.
    let e = execute(
        &s,
        &out,
        &ExecOptions::default(),
        &AtomicBool::new(false),
        &|_| {},
    )
    .unwrap_err();
    assert!(matches!(e, ExecError::Exists { .. }), "{e}");

    let resumed = AtomicU64::new(0);
    let opts = ExecOptions {
        jobs: Some(2),
        resume: true,
        ..ExecOptions::default()
    };
    let o = execute(&s, &out, &opts, &AtomicBool::new(false), &|d| {
        assert!(d.run >= 4, "done runs are skipped, got {}", d.run);
        resumed.fetch_add(1, Ordering::SeqCst);
    })
    .unwrap();
    assert_eq!((o.skipped, o.ran, o.interrupted), (4, RUNS - 4, false));
    assert_eq!(resumed.load(Ordering::SeqCst), RUNS - 4);
    assert_eq!(
        read(&out.join("runs.csv")),
        read(&dir.join("full/runs.csv"))
    );
    assert_eq!(
        read(&out.join("sweep.json")),
        read(&dir.join("full/sweep.json"))
    );

    // Resuming a directory of another sweep is refused.
    let other_dir = dir_with(&[("mc.toml", &mc(RUNS).replace("seed = 7", "seed = 9"))]);
    let other = Sweep::from_path(&other_dir.join("mc.toml")).unwrap();
    let e = execute(&other, &out, &opts, &AtomicBool::new(false), &|_| {}).unwrap_err();
    assert!(
        matches!(e, ExecError::Mismatch { .. }) && e.to_string().contains("fingerprint"),
        "{e}"
    );
}

#[test]
fn the_report_lists_quantiles_worst_runs_and_rerun_commands() {
    let (dir, s) = setup();
    let out = dir.join("out");
    run(&s, &out, 2, None);
    let html = oosim_report::sweep::write_report(&out).unwrap();
    let md = read(&out.join("report.md"));
    assert!(md.contains("| max_abs_body_error | m |"), "{md}");
    assert!(md.contains("--only "), "re-run commands");
    assert!(md.contains("Failed or invalid"), "the -5 N runs are listed");
    let h = read(&html);
    assert!(h.contains("<svg") && !h.contains("<?xml"), "inline SVG");
    assert!(!h.contains("src=\"http"), "self-contained");
    // Same inputs, same report.
    let before = read(&out.join("report.md"));
    oosim_report::sweep::write_report(&out).unwrap();
    assert_eq!(before, read(&out.join("report.md")));
}

/// Resumes `out` after replacing its runs.csv by `text`; the error message.
fn resume_error(s: &Sweep, out: &Path, shard: Option<Shard>, text: &str) -> String {
    std::fs::write(out.join("runs.csv"), text).unwrap();
    let opts = ExecOptions {
        jobs: Some(1),
        shard,
        resume: true,
        ..ExecOptions::default()
    };
    match execute(s, out, &opts, &AtomicBool::new(false), &|_| {}) {
        Err(e @ ExecError::Mismatch { .. }) => e.to_string(),
        other => panic!("resumed a runs.csv the plan does not give: {other:?}"),
    }
}

#[test]
fn regression_resume_refuses_rows_the_plan_does_not_give() {
    // Before: a duplicated row or one beyond the plan was kept, and the "complete" sweep had
    // more rows than runs.
    let (dir, s) = setup();
    let out = dir.join("out");
    run(&s, &out, 2, None);
    let full = read(&out.join("runs.csv"));
    let lines: Vec<&str> = full.lines().collect();
    let join = |ls: &[&str]| ls.iter().map(|l| format!("{l}\n")).collect::<String>();
    // Run 3 twice (line 5 is run 3; the copy becomes line 6).
    let mut dup = lines[..5].to_vec();
    dup.push(lines[4]);
    let e = resume_error(&s, &out, None, &join(&dup));
    assert!(
        e.contains("line 6: run 3 appears twice (lines 5 and 6)"),
        "{e}"
    );
    assert!(e.contains("nothing was run"), "{e}");
    // A run index beyond the plan.
    let beyond = lines[2].replacen("1,", &format!("{RUNS},"), 1);
    let e = resume_error(&s, &out, None, &join(&[lines[0], &beyond]));
    assert!(
        e.contains(&format!(
            "line 2: run {RUNS} is beyond the plan's {RUNS} runs (0 to {})",
            RUNS - 1
        )),
        "{e}"
    );
    // A parameter value that is not the plan's for that index.
    let header: Vec<&str> = lines[0].split(',').collect();
    let c = header.iter().position(|h| *h == "body_mass_error").unwrap();
    let mut f: Vec<String> = lines[1].split(',').map(String::from).collect();
    let old = f[c].clone();
    f[c] = "0.5".into();
    let e = resume_error(&s, &out, None, &join(&[lines[0], &f.join(",")]));
    assert!(
        e.contains(&format!(
            "line 2: run 0 has `body_mass_error` = `0.5`, the plan gives `{old}`"
        )),
        "{e}"
    );
    // A row of another shard.
    let half = Shard { index: 1, count: 2 };
    let shard_dir = dir.join("half");
    run(&s, &shard_dir, 1, Some(half));
    let e = resume_error(&s, &shard_dir, Some(half), &join(&[lines[0], lines[2]]));
    assert!(e.contains("line 2: run 1 is not in shard 1/2"), "{e}");
    // A row as the plan writes it resumes (and the file is left as it was meant).
    std::fs::write(out.join("runs.csv"), join(&lines[..4])).unwrap();
    let opts = ExecOptions {
        jobs: Some(1),
        resume: true,
        ..ExecOptions::default()
    };
    execute(&s, &out, &opts, &AtomicBool::new(false), &|_| {}).unwrap();
    assert_eq!(read(&out.join("runs.csv")), full);
}

#[test]
fn regression_a_full_disk_during_a_sweep_leaves_resumable_rows_and_no_temporaries() {
    let (dir, s) = setup();
    run(&s, &dir.join("full"), 1, None);
    let full = read(&dir.join("full/runs.csv"));
    let full_rows = RunsTable::read(&dir.join("full/runs.csv")).unwrap().rows;
    let total = (full.len() + read(&dir.join("full/sweep.json")).len()) as u64;
    let mut failures = 0;
    for i in 0..=12 {
        let budget = i * total / 6;
        let out = dir.join(format!("b{i}"));
        let opts = ExecOptions {
            jobs: Some(2),
            storage: Storage::full_after(budget),
            ..ExecOptions::default()
        };
        let r = execute(&s, &out, &opts, &AtomicBool::new(false), &|_| {});
        let names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(
            names
                .iter()
                .all(|n| !n.ends_with(".tmp") && !n.starts_with(".oosim")),
            "budget {budget}: {names:?}"
        );
        let Err(e) = r else { continue };
        failures += 1;
        assert!(e.to_string().contains("No space left on device"), "{e}");
        // Never marked complete; every complete row is the full sweep's row.
        if out.join("sweep.json").exists() {
            assert!(read(&out.join("sweep.json")).contains("\"complete\": false"));
        }
        let Ok(table) = RunsTable::read(&out.join("runs.csv")) else {
            continue;
        };
        for r in &table.rows {
            assert!(full_rows.contains(r), "budget {budget}: {r:?}");
        }
        // And on a disk with room, resume finishes with the same bytes.
        if out.join("sweep.json").exists() {
            let opts = ExecOptions {
                jobs: Some(2),
                resume: true,
                ..ExecOptions::default()
            };
            execute(&s, &out, &opts, &AtomicBool::new(false), &|_| {}).unwrap();
            assert_eq!(read(&out.join("runs.csv")), full, "budget {budget}");
        }
    }
    assert!(failures >= 6, "{failures} budgets failed");
}

#[test]
fn regression_a_runaway_run_stops_at_the_run_timeout_and_the_sweep_goes_on() {
    // One run of 20000 s sampled at 50 Hz (a million samples) among 8 s runs: with a limit
    // of 2 s it is a `timeout` row with no metrics, and the other rows are as without it.
    let sweep = "base = \"short_robust.toml\"\n\n[[param]]\nkey = \"duration\"\nvalues = [8.0, 20000.0, 8.5]\n";
    let dir = dir_with(&[("grid.toml", sweep)]);
    let s = Sweep::from_path(&dir.join("grid.toml")).unwrap();
    let opts = ExecOptions {
        jobs: Some(2),
        run_timeout: Some(std::time::Duration::from_secs(2)),
        ..ExecOptions::default()
    };
    let out = dir.join("limited");
    let o = execute(&s, &out, &opts, &AtomicBool::new(false), &|_| {}).unwrap();
    assert_eq!(
        (o.ran, o.timed_out, o.failed, o.interrupted),
        (3, 1, 0, false)
    );
    let t = RunsTable::read(&out.join("runs.csv")).unwrap();
    let st = t.column("status").unwrap();
    let err = t.column("error").unwrap();
    let t_end = t.column("t_end").unwrap();
    assert_eq!(t.rows[1][st], "timeout");
    assert!(
        t.rows[1][err].contains("wall-clock limit of 2 s per run"),
        "{:?}",
        t.rows[1]
    );
    assert_eq!(t.rows[1][t_end], "", "no machine-dependent metrics");
    assert_eq!(
        (t.rows[0][st].as_str(), t.rows[2][st].as_str()),
        ("ok", "ok")
    );
    // The rows that finished are the bytes of the same runs without a limit.
    let short = dir_with(&[("grid.toml", &sweep.replace(", 20000.0", ""))]);
    let s2 = Sweep::from_path(&short.join("grid.toml")).unwrap();
    run(&s2, &short.join("out"), 1, None);
    let t2 = RunsTable::read(&short.join("out/runs.csv")).unwrap();
    assert_eq!(t.rows[0][st..], t2.rows[0][st..]);
    assert_eq!(t.rows[2][st..], t2.rows[1][st..]);
}

#[test]
fn regression_merge_refuses_an_existing_sweep_without_force_and_never_writes_over_an_input() {
    // Before: a merge onto a complete sweep or onto one of its own shards overwrote it, and
    // the old timing.json and plots stayed beside the new data.
    let (dir, s) = setup();
    let shards: Vec<PathBuf> = (1..=2).map(|k| dir.join(format!("s{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        run(
            &s,
            d,
            1,
            Some(Shard {
                index: k as u64 + 1,
                count: 2,
            }),
        );
    }
    let all = dir.join("all");
    run(&s, &all, 2, None);
    std::fs::create_dir_all(all.join("plots")).unwrap();
    std::fs::write(all.join("plots/old.svg"), "<svg/>").unwrap();
    std::fs::write(all.join("report.md"), "old report").unwrap();
    let before = read(&all.join("runs.csv"));
    match merge(&shards, &all) {
        Err(e @ MergeError::Exists { .. }) => {
            assert!(e.to_string().contains("pass --force"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(read(&all.join("report.md")), "old report", "untouched");
    merge_with(&shards, &all, true).unwrap();
    assert_eq!(read(&all.join("runs.csv")), before);
    for stale in ["timing.json", "report.md", "plots/old.svg"] {
        assert!(!all.join(stale).exists(), "{stale} of the old sweep stayed");
    }
    // Onto an input, by any path, even with force: refused, the shard untouched.
    let shard1 = read(&shards[0].join("runs.csv"));
    let same = dir.join("s2/../s1");
    for force in [false, true] {
        match merge_with(&shards, &same, force) {
            Err(e @ MergeError::OntoInput { .. }) => {
                assert!(e.to_string().contains("never writes over an input"), "{e}")
            }
            other => panic!("{other:?}"),
        }
    }
    assert_eq!(read(&shards[0].join("runs.csv")), shard1);
}

/// The `contacts` block of a run with stops reaches runs.csv (`impacts_1`, `time_locked_1`,
/// ...), equal to the run's own summary; a run without stops leaves those columns empty.
#[test]
fn contact_figures_are_columns_of_runs_csv() {
    // The left robot 0.01 m from the body, its thruster on throughout: it hits the body and,
    // with restitution 0, locks at the first impact; the arms' forces are negligible.
    let base = r#"name = "pressing"
duration = 1.0
[plant]
kind = "free_flyers"
body_mass = 400.0
robot_masses = [90.0, 90.0]
reach = 3.0
[thrusters]
force = 50.0
trigger = 40.0
[controller]
kind = "backstepping"
manipulator_efficiency = [1e-12, 1e-12]
[reference]
kind = "hold"
position = 1.0
[initial]
x1 = -0.01
[output]
step = 0.0
"#;
    let sweep = "base = \"pressing.toml\"\n\n[[param]]\nkey = \"manipulators.stops\"\nvalues = [true, false]\n";
    let dir = dir_with(&[("pressing.toml", base), ("grid.toml", sweep)]);
    let s = Sweep::from_path(&dir.join("grid.toml")).unwrap();
    run(&s, &dir.join("out"), 1, None);
    let t = RunsTable::read(&dir.join("out/runs.csv")).unwrap();
    let col = |name: &str| t.column(name).unwrap_or_else(|| panic!("no column {name}"));
    let scenario = s.scenario(&s.spec(0), false).unwrap();
    let summary = oosim_scenario::run::simulate(
        &scenario,
        oosim_scenario::run::RunOptions::default(),
        &mut oosim_scenario::run::MemorySink::default(),
    )
    .unwrap()
    .summary;
    let c = summary
        .contacts
        .expect("a run with stops has a contacts block");
    assert_eq!(c.impacts, [1, 0], "the robot hits the body once and locks");
    assert!(c.time_locked[0] > 0.5, "{:?}", c.time_locked);
    assert_eq!(t.rows[0][col("impacts_1")], "1");
    assert_eq!(t.rows[0][col("impacts_2")], "0");
    assert_eq!(
        t.rows[0][col("time_locked_1")],
        oosim_scenario::run::csv_number(c.time_locked[0])
    );
    assert_eq!(
        t.rows[0][col("largest_impact_impulse")],
        oosim_scenario::run::csv_number(c.largest_impact_impulse)
    );
    for name in ["impacts_1", "time_locked_1", "contact_losses_2"] {
        assert_eq!(t.rows[1][col(name)], "", "{name} without stops");
    }
}
