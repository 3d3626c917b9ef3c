//! `oosim init`: the file it writes validates and loads to the schema's defaults (the seed's
//! keys plus every default the loader fills in); an existing file is refused with exit 2 and
//! left as it was, unless `--force`.

use std::fs;

use oosim_scenario::Scenario;

mod common;

use common::{fresh_dir, oosim};

#[test]
fn init_writes_a_scenario_that_validates_and_equals_the_defaults() {
    let dir = fresh_dir("init", "kinds");
    fs::create_dir_all(&dir).unwrap();
    for (kind, seed) in [
        (
            "free_flyers",
            "name = \"my_study\"\nduration = 30.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n",
        ),
        (
            "rigid_body",
            "name = \"my_study\"\nduration = 30.0\n[plant]\nkind = \"rigid_body\"\n\
             [controller]\nkind = \"pd_on_off\"\nkp = 1305.0\nkd = 870.0\n\
             [reference]\nkind = \"hold\"\nposition = 0.5\n",
        ),
    ] {
        let file = dir.join(format!("{kind}.toml"));
        let out = oosim(&["init", "--kind", kind, file.to_str().unwrap()]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let written = Scenario::from_path(&file).unwrap();
        assert!(written.warnings.is_empty(), "{kind}");
        // The seed, written independently here, with every other key left to the loader.
        let defaults = Scenario::from_toml_str(seed, "seed").unwrap().scenario;
        assert_eq!(written.scenario, defaults, "{kind}");
        let text = fs::read_to_string(&file).unwrap();
        for key in [
            "[thrusters]",
            "trigger",
            "[solver]",
            "rtol",
            "zeno_window",
            "[output]",
        ] {
            assert!(text.contains(key), "{kind}: {key} in\n{text}");
        }
        assert!(text.starts_with("# "), "commented: {text}");
        // One comment line above every key (what it is, unit, allowed values).
        let lines: Vec<&str> = text.lines().collect();
        let mut keys = 0;
        for (i, line) in lines.iter().enumerate() {
            if line.contains(" = ") && !line.starts_with('#') {
                keys += 1;
                let above = lines[i - 1];
                assert!(
                    above.starts_with("# ") && above.len() > 10,
                    "{kind}: `{line}` has no comment above it"
                );
            }
        }
        assert!(keys >= 20, "{kind}: {keys} keys");
        // The keys absent by default are listed, commented out.
        assert!(text.contains("# isp (optional"), "{kind}");
        assert!(text.contains("# settling_band (optional"), "{kind}");
        let v = oosim(&["validate", file.to_str().unwrap()]);
        assert_eq!(v.status.code(), Some(0), "{kind}");
    }
}

#[test]
fn init_refuses_an_existing_file_unless_forced() {
    let dir = fresh_dir("init", "exists");
    fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mine.toml");
    fs::write(&file, "# my own work\n").unwrap();
    let out = oosim(&["init", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the file exists; nothing was written"));
    assert_eq!(fs::read_to_string(&file).unwrap(), "# my own work\n");
    let out = oosim(&["init", "--force", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    assert!(Scenario::from_path(&file).is_ok());
    let bad = oosim(&[
        "init",
        "--kind",
        "airship",
        dir.join("x.toml").to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(!dir.join("x.toml").exists());
}
