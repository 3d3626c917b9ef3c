//! `oosim run` / `oosim validate` on planar scenarios through the real binary: a run writes
//! the same four files as a 1-D run, with per-thruster columns and events; `method =
//! "exact"` exits with status 2, names the key and writes nothing.

mod common;

use common::{fresh_dir, oosim, FINISHED_FILES};

#[test]
fn planar_run_writes_outputs_and_exact_method_exits_2_naming_the_key() {
    let out = fresh_dir("cli_planar", "collinear");
    let o = oosim(&[
        "run",
        "scenarios/planar/collinear_fig05_06.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in FINISHED_FILES {
        assert!(out.join(f).is_file(), "{f}");
    }
    let header = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = header.lines().next().unwrap();
    assert!(header.starts_with("t,body_x,body_y,body_theta,body_vx,body_vy,body_omega,robot1_x"));
    assert!(
        header.ends_with("robot1.thruster1,robot2.thruster2"),
        "{header}"
    );
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(events
        .lines()
        .nth(1)
        .unwrap()
        .contains(",thruster_on,robot1.thruster1,50,"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["disabled_thrusters"][0]["actuator"],
        "robot1.thruster2"
    );
    assert_eq!(
        summary["disabled_thrusters"][0]["reason"],
        "plume meets the body"
    );

    let text =
        std::fs::read_to_string(common::root().join("scenarios/planar/collinear_fig05_06.toml"))
            .unwrap();
    let bad_dir = fresh_dir("cli_planar", "exact");
    std::fs::create_dir_all(&bad_dir).unwrap();
    let bad = bad_dir.join("exact.toml");
    std::fs::write(
        &bad,
        text.replace("[solver]\n", "[solver]\nmethod = \"exact\"\n"),
    )
    .unwrap();
    let out2 = bad_dir.join("out");
    for args in [
        vec![
            "run",
            bad.to_str().unwrap(),
            "--out",
            out2.to_str().unwrap(),
        ],
        vec!["validate", bad.to_str().unwrap()],
    ] {
        let o = oosim(&args);
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("solver.method") && err.contains("exact.toml:"),
            "{err}"
        );
    }
    assert!(!out2.exists());
}

/// The PD baseline through the binary: the run succeeds, the locked arms put no energy in and
/// never leave reach, the thrusters fire, and the resolved scenario.toml keeps
/// `kind = "pd_on_off"` with its gains and no backstepping keys.
#[test]
fn planar_pd_run_locks_the_arms_and_keeps_its_controller_keys() {
    let out = fresh_dir("cli_planar", "pd");
    let o = oosim(&[
        "run",
        "scenarios/planar/collinear_fig11ac_pd.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "ok");
    assert_eq!(summary["manipulator_energy"], 0.0);
    assert_eq!(summary["reach_events"], 0);
    assert!(summary["firings"].as_u64().unwrap() > 100, "{summary}");
    let resolved = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    assert!(resolved.contains("kind = \"pd_on_off\""), "{resolved}");
    assert!(
        resolved.contains("kp = [1305.0, 1305.0, 1068.75]"),
        "{resolved}"
    );
    assert!(!resolved.contains("body_gain") && !resolved.contains("thrust_law"));
}

/// A planar file's `name` must be a plain file name, as a 1-D file's: `oosim validate` and
/// `oosim run --out DIR` (which does not use the name as a directory) both refuse `../x`,
/// located at the `name` line, with status 2, and the run writes nothing.
#[test]
fn planar_name_that_leaves_the_output_directory_is_refused_located() {
    let text =
        std::fs::read_to_string(common::root().join("scenarios/planar/collinear_fig05_06.toml"))
            .unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with("name ="))
        .expect("the file has a name line")
        + 1;
    let dir = fresh_dir("cli_planar", "bad_name");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad_name.toml");
    let renamed: String = text
        .lines()
        .map(|l| {
            if l.starts_with("name =") {
                "name = \"../x\"".to_owned()
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&bad, renamed + "\n").unwrap();
    let out = dir.join("out");
    for args in [
        vec!["validate", bad.to_str().unwrap()],
        vec!["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()],
    ] {
        let o = oosim(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(&format!("bad_name.toml:{line}:")) && err.contains("name"),
            "{err}"
        );
        assert!(err.contains("plain file name"), "{err}");
    }
    assert!(!out.exists());
}
