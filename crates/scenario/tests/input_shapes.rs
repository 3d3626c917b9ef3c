//! The classes of input behind the bad fixtures, over the whole schema rather than one file
//! each: every array refuses extra elements, every section written as an array is refused,
//! every way out of `out/` is refused, only regular files of bounded size are read, invalid
//! UTF-8 and duplicate keys are located, work beyond `max_steps` is refused up front, and
//! settings longer than the run warn.

use oosim_scenario::{ErrorClass, Scenario};
use ErrorClass::*;

/// A minimal valid scenario (the default plant and controller).
const MINIMAL: &str =
    "name = \"t\"\nduration = 10.0\n[reference]\nkind = \"hold\"\nposition = 0.5\n";

/// The rigid body with on-off PD and a trapezoid: the other kinds of the tagged sections.
const RIGID: &str = "name = \"t\"\nduration = 10.0\n[plant]\nkind = \"rigid_body\"\n\
                     [controller]\nkind = \"pd_on_off\"\nkp = 100.0\nkd = 400.0\n\
                     [reference]\nkind = \"trapezoid\"\naccel = 0.01\nramp_time = 2.0\ncruise_time = 1.0\n";

/// The scenario's full value tree, defaults filled in, as the loader produced it.
fn tree(src: &str) -> toml::Table {
    let loaded = Scenario::from_toml_str(src, "base.toml").unwrap();
    toml::Table::try_from(&loaded.scenario).unwrap()
}

fn load_tree(t: &toml::Table) -> Result<oosim_scenario::Loaded, oosim_scenario::ScenarioError> {
    Scenario::from_toml_str(&toml::to_string(t).unwrap(), "edited.toml")
}

#[test]
fn every_array_of_the_schema_refuses_extra_elements_of_any_type() {
    let mut checked = Vec::new();
    for base in [MINIMAL, RIGID] {
        let t = tree(base);
        for (section, value) in &t {
            let toml::Value::Table(s) = value else {
                continue;
            };
            for (key, v) in s {
                let toml::Value::Array(a) = v else { continue };
                let path = format!("{section}.{key}");
                for extra in [toml::Value::String("x".into()), a[0].clone()] {
                    let mut edited = t.clone();
                    let mut longer = a.clone();
                    longer.push(extra);
                    edited[section.as_str()][key.as_str()] = toml::Value::Array(longer);
                    let err = load_tree(&edited).expect_err(&path);
                    assert_eq!(err.class(), WrongLength, "{path}: {err}");
                    assert_eq!(err.path(), Some(path.as_str()), "{err}");
                }
                checked.push(path);
            }
        }
    }
    // The arrays of both plants and controllers, and the thrusters' lags, were all reached.
    for p in [
        "thrusters.lag",
        "plant.robot_masses",
        "controller.gains",
        "controller.mass_errors",
        "controller.manipulator_efficiency",
    ] {
        assert!(
            checked.iter().any(|c| c == p),
            "{p} not reached: {checked:?}"
        );
    }
}

#[test]
fn every_section_written_as_an_array_is_refused_whatever_its_length() {
    let mut sections = 0;
    for base in [MINIMAL, RIGID] {
        let t = tree(base);
        for (section, value) in &t {
            if !value.is_table() {
                continue;
            }
            sections += 1;
            for n in [0usize, 2, 7] {
                let mut edited = t.clone();
                edited[section.as_str()] =
                    toml::Value::Array((1..=n).map(|i| toml::Value::Float(i as f64)).collect());
                let err = load_tree(&edited).expect_err(section);
                assert_eq!(err.class(), WrongType, "{section} with {n}: {err}");
                assert_eq!(err.path(), Some(section.as_str()), "{err}");
                assert!(err.to_string().contains("must be a table"), "{err}");
            }
        }
    }
    assert!(sections >= 16, "{sections}");
}

