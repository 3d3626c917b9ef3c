//! The planar section of the paper report against the runs' own files: every planar scenario
//! has its section, figures and animation; the configuration picture marks exactly the
//! thrusters the summary lists as disabled; the rasters' bars are the events' on/off pairs;
//! the animation's keyframes are the trajectory's rows at the decimated times; two builds are
//! byte-identical.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use oosim_report::doc::Document;
use oosim_report::planar::{self, PlanarInput, PlanarRun};
use oosim_scenario::planar::{run_planar_to_dir, PlanarScenario};
use oosim_scenario::run::Provenance;

fn planar_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/planar")
}

fn scenarios() -> Vec<PlanarScenario> {
    planar::load_dir(&planar_dir()).unwrap()
}

/// The report's runs of every planar scenario, made once.
fn runs() -> &'static [PlanarRun] {
    static RUNS: OnceLock<Vec<PlanarRun>> = OnceLock::new();
    RUNS.get_or_init(|| {
        planar::run_all(&scenarios(), &|_| {})
            .into_iter()
            .map(Result::unwrap)
            .collect()
    })
}

/// The files of an independent run of `s`: `(trajectory.csv, events.csv)` as text.
fn files_of(s: &PlanarScenario) -> (String, String) {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!(
        "oosim-planar-section-{}-{k}-{}",
        std::process::id(),
        s.name
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let prov = Provenance::default();
    run_planar_to_dir(s, &dir, &prov).unwrap();
    let read = |n: &str| std::fs::read_to_string(dir.join(n)).unwrap();
    let out = (read("trajectory.csv"), read("events.csv"));
    std::fs::remove_dir_all(&dir).unwrap();
    out
}

/// The value of attribute `name` in the element text `el`.
fn attr<'a>(el: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let at = el.find(&key)? + key.len();
    el[at..].split('"').next()
}

/// Every element (its opening tag's attributes, after a space) of `svg` whose tag is `tag`.
fn elements(svg: &str, tag: &str) -> Vec<String> {
    svg.split(&format!("<{tag} "))
        .skip(1)
        .map(|s| format!(" {}", s.split('>').next().unwrap()))
        .collect()
}

fn section_of(runs: &[PlanarRun]) -> Document {
    let input = PlanarInput::from_loaded(&planar_dir(), scenarios()).unwrap();
    let mut d = Document::new("planar");
    planar::section(&mut d, &input, runs);
    d
}

