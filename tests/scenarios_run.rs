//! Every file under `scenarios/` loads and runs to its end; the paper
//! files' summaries are sane.

use std::path::{Path, PathBuf};

use oosim_scenario::run::{simulate, NullSink, RunOptions};
use oosim_scenario::Scenario;

fn scenario_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable scenarios directory") {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            scenario_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "toml") {
            out.push(path);
        }
    }
}

#[test]
fn every_scenario_file_runs_to_its_end() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files = Vec::new();
    scenario_files(&root, &mut files);
    files.sort();
    assert!(files.len() >= 11, "found only {files:?}");
    let mut paper = 0;
    for path in &files {
        let text = std::fs::read_to_string(path).expect("readable");
        let table: toml::Table = text
            .parse()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let bases: Vec<&str> = match (table.get("base"), table.get("bases")) {
            (Some(b), _) => b.as_str().into_iter().collect(),
            (_, Some(b)) => b
                .as_array()
                .map(|a| {
                    a.iter()
                        .filter_map(|v| v.get("scenario").and_then(|s| s.as_str()))
                        .collect()
                })
                .unwrap_or_default(),
            _ => Vec::new(),
        };
        if table.contains_key("base") || table.contains_key("bases") {
            // A sweep file (crates/report): its own tests run it; here each base must be a
            // scenario under scenarios/, which this test runs.
            assert!(
                !bases.is_empty(),
                "{}: sweep without a base",
                path.display()
            );
            for base in bases {
                let base = path.parent().expect("in a directory").join(base);
                let inside = base
                    .canonicalize()
                    .is_ok_and(|b| b.starts_with(root.canonicalize().expect("root")));
                assert!(
                    inside,
                    "{}: base {} is not under scenarios/",
                    path.display(),
                    base.display()
                );
            }
            continue;
        }
        if oosim_scenario::planar::is_planar(&text) {
            // The planar family has its own loader and run (crates/scenario/src/planar).
            let (s, bytes) = oosim_scenario::planar::PlanarScenario::from_path(path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("planar-{}", s.name));
            let provenance = oosim_scenario::run::Provenance::of_file(&bytes, &[]);
            let (m, _) = oosim_scenario::planar::run_planar_to_dir(&s, &dir, &provenance)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(m.status, "ok", "{}: {:?}", path.display(), m.error);
            assert_eq!(m.t_end, s.duration, "{}", path.display());
            continue;
        }
        let loaded =
            Scenario::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut s = loaded.scenario;
        s.output.step = 0.0;
        let r = simulate(&s, RunOptions::default(), &mut NullSink)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let m = &r.summary;
        assert!(r.failure.is_none(), "{}: {:?}", path.display(), r.failure);
        assert_eq!(m.status, "ok", "{}", path.display());
        assert_eq!(m.t_end, s.duration, "{}", path.display());
        if path.parent().is_some_and(|p| p.ends_with("paper")) {
            paper += 1;
            let figures = [
                m.max_abs_body_error,
                m.rms_body_error,
                m.final_body_error,
                m.thruster_impulse,
                m.thruster_on_time[0],
                m.thruster_on_time[1],
                m.thruster_work,
                m.manipulator_energy,
                m.manipulator_energy_recuperated,
            ];
            assert!(
                figures.iter().all(|v| v.is_finite()),
                "{}: {figures:?}",
                path.display()
            );
            assert!(
                m.thruster_impulse >= 0.0 && m.thruster_work >= 0.0 && m.manipulator_energy >= 0.0
            );
            assert!(m.manipulator_energy_recuperated <= m.manipulator_energy + 1e-9);
            assert!(m.max_abs_body_error >= m.rms_body_error - 1e-12);
            assert!(
                m.firings > 0,
                "{}: the paper cases all fire",
                path.display()
            );
            assert!(m.steps > 0 && m.rhs_evals > m.steps, "{}", path.display());
            if let (Some(lo), Some(hi)) = (m.distance_min, m.distance_max) {
                assert!(lo.iter().chain(&hi).all(|d| d.is_finite()));
                assert!(lo[0] <= hi[0] && lo[1] <= hi[1]);
            }
        }
    }
    assert_eq!(paper, 6, "the six paper scenarios");
}
