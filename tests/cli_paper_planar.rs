//! `oosim paper` and the planar scenarios beside the paper's directory: a planar file that
//! does not load, or two planar files of one name, stop the command before anything runs
//! (exit status 2, the located diagnostic or the clash named, nothing written).

use std::path::Path;
use std::process::Command;

mod common;

use common::{fresh_dir, root, BIN};

/// `base/paper/` with the PD trapezoid and `base/planar/` with the slew, as `(paper, planar)`.
fn layout(base: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let (paper, planar) = (base.join("paper"), base.join("planar"));
    std::fs::create_dir_all(&paper).unwrap();
    std::fs::create_dir_all(&planar).unwrap();
    let name = "fig11ac_pd_trapezoid.toml";
    std::fs::copy(root().join("scenarios/paper").join(name), paper.join(name)).unwrap();
    let slew = "slew90_three_robots.toml";
    std::fs::copy(
        root().join("scenarios/planar").join(slew),
        planar.join(slew),
    )
    .unwrap();
    (paper, planar)
}

fn paper(paper: &Path, out: &Path) -> std::process::Output {
    Command::new(BIN)
        .args(["paper", "--quiet", "--scenarios"])
        .arg(paper)
        .arg("--out")
        .arg(out)
        .env("NO_COLOR", "1")
        .output()
        .unwrap()
}

#[test]
fn a_planar_file_that_does_not_load_stops_the_paper_before_any_run() {
    let base = fresh_dir("cli_paper_planar", "bad");
    let (dir, planar) = layout(&base);
    let text = std::fs::read_to_string(planar.join("slew90_three_robots.toml")).unwrap();
    let bad = text.replacen("mass = 400.0", "mass = -400.0", 1);
    assert_ne!(bad, text);
    std::fs::write(planar.join("bad_mass.toml"), bad).unwrap();
    let out_dir = base.join("report");
    let out = paper(&dir, &out_dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad_mass.toml") && err.contains("plant.body.mass"),
        "{err}"
    );
    assert!(!out_dir.exists(), "nothing is written");
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn two_planar_files_of_one_name_stop_the_paper() {
    let base = fresh_dir("cli_paper_planar", "twice");
    let (dir, planar) = layout(&base);
    std::fs::copy(
        planar.join("slew90_three_robots.toml"),
        planar.join("slew_copy.toml"),
    )
    .unwrap();
    let out_dir = base.join("report");
    let out = paper(&dir, &out_dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("two planar scenarios are named `slew90_three_robots`"),
        "{err}"
    );
    assert!(!out_dir.exists(), "nothing is written");
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn the_paper_runs_the_planar_scenarios_beside_its_directory() {
    let base = fresh_dir("cli_paper_planar", "ok");
    let (dir, _) = layout(&base);
    let out_dir = base.join("report");
    let out = paper(&dir, &out_dir);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(md.contains("### Planar: `slew90_three_robots`"), "{md}");
    assert!(md.contains("(figures/slew90_three_robots_animation.svg)"));
    let anim = out_dir.join("figures/slew90_three_robots_animation.svg");
    assert!(std::fs::read_to_string(anim)
        .unwrap()
        .contains("<animateTransform"));
    let html = std::fs::read_to_string(out_dir.join("report.html")).unwrap();
    assert!(html.contains("class=\"body-motion\"") && !html.contains("<script"));
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn a_planar_name_that_is_no_plain_file_name_stops_the_paper() {
    let base = fresh_dir("cli_paper_planar", "name");
    let (dir, planar) = layout(&base);
    let file = planar.join("slew90_three_robots.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    let bad = text.replacen("name = \"slew90_three_robots\"", "name = \"../x\"", 1);
    assert_ne!(bad, text);
    std::fs::write(&file, bad).unwrap();
    let out_dir = base.join("report");
    let out = paper(&dir, &out_dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    // The loader refuses it, located, before the paper runs anything.
    assert!(
        err.contains("slew90_three_robots.toml:")
            && err.contains("`name` = \"../x\" cannot name the output directory"),
        "{err}"
    );
    assert!(!out_dir.exists(), "nothing is written");
    std::fs::remove_dir_all(&base).unwrap();
}
