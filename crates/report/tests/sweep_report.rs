//! The sweep report from hand-made sweep.json and runs.csv whose answers are known: the
//! Monte Carlo intervals (Wilson from its closed form), the ranking of the drawn parameters,
//! the same bytes on every write, and the heatmaps and log axes of a two-parameter grid.

use std::path::{Path, PathBuf};

use oosim_report::sweep::{write_report, SweepMeta};

const METRIC_COLUMNS: &str = "max_abs_body_error,rms_body_error,thruster_impulse,firings,thruster_work,manipulator_energy,distance_min_1,distance_min_2,distance_max_1,distance_max_2,reach,within_reach";

fn fresh_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("oosim-sweep-report-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn meta(mode: &str, seed: Option<u64>, runs: u64, params: &[&str]) -> SweepMeta {
    SweepMeta {
        format: "oosim-sweep-1".into(),
        name: "synthetic".into(),
        sweep_file: "synthetic.toml".into(),
        fingerprint: "0".into(),
        mode: mode.into(),
        seed,
        runs_total: runs,
        bases: vec!["b".into()],
        params: params.iter().map(|s| s.to_string()).collect(),
        shard: None,
        complete: true,
        oosim_version: String::new(),
        sweep_sha256: String::new(),
        base_files: Vec::new(),
    }
}

/// The report's number format: four significant digits.
fn sig4(x: f64) -> String {
    let d = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.d$}")
}

/// 200 draws: `a` uniform on [0, 1) drives the body error (a^3, monotone), `noise` drives
/// nothing, `law` is a two-valued choice that sets the impulse; runs 0, 10, 20, ... (20 of
/// them) leave the reach.
fn monte_carlo(dir: &Path) {
    let n = 200u64;
    meta("monte_carlo", Some(5), n, &["a", "noise", "law"])
        .write(dir)
        .unwrap();
    let mut csv = format!("run,sample,base,a,noise,law,status,error,{METRIC_COLUMNS}\n");
    let mut state = 12345u64;
    let mut uniform = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for k in 0..n {
        let (a, noise) = (uniform(), uniform());
        let law = if k % 3 == 0 { "paper" } else { "consistent" };
        let impulse = if law == "paper" { 60.0 } else { 40.0 } + noise;
        let out = k % 10 == 0;
        let dmax = if out { 0.62 } else { 0.55 };
        csv.push_str(&format!(
            "{k},{k},b,{a},{noise},{law},ok,,{},{},{impulse},{},{},{},0.1,0.2,{dmax},0.5,0.6,{}\n",
            a * a * a,
            0.5 * a * a * a,
            10 + k % 7,
            3.0 * impulse,
            5.0 + noise,
            !out
        ));
    }
    std::fs::write(dir.join("runs.csv"), csv).unwrap();
}

