//! Input the loader refuses before reading or running, through the real binary: names that
//! would leave the output directory, sweep plans above the limit, files that are not regular
//! or too large. Each exits 2 and writes nothing.

use std::path::PathBuf;
use std::process::{Command, Output};

mod common;

use common::{names_in, stderr, BIN};

/// A fresh, not yet existing directory for this suite.
fn fresh_dir(name: &str) -> PathBuf {
    common::fresh_dir("cli_input_limits", name)
}

/// A fresh, existing, empty working directory for a run that must write nothing.
fn empty_cwd(name: &str) -> PathBuf {
    let dir = fresh_dir(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn oosim_in(cwd: &std::path::Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .env("NO_COLOR", "1")
        .output()
        .expect("oosim runs")
}

#[test]
fn a_scenario_name_that_leaves_out_is_refused_and_nothing_is_written() {
    for (i, name) in ["..", ".", "../x", "a/b"].iter().enumerate() {
        let cwd = empty_cwd(&format!("name-{i}"));
        std::fs::write(
            cwd.join("s.toml"),
            format!(
                "name = {name:?}\nduration = 1.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n"
            ),
        )
        .unwrap();
        let o = oosim_in(&cwd, &["run", "s.toml"]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains("s.toml:1:8: `name`"), "{}", stderr(&o));
        assert_eq!(names_in(&cwd), ["s.toml"], "{name}");
    }
}

#[test]
fn a_sweep_name_that_leaves_out_sweeps_is_refused_and_nothing_is_written() {
    let cwd = empty_cwd("sweep-name");
    std::fs::write(
        cwd.join("b.toml"),
        "name = \"b\"\nduration = 1.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n",
    )
    .unwrap();
    for name in ["../../../x", "..", "."] {
        std::fs::write(
            cwd.join("s.toml"),
            format!("name = {name:?}\nbase = \"b.toml\"\n[[param]]\nkey = \"thrusters.force\"\nvalues = [50.0]\n"),
        )
        .unwrap();
        let o = oosim_in(&cwd, &["sweep", "-q", "s.toml"]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("cannot name the output directory"),
            "{}",
            stderr(&o)
        );
        assert_eq!(names_in(&cwd), ["b.toml", "s.toml"], "{name}");
        assert!(!cwd.join("../x").exists() && !cwd.parent().unwrap().join("x").exists());
    }
}

#[test]
fn sweep_plans_above_the_limit_exit_2_before_any_run() {
    let cwd = empty_cwd("huge-plans");
    std::fs::write(
        cwd.join("b.toml"),
        "name = \"b\"\nduration = 1.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n",
    )
    .unwrap();
    for (i, body) in [
        "runs = 1000000000000\n[[param]]\nkey = \"thrusters.force\"\nuniform = { low = 40.0, high = 60.0 }\n",
        "[[param]]\nkey = \"thrusters.force\"\nrange = { start = 40.0, stop = 60.0, count = 100000000000 }\n",
    ]
    .iter()
    .enumerate()
    {
        std::fs::write(cwd.join(format!("s{i}.toml")), format!("base = \"b.toml\"\n{body}")).unwrap();
        let o = oosim_in(&cwd, &["sweep", "-q", &format!("s{i}.toml"), "--out", "o"]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("10000000"), "{}", stderr(&o));
        assert!(!cwd.join("o").exists());
    }
}

#[test]
fn files_that_are_not_regular_or_too_large_exit_2_without_being_read() {
    let cwd = empty_cwd("irregular");
    let mut paths = vec![("/dev/zero".to_owned(), "a character device")];
    std::fs::create_dir_all(cwd.join("d.toml")).unwrap();
    paths.push(("d.toml".to_owned(), "a directory"));
    let big = format!("name = \"t\"\n{}", "[a]\n".repeat(1 << 19));
    std::fs::write(cwd.join("big.toml"), big).unwrap();
    paths.push((
        "big.toml".to_owned(),
        "more than the limit of 1048576 bytes",
    ));
    if Command::new("mkfifo")
        .arg(cwd.join("fifo.toml"))
        .status()
        .is_ok_and(|s| s.success())
    {
        paths.push(("fifo.toml".to_owned(), "a FIFO (named pipe)"));
    }
    for (p, why) in &paths {
        for cmd in ["validate", "run", "sweep"] {
            // A reader that opened the FIFO would wait for a writer forever: give it 60 s.
            let mut child = Command::new(BIN)
                .args([cmd, p.as_str()])
                .current_dir(&cwd)
                .env("NO_COLOR", "1")
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            let mut waited = 0;
            while child.try_wait().unwrap().is_none() && waited < 600 {
                std::thread::sleep(std::time::Duration::from_millis(100));
                waited += 1;
            }
            if child.try_wait().unwrap().is_none() {
                child.kill().unwrap();
                panic!("{cmd} {p}: still reading after 60 s");
            }
            let o = child.wait_with_output().unwrap();
            assert_eq!(o.status.code(), Some(2), "{cmd} {p}: {}", stderr(&o));
            assert!(stderr(&o).contains(why), "{cmd} {p}: {}", stderr(&o));
        }
    }
    assert!(!cwd.join("out").exists());
}
