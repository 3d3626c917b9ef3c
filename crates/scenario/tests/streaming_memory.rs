//! Long runs stream to disk: the peak resident memory of a run does not grow with its
//! simulated duration. One test in its own binary, because the high-water mark (`VmHWM` of
//! `/proc/self/status`) is per process.

mod common;

use oosim_scenario::run::{run_to_dir, RunOptions};
use oosim_scenario::Scenario;

/// Peak resident set size of this process so far, in KiB.
#[cfg(target_os = "linux")]
fn vm_hwm_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[cfg(target_os = "linux")]
#[test]
fn peak_memory_does_not_grow_with_the_simulated_duration() {
    // The paper's PD limit cycle switches for ever: events all the way, events only.
    let path = common::workspace_root().join("scenarios/paper/fig03_pd_limit_cycle.toml");
    let src = std::fs::read_to_string(&path).unwrap();
    assert!(src.contains("duration = 120.0") && src.contains("step = 0.1"));
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("streaming_memory");
    let mut rows = Vec::new();
    let mut peaks = Vec::new();
    for duration in ["1e4", "1e5", "1e6"] {
        let text = src
            .replace("duration = 120.0", &format!("duration = {duration}"))
            .replace("step = 0.1", "step = 0.0");
        let scenario = Scenario::from_toml_str(&text, "long.toml")
            .unwrap()
            .scenario;
        let (result, files) = run_to_dir(&scenario, &dir, RunOptions::default()).unwrap();
        assert!(result.failure.is_none());
        peaks.push(vm_hwm_kib());
        // Counted in a stream: reading the file whole would itself raise the peak.
        let file = std::fs::File::open(&files.events).unwrap();
        let events = std::io::BufRead::lines(std::io::BufReader::new(file)).count();
        rows.push(events);
        eprintln!(
            "duration {duration} s: {events} event rows, {} events, peak RSS {} KiB",
            result.summary.events,
            peaks.last().unwrap()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    // 100 times the work ...
    assert!(rows[2] > 50 * rows[0], "{rows:?}");
    // ... in the same memory: less than 1 MiB more than the 1e4 s run, where keeping 16 bytes
    // per event would add about 4 MiB.
    assert!(
        peaks[2] < peaks[0] + 1024,
        "peak RSS {peaks:?} KiB grows with duration"
    );
}