#[test]
fn names_that_leave_the_output_directory_are_refused() {
    let long = "n".repeat(256);
    for bad in [
        "..",
        ".",
        "",
        "  ",
        "../x",
        "a/b",
        "/abs",
        "a\\b",
        "a\tb",
        long.as_str(),
    ] {
        let src = MINIMAL.replace("name = \"t\"", &format!("name = {bad:?}"));
        let err = Scenario::from_toml_str(&src, "n.toml").expect_err(bad);
        assert_eq!(
            (err.class(), err.path()),
            (OutOfRange, Some("name")),
            "{bad:?}: {err}"
        );
    }
    for good in ["t", "a.b", "..a", "fig 5", &"n".repeat(255)] {
        let src = MINIMAL.replace("name = \"t\"", &format!("name = {good:?}"));
        assert!(Scenario::from_toml_str(&src, "n.toml").is_ok(), "{good:?}");
        assert_eq!(
            oosim_scenario::out_dir_under(std::path::Path::new("out"), good).unwrap(),
            std::path::Path::new("out").join(good)
        );
    }
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("bad_fixtures-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn read_error(path: &std::path::Path) -> String {
    match Scenario::from_path(path) {
        Err(e @ oosim_scenario::ScenarioError::Read { .. }) => e.to_string(),
        other => panic!("{}: {other:?}", path.display()),
    }
}

#[test]
fn only_regular_files_are_read() {
    let dir = scratch("irregular");
    assert!(read_error(&dir).contains("it is a directory, not a regular file"));
    #[cfg(unix)]
    {
        assert!(read_error(std::path::Path::new("/dev/null")).contains("a character device"));
        let fifo = dir.join("fifo.toml");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            // No writer: opening it would block forever; it must be refused unopened.
            assert!(read_error(&fifo).contains("a FIFO (named pipe)"));
        }
    }
}

#[test]
fn files_above_the_size_limit_are_refused_before_parsing() {
    let dir = scratch("size");
    let limit = oosim_scenario::MAX_INPUT_BYTES as usize;
    // Exactly at the limit: read and parsed (a valid scenario padded with a comment).
    let mut at = MINIMAL.to_owned() + "#";
    at.push_str(&" ".repeat(limit - at.len() - 1));
    at.push('\n');
    assert_eq!(at.len(), limit);
    std::fs::write(dir.join("at.toml"), &at).unwrap();
    assert!(Scenario::from_path(&dir.join("at.toml")).is_ok());
    // One byte more, even of blanks: refused, with the limit named.
    at.push('\n');
    std::fs::write(dir.join("over.toml"), &at).unwrap();
    let text = read_error(&dir.join("over.toml"));
    assert!(
        text.contains(&format!(
            "{} bytes, more than the limit of {limit}",
            limit + 1
        )),
        "{text}"
    );
}

#[test]
fn invalid_utf8_is_located_by_line_and_character_column() {
    let mut third = "x = 1\n[thrusters]\nforce = \"\u{e9}\u{e9}"
        .as_bytes()
        .to_vec();
    third.extend_from_slice(b"\xc3\"\n"); // a truncated two-byte sequence
                                          // (bytes, line, column in characters, key path)
    let cases: [(Vec<u8>, usize, usize, &str); 3] = [
        (b"\xff".to_vec(), 1, 1, ""),
        (b"name = \"t\xe9\"\n".to_vec(), 1, 10, "name"),
        (third, 3, 12, "thrusters.force"),
    ];
    for (bytes, line, column, path) in cases {
        let err = Scenario::from_toml_bytes(&bytes, "u.toml").unwrap_err();
        assert_eq!(err.class(), Syntax);
        assert_eq!(
            (err.line(), err.column(), err.path()),
            (Some(line), Some(column), Some(path)),
            "{err}"
        );
        assert!(err.to_string().contains("invalid UTF-8"), "{err}");
    }
}

