//! docs/tutorial.md: every `sh` block, in order, in a fresh directory holding a copy of the
//! repository's `scenarios/`, with the built `oosim` first on the `PATH`. A block that fails
//! (`sh -e`) fails the test with its output.

use std::fs;
use std::path::Path;
use std::process::Command;

mod common;

use common::{fresh_dir, oosim, root, BIN};

/// The bodies of the ```sh blocks of `markdown`, in order.
fn sh_blocks(markdown: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in markdown.lines() {
        match &mut current {
            None if line.trim_end() == "```sh" => current = Some(String::new()),
            Some(b) if line.trim_end() == "```" => {
                blocks.push(std::mem::take(b));
                current = None;
            }
            Some(b) => {
                b.push_str(line);
                b.push('\n');
            }
            None => {}
        }
    }
    assert!(current.is_none(), "an unclosed ```sh block");
    blocks
}

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            fs::copy(e.path(), target).unwrap();
        }
    }
}

#[cfg(unix)]
#[test]
fn every_command_of_the_tutorial_runs() {
    let text = fs::read_to_string(root().join("docs/tutorial.md")).unwrap();
    let blocks = sh_blocks(&text);
    assert!(blocks.len() >= 6, "{} blocks", blocks.len());
    for needed in ["oosim init", "oosim sweep", "oosim compare", "oosim run"] {
        assert!(blocks.iter().any(|b| b.contains(needed)), "{needed}");
    }
    let dir = fresh_dir("tutorial", "steps");
    copy_dir(&root().join("scenarios"), &dir.join("scenarios"));
    let bin = dir.join("bin");
    fs::create_dir_all(&bin).unwrap();
    std::os::unix::fs::symlink(BIN, bin.join("oosim")).unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for (i, block) in blocks.iter().enumerate() {
        let out = Command::new("sh")
            .args(["-e", "-c", block])
            .current_dir(&dir)
            .env("PATH", &path)
            .env("NO_COLOR", "1")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "block {i} failed:\n{block}\nstdout:\n{}\nstderr:\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // What the blocks promise.
    for f in [
        "out/paper/scenario.toml",
        "out/my_study/summary.json",
        "out/my_sweep/runs.csv",
        "out/my_sweep_run1/scenario.toml",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let a = fs::read_to_string(dir.join("out/paper/summary.json")).unwrap();
    let b = fs::read_to_string(dir.join("out/paper-again/summary.json")).unwrap();
    let impulse = |s: &str| {
        s.lines()
            .find(|l| l.contains("\"thruster_impulse\""))
            .unwrap()
            .to_owned()
    };
    assert_eq!(impulse(&a), impulse(&b));
    // The study the tutorial wrote is a valid scenario with the edits it made.
    let mine = dir.join("my_study.toml");
    assert_eq!(
        oosim(&["validate", mine.to_str().unwrap()]).status.code(),
        Some(0)
    );
    let text = fs::read_to_string(&mine).unwrap();
    assert!(text.contains("\ntrigger = 20.0\n") && text.contains("\nduration = 40.0\n"));
    let runs = fs::read_to_string(dir.join("out/my_sweep/runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 5, "{runs}");
}