#[test]
fn monte_carlo_report_states_intervals_and_drivers() {
    let dir = fresh_dir("mc");
    monte_carlo(&dir);
    write_report(&dir).unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    // Wilson score interval of 20 of 200 from its closed form.
    let (k, n, z) = (20.0f64, 200.0f64, 1.959963984540054f64);
    let p = k / n;
    let c = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let h = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    let line = format!(
        "20 of 200 runs left (0, reach) at some time (`within_reach = false`): fraction 0.1000, Wilson score 95 % interval [{}, {}]",
        sig4(c - h),
        sig4(c + h)
    );
    assert!(md.contains(&line), "{line}\n{md}");
    // The bootstrap interval of each mean holds the mean.
    let row = md
        .lines()
        .find(|l| l.starts_with("| thruster_impulse | N s |") && l.contains('['))
        .unwrap_or_else(|| panic!("{md}"));
    let cells: Vec<&str> = row.split(" | ").collect();
    let mean: f64 = cells[2].parse().unwrap();
    let (lo, hi) = cells[3]
        .trim_matches(|c| c == '[' || c == ']')
        .split_once(", ")
        .unwrap();
    let (lo, hi): (f64, f64) = (lo.parse().unwrap(), hi.parse().unwrap());
    assert!(lo < mean && mean < hi && hi - lo < 5.0, "{row}");
    // The drivers: the body error is monotone in `a` (rho = 1), the impulse follows `law`.
    let drivers = |name: &str| -> String {
        md.lines()
            .skip_while(|l| !l.starts_with("## What drives each output"))
            .find(|l| l.starts_with(&format!("| {name} |")))
            .unwrap()
            .to_owned()
    };
    let e = drivers("max_abs_body_error");
    assert!(e.contains("| +1.000 * |"), "{e}");
    assert!(e.ends_with("| `a` |"), "{e}");
    let i = drivers("thruster_impulse");
    assert!(i.ends_with("| `law` |"), "{i}");
    assert!(md.contains("`law` (`consistent` = 0, `paper` = 1)"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_report_is_the_same_bytes_every_time() {
    let dir = fresh_dir("bytes");
    monte_carlo(&dir);
    write_report(&dir).unwrap();
    let md = std::fs::read(dir.join("report.md")).unwrap();
    let html = std::fs::read(dir.join("report.html")).unwrap();
    write_report(&dir).unwrap();
    assert_eq!(md, std::fs::read(dir.join("report.md")).unwrap());
    assert_eq!(html, std::fs::read(dir.join("report.html")).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A 4 x 3 grid over `gain` (1e-3 .. 1, four decades) and `trigger`: heatmaps with one cell
/// per grid point, and log axes for `gain` in the scatter plots.
#[test]
fn a_two_parameter_grid_gets_heatmaps_and_log_axes() {
    let dir = fresh_dir("grid");
    meta("grid", None, 12, &["gain", "trigger"])
        .write(&dir)
        .unwrap();
    let mut csv = format!("run,sample,base,gain,trigger,status,error,{METRIC_COLUMNS}\n");
    let gains = [0.001, 0.01, 0.1, 1.0];
    let triggers = [10.0, 20.0, 40.0];
    for (k, (g, t)) in gains
        .iter()
        .flat_map(|g| triggers.iter().map(move |t| (g, t)))
        .enumerate()
    {
        let status = if k == 5 { "invalid" } else { "ok" };
        let e = if k == 5 {
            String::new()
        } else {
            format!("{}", g * t)
        };
        csv.push_str(&format!(
            "{k},{k},b,{g},{t},{status},,{e},{e},1,1,1,1,0.1,0.1,0.5,0.5,0.6,true\n"
        ));
    }
    std::fs::write(dir.join("runs.csv"), csv).unwrap();
    write_report(&dir).unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("### Heatmaps over `gain` and `trigger`"),
        "{md}"
    );
    let svg = std::fs::read_to_string(dir.join("plots/heatmap_b_0.svg")).unwrap();
    assert_eq!(svg.matches("<rect class=\"cell\"").count(), 12);
    assert!(
        svg.contains("gain = 0.1, trigger = 40: 4.000</title>"),
        "{svg}"
    );
    // Run 5 (gain 0.01, trigger 40) is invalid: its cell is grey.
    assert!(svg.contains("fill=\"#dddddd\" stroke=\"#ffffff\" stroke-width=\"0.5\"><title>gain = 0.01, trigger = 40: no value"));
    assert!(
        svg.contains("(log colour scale)"),
        "1e-2 .. 40 spans decades"
    );
    let scatter = std::fs::read_to_string(dir.join("plots/scatter_0_0.svg")).unwrap();
    assert!(scatter.contains("gain (log scale)"));
    let scatter_t = std::fs::read_to_string(dir.join("plots/scatter_1_0.svg")).unwrap();
    assert!(
        !scatter_t.contains("trigger (log scale)"),
        "10 .. 40 is linear"
    );
    // A grid is not a sample: no intervals, no ranking.
    assert!(!md.contains("Wilson") && !md.contains("What drives"));
    std::fs::remove_dir_all(&dir).unwrap();
}