#[test]
fn the_section_shows_every_planar_scenario_in_markdown_and_html() {
    let d = section_of(runs());
    let (md, files) = d.to_markdown();
    let html = d.to_html();
    assert!(md.contains("## Planar manipulation"), "{md}");
    let names: Vec<String> = std::fs::read_dir(planar_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(names.len() >= 6, "{names:?}");
    for name in &names {
        assert!(md.contains(&format!("### Planar: `{name}`")), "{name}");
        let anim = format!("figures/{name}_animation.svg");
        assert!(
            md.contains(&format!("]({anim})")),
            "{name}: no link to {anim}"
        );
        assert!(files.iter().any(|(f, _)| f == &anim), "{anim} not written");
        for fig in ["config_a", "motion_a", "motion_d", "firing_a"] {
            let f = format!("figures/planar_{name}_{fig}.svg");
            assert!(files.iter().any(|(p, _)| p == &f), "{f} not written");
        }
        assert!(
            html.contains(&format!("Planar: <code>{name}</code>")),
            "{name}"
        );
    }
    // The animations are inline in the page, and nothing runs a script.
    assert_eq!(html.matches("class=\"body-motion\"").count(), names.len());
    assert!(html.contains("<animateTransform") && !html.contains("<script"));
}

#[test]
fn a_missing_planar_directory_says_not_run_and_why() {
    let input = PlanarInput::beside(Path::new("/nonexistent/paper"));
    assert_eq!(input.dir, Path::new("/nonexistent/planar"));
    let mut d = Document::new("planar");
    planar::section(&mut d, &input, &[]);
    let (md, _) = d.to_markdown();
    assert!(
        md.contains("Not run: there is no directory `/nonexistent/planar`"),
        "{md}"
    );
}

#[test]
fn the_configuration_marks_exactly_the_disabled_thrusters() {
    for run in runs() {
        let svg = planar::configuration(run);
        let groups = elements(&svg, "g");
        let marked = |class: &str| -> BTreeSet<String> {
            groups
                .iter()
                .filter(|g| attr(g, "class") == Some(class))
                .map(|g| attr(g, "data-actuator").unwrap().to_owned())
                .collect()
        };
        let listed: BTreeSet<String> = run
            .summary
            .disabled_thrusters
            .iter()
            .map(|d| d.actuator.clone())
            .collect();
        assert_eq!(marked("thruster disabled"), listed, "{}", run.summary.name);
        // The enabled ones are the trajectory's thruster columns, read independently.
        let (trajectory, _) = files_of(&run.scenario);
        let columns: BTreeSet<String> = trajectory
            .lines()
            .next()
            .unwrap()
            .split(',')
            .filter(|c| c.contains(".thruster"))
            .map(String::from)
            .collect();
        assert_eq!(marked("thruster enabled"), columns, "{}", run.summary.name);
        // Each disabled thruster carries a cross (two red lines besides its arrow's).
        for a in &listed {
            let at = svg
                .find(&format!(
                    "class=\"thruster disabled\" data-actuator=\"{a}\""
                ))
                .unwrap();
            let group = &svg[at..at + svg[at..].find("</g></g>").unwrap()];
            assert_eq!(group.matches("<line").count(), 3, "{a}: {group}");
            assert!(group.contains("stroke=\"#d62728\""));
        }
    }
    // The shipped cases do disable thrusters.
    assert!(runs()
        .iter()
        .all(|r| !r.summary.disabled_thrusters.is_empty()));
}

/// `(actuator, on, off)` pairs from `events.csv` text: each `thruster_on` with the next
/// `thruster_off` of the same actuator, one still open closing at `t_end`.
fn pairs(events: &str, t_end: f64) -> BTreeSet<(String, u64, u64)> {
    let mut open: std::collections::BTreeMap<String, f64> = Default::default();
    let mut out = BTreeSet::new();
    for l in events.lines().skip(1) {
        let c: Vec<&str> = l.split(',').collect();
        let t: f64 = c[0].parse().unwrap();
        match c[1] {
            "thruster_on" => {
                open.insert(c[2].to_owned(), t);
            }
            "thruster_off" => {
                let on = open.remove(c[2]).unwrap();
                out.insert((c[2].to_owned(), on.to_bits(), t.to_bits()));
            }
            _ => {}
        }
    }
    for (a, on) in open {
        out.insert((a, on.to_bits(), t_end.to_bits()));
    }
    out
}

#[test]
fn raster_bars_are_the_events_on_off_pairs() {
    let mut fired = 0;
    for run in runs() {
        let (_, events) = files_of(&run.scenario);
        let t_end = run.summary.t_end;
        let mut bars = BTreeSet::new();
        for j in 0..run.summary.robots {
            let svg = planar::raster(run, j);
            for r in elements(&svg, "rect")
                .iter()
                .filter(|r| attr(r, "class") == Some("on"))
            {
                let a = attr(r, "data-actuator").unwrap().to_owned();
                assert!(a.starts_with(&format!("robot{}.", j + 1)), "{a}");
                let on: f64 = attr(r, "data-on").unwrap().parse().unwrap();
                let off: f64 = attr(r, "data-off").unwrap().parse().unwrap();
                // The bar spans the interval on the time axis: 540 px for the run, from 84 px.
                let x: f64 = attr(r, "x").unwrap().parse().unwrap();
                let w: f64 = attr(r, "width").unwrap().parse().unwrap();
                let px = |t: f64| 84.0 + 540.0 * t / t_end;
                assert!((x - px(on)).abs() < 1e-3, "{a}: x {x} for {on} s");
                let width = (px(off) - px(on)).max(1.0);
                assert!((w - width).abs() < 2e-3, "{a}: width {w} for {on}..{off} s");
                bars.insert((a, on.to_bits(), off.to_bits()));
            }
        }
        let expected = pairs(&events, t_end);
        // A run without firings (the wheeled slew) has no bars, and must show none.
        assert_eq!(
            expected.is_empty(),
            run.summary.firings == 0,
            "{}",
            run.summary.name
        );
        fired += usize::from(!expected.is_empty());
        assert_eq!(bars, expected, "{}", run.summary.name);
    }
    assert!(fired >= 5, "{fired} planar runs with firings");
}

/// `(key times, values)` of the first `animateTransform` of `type` after `from` in `svg`.
fn keyframes(svg: &str, from: usize, kind: &str) -> (Vec<f64>, Vec<String>) {
    let rest = &svg[from..];
    let el = elements(rest, "animateTransform")
        .into_iter()
        .find(|e| attr(e, "type") == Some(kind))
        .unwrap();
    let keys = attr(&el, "keyTimes")
        .unwrap()
        .split(';')
        .map(|k| k.parse().unwrap())
        .collect();
    let values = attr(&el, "values")
        .unwrap()
        .split(';')
        .map(String::from)
        .collect();
    (keys, values)
}

#[test]
fn animation_keyframes_are_the_trajectory_at_the_decimated_times() {
    for run in runs() {
        let svg = planar::animation(run);
        assert!(!svg.contains("<script"));
        let (trajectory, _) = files_of(&run.scenario);
        let mut lines = trajectory.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
        let n = rows.len();
        let frames = n.min(planar::FRAMES);
        for (b, prefix) in [(0, "body"), (1, "robot1")] {
            let class = if b == 0 {
                "class=\"body-motion\"".to_owned()
            } else {
                format!("data-robot=\"{prefix}\">")
            };
            let at = svg.find(&class).unwrap();
            let (keys, moves) = keyframes(&svg, at, "translate");
            let (rkeys, turns) = keyframes(&svg, at, "rotate");
            assert_eq!(keys, rkeys);
            assert_eq!(keys.len(), frames, "{}", run.summary.name);
            let (t0, t1) = (rows[0][0], rows[n - 1][0]);
            for (k, key) in keys.iter().enumerate() {
                // The k-th of `frames` rows spread evenly over the rows, both ends included.
                let i = ((k * (n - 1)) as f64 / (frames - 1) as f64).round() as usize;
                let row = &rows[i];
                assert!((t0 + key * (t1 - t0) - row[0]).abs() < 1e-6 * (t1 - t0));
                let xy: Vec<f64> = moves[k].split(' ').map(|v| v.parse().unwrap()).collect();
                let theta: f64 = turns[k].parse().unwrap();
                let want = [
                    row[col(&format!("{prefix}_x"))],
                    row[col(&format!("{prefix}_y"))],
                    row[col(&format!("{prefix}_theta"))].to_degrees(),
                ];
                for (got, want) in [xy[0], xy[1], theta].iter().zip(want) {
                    assert!(
                        (got - want).abs() <= 5.1e-5,
                        "{} {prefix} frame {k}: {got} against {want}",
                        run.summary.name
                    );
                }
            }
        }
    }
}

#[test]
fn two_builds_of_the_section_are_byte_identical() {
    let again: Vec<PlanarRun> = planar::run_all(&scenarios(), &|_| {})
        .into_iter()
        .map(Result::unwrap)
        .collect();
    let (a, b) = (section_of(runs()), section_of(&again));
    assert_eq!(a.to_markdown(), b.to_markdown());
    assert_eq!(a.to_html(), b.to_html());
}
