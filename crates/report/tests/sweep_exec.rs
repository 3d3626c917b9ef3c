//! Running sweeps: byte-identical runs.csv on 1 and 2 threads, shards that partition the runs
//! and merge back to the unsharded bytes, resume after an interruption, failed runs as rows.

mod sweep_support;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use oosim_report::sweep::{
    execute, merge, ExecError, ExecOptions, MergeError, RunsTable, Shard, Sweep,
};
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
        resume: false,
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