#[test]
fn duplicate_keys_and_table_headers_are_named() {
    let table = format!("{MINIMAL}[thrusters]\nforce = 60.0\n[thrusters]\ntrigger = 30.0\n");
    let err = Scenario::from_toml_str(&table, "d.toml").unwrap_err();
    assert_eq!((err.class(), err.path()), (Syntax, Some("thrusters")));
    assert!(
        err.to_string().contains("duplicate table `[thrusters]`"),
        "{err}"
    );
    assert!(err.to_string().contains("first on line 6"), "{err}");
    let key = format!("{MINIMAL}[thrusters]\nforce = 60.0\nforce = 61.0\n");
    let err = Scenario::from_toml_str(&key, "d.toml").unwrap_err();
    assert_eq!((err.class(), err.path()), (Syntax, Some("thrusters.force")));
    assert!(
        err.to_string().contains("duplicate key `thrusters.force`"),
        "{err}"
    );
    assert!(err.to_string().contains("first on line 7"), "{err}");
}

#[test]
fn work_beyond_max_steps_is_refused_up_front_and_raising_the_limit_allows_it() {
    // duration / sample_period samples and duration / h_max steps, each at least one step,
    // against solver.max_steps = 1000.
    let with = |extra: &str| format!("{MINIMAL}{extra}");
    let sampled = |p: f64, max: u64| {
        with(&format!(
            "[controller]\nkind = \"backstepping\"\nsample_period = {p:e}\n[solver]\nmax_steps = {max}\nzeno_window = 0.0\n"
        ))
    };
    assert!(Scenario::from_toml_str(&sampled(0.01, 1000), "s.toml").is_ok()); // 1000 samples
    let err = Scenario::from_toml_str(&sampled(0.0099, 1000), "s.toml").unwrap_err();
    assert_eq!(
        (err.class(), err.path()),
        (Conflict, Some("controller.sample_period"))
    );
    assert!(Scenario::from_toml_str(&sampled(0.0099, 2000), "s.toml").is_ok());
    let h = |h: f64, max: u64| with(&format!("[solver]\nh_max = {h:e}\nmax_steps = {max}\n"));
    assert!(Scenario::from_toml_str(&h(0.01, 1000), "h.toml").is_ok());
    let err = Scenario::from_toml_str(&h(0.0099, 1000), "h.toml").unwrap_err();
    assert_eq!((err.class(), err.path()), (Conflict, Some("solver.h_max")));
}

#[test]
fn settings_longer_than_the_run_warn_naming_their_key() {
    use oosim_scenario::WarningClass::*;
    let warnings = |extra: &str| {
        let src = format!("{MINIMAL}{extra}");
        Scenario::from_toml_str(&src, "w.toml")
            .unwrap()
            .warnings
            .into_iter()
            .map(|w| (w.class, w.location.path))
            .collect::<Vec<_>>()
    };
    // At the run's length: warned; just below: silent.
    assert_eq!(
        warnings("[thrusters]\nmin_on_time = 10.0\n"),
        [(MinOnTimeTooLong, "thrusters.min_on_time".to_owned())]
    );
    assert!(warnings("[thrusters]\nmin_on_time = 9.99\n").is_empty());
    assert_eq!(
        warnings("[thrusters]\nlag = [10.0, 0.0]\n"),
        [(LagTooLong, "thrusters.lag[0]".to_owned())]
    );
    assert_eq!(
        warnings("[thrusters]\nlag = [0.0, 12.0]\n"),
        [(LagTooLong, "thrusters.lag[1]".to_owned())]
    );
    assert!(warnings("[thrusters]\nlag = [9.9, 9.9]\n").is_empty());
    let trapezoid = |start: f64, cruise: f64| {
        let src = format!(
            "name = \"t\"\nduration = 10.0\n[reference]\nkind = \"trapezoid\"\naccel = 0.001\n\
             ramp_time = 2.0\ncruise_time = {cruise:?}\nstart = {start:?}\n"
        );
        Scenario::from_toml_str(&src, "r.toml")
            .unwrap()
            .warnings
            .into_iter()
            .map(|w| (w.class, w.location.path))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        trapezoid(10.0, 0.0),
        [(ReferenceStartsAfterEnd, "reference.start".to_owned())]
    );
    // Ends at 1 + 4 + 5 = 10 s: exactly in time; 0.5 s more cruise is after the end.
    assert!(trapezoid(1.0, 5.0).is_empty());
    assert_eq!(
        trapezoid(1.0, 5.5),
        [(ReferenceEndsAfterRun, "reference".to_owned())]
    );
}
