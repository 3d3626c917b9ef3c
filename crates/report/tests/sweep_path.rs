//! Dotted-path editing of a scenario's value tree, and the sweep file's errors: file, line,
//! key, what is allowed, the closest key.

mod sweep_support;

use std::path::Path;

use oosim_report::sweep::{KeyPath, Sweep, SweepError};
use sweep_support::{dir_with, SHORT_ROBUST};
use toml::{Table, Value};

fn tree() -> Table {
    toml::from_str(SHORT_ROBUST).unwrap()
}

#[test]
fn sets_scalars_array_elements_and_new_keys() {
    let mut t = tree();
    KeyPath::parse("thrusters.lag[0]")
        .unwrap()
        .set(&mut t, Value::Float(0.25))
        .unwrap();
    KeyPath::parse("controller.mass_errors[2]")
        .unwrap()
        .set(&mut t, Value::Float(-0.05))
        .unwrap();
    KeyPath::parse("sensor.velocity_noise_variance")
        .unwrap()
        .set(&mut t, Value::Float(0.03))
        .unwrap();
    // A key the file omits, in a table it has.
    KeyPath::parse("thrusters.isp")
        .unwrap()
        .set(&mut t, Value::Float(220.0))
        .unwrap();
    assert_eq!(
        t["thrusters"]["lag"].as_array().unwrap(),
        &[Value::Float(0.25), Value::Float(0.0)]
    );
    assert_eq!(t["controller"]["mass_errors"][2].as_float(), Some(-0.05));
    assert_eq!(
        t["controller"]["mass_errors"][0].as_float(),
        Some(0.1),
        "siblings untouched"
    );
    assert_eq!(
        t["sensor"]["velocity_noise_variance"].as_float(),
        Some(0.03)
    );
    assert_eq!(t["thrusters"]["isp"].as_float(), Some(220.0));
    let p = KeyPath::parse("thrusters.lag[0]").unwrap();
    assert_eq!(p.get(&t), Some(&Value::Float(0.25)));
}

#[test]
fn an_integer_for_a_float_slot_becomes_a_float() {
    let mut t = tree();
    KeyPath::parse("thrusters.lag[1]")
        .unwrap()
        .set(&mut t, Value::Integer(1))
        .unwrap();
    assert_eq!(t["thrusters"]["lag"][1], Value::Float(1.0));
}

#[test]
fn bad_paths_say_what_exists() {
    let mut t = tree();
    let e = KeyPath::parse("thrusters.lag[2]")
        .unwrap()
        .set(&mut t, Value::Float(0.0))
        .unwrap_err();
    assert!(e.message.contains("has 2 elements"), "{}", e.message);
    assert_eq!(e.allowed, "indices 0 to 1");

    let e = KeyPath::parse("thruster.lag[0]")
        .unwrap()
        .set(&mut t, Value::Float(0.0))
        .unwrap_err();
    assert!(e.message.contains("no table `thruster`"), "{}", e.message);
    assert_eq!(e.suggestion.as_deref(), Some("thrusters"));
    assert!(e.allowed.contains("controller"), "{}", e.allowed);

    let e = KeyPath::parse("duration.x")
        .unwrap()
        .set(&mut t, Value::Float(0.0))
        .unwrap_err();
    assert!(e.message.contains("`duration` is a float"), "{}", e.message);

    let e = KeyPath::parse("thrusters.lag[0].x")
        .unwrap()
        .set(&mut t, Value::Float(0.0))
        .unwrap_err();
    assert!(e.message.contains("is a float"), "{}", e.message);
    assert_eq!(t, tree(), "a failed edit changes nothing");
}

fn load(sweep: &str) -> Result<Sweep, SweepError> {
    let dir = dir_with(&[("s.toml", sweep)]);
    Sweep::from_path(&dir.join("s.toml"))
}

fn invalid(sweep: &str) -> oosim_report::sweep::InvalidSweep {
    match load(sweep) {
        Err(SweepError::Invalid(e)) => *e,
        other => panic!("expected an invalid sweep, got {other:?}"),
    }
}

#[test]
fn a_scenario_key_typo_names_the_sweep_line_and_the_key() {
    let e = invalid(
        "base = \"short_robust.toml\"\n\n[[param]]\nkey = \"thrusters.trigerr\"\nvalues = [30.0, 40.0]\n",
    );
    assert_eq!((e.line, e.column), (4, 7), "{e}");
    assert!(
        e.message
            .contains("`thrusters.trigerr` is not a key of the scenario"),
        "{e}"
    );
    assert_eq!(e.suggestion.as_deref(), Some("thrusters.trigger"));
    assert!(e.file.ends_with("s.toml"));

    let e = invalid(
        "base = \"short_robust.toml\"\n[[param]]\nkey = \"controller.gains[3]\"\nvalues = [1.0]\n",
    );
    assert_eq!(e.line, 3);
    assert!(e.message.contains("has 3 elements"), "{e}");

    // A key of the other controller kind.
    let e = invalid(
        "base = \"short_robust.toml\"\n[[param]]\nkey = \"controller.kp\"\nvalues = [1.0]\n",
    );
    assert!(e.message.contains("`controller.kp` is not a key"), "{e}");
}

#[test]
fn sweep_file_mistakes_are_located() {
    // Unknown field of the sweep file, with the closest one.
    let e = invalid(
        "base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\nvalus = [1.0]\n",
    );
    assert_eq!(e.line, 4, "{e}");
    assert_eq!(e.suggestion.as_deref(), Some("values"));
    assert!(e.allowed.contains("uniform"), "{}", e.allowed);

    // A distribution in a grid.
    let e = invalid("base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\nuniform = { low = 1.0, high = 2.0 }\n");
    assert_eq!(e.line, 4);
    assert!(e.allowed.contains("values"), "{}", e.allowed);

    // Values in a Monte Carlo.
    let e = invalid("base = \"short_robust.toml\"\nruns = 3\n[[param]]\nkey = \"thrusters.trigger\"\nvalues = [1.0]\n");
    assert_eq!(e.line, 5);

    // Empty uniform interval, bad std, bad count, bad runs.
    let e = invalid("base = \"short_robust.toml\"\nruns = 3\n[[param]]\nkey = \"thrusters.trigger\"\nuniform = { low = 2.0, high = 1.0 }\n");
    assert!(e.message.contains("above"), "{e}");
    let e = invalid("base = \"short_robust.toml\"\nruns = 3\n[[param]]\nkey = \"thrusters.trigger\"\nnormal = { mean = 1.0, std = 0.0 }\n");
    assert_eq!(e.allowed, "> 0");
    let e = invalid("base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\nrange = { start = 1.0, stop = 2.0, count = 0 }\n");
    assert_eq!(e.allowed, ">= 1");
    let e = invalid("base = \"short_robust.toml\"\nruns = 0\n");
    assert_eq!((e.line, e.key.as_str()), (2, "runs"));

    // A wrong type for the key, found before any run.
    let e = invalid("base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\nvalues = [\"high\"]\n");
    assert!(e.message.contains("thrusters.trigger"), "{e}");

    // Two parameters with one name; no base.
    let e = invalid("base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\nvalues = [1.0]\n[[param]]\nkey = \"thrusters.trigger\"\nvalues = [2.0]\n");
    assert_eq!(e.line, 6);
    let e = invalid("[[param]]\nkey = \"thrusters.trigger\"\nvalues = [1.0]\n");
    assert!(e.message.contains("no base"), "{e}");
}

#[test]
fn an_invalid_base_scenario_is_reported_as_such() {
    let dir = dir_with(&[
        ("s.toml", "base = \"bad.toml\"\n"),
        (
            "bad.toml",
            "name = \"x\"\nduration = -1.0\n[reference]\nkind = \"hold\"\nposition = 0.0\n",
        ),
    ]);
    match Sweep::from_path(&dir.join("s.toml")) {
        Err(SweepError::Base(e)) => assert_eq!(e.path(), Some("duration")),
        other => panic!("{other:?}"),
    }
    match Sweep::from_path(Path::new("/nonexistent/s.toml")) {
        Err(SweepError::Read { .. }) => {}
        other => panic!("{other:?}"),
    }
}

const BASE: &str = "base = \"short_robust.toml\"\n";

#[test]
fn sweep_names_that_leave_out_sweeps_are_refused_at_the_name() {
    let long = "n".repeat(256);
    for bad in [
        "../../../x",
        "..",
        ".",
        "",
        "a/b",
        "/abs",
        "a\\b",
        "a\nb",
        long.as_str(),
    ] {
        let e = invalid(&format!("name = {bad:?}\n{BASE}"));
        assert_eq!(
            (e.key.as_str(), e.line, e.column),
            ("name", 1, 8),
            "{bad:?}: {e}"
        );
        assert!(e.message.contains("out/sweeps/NAME"), "{e}");
    }
    for good in ["grid", "a.b", "..a"] {
        assert_eq!(
            load(&format!("name = {good:?}\n{BASE}")).unwrap().name,
            good
        );
    }
    // The default name, the file's stem, is checked the same way: `..toml` has the stem `.`.
    let dir = dir_with(&[("..toml", BASE)]);
    match Sweep::from_path(&dir.join("..toml")) {
        Err(SweepError::Invalid(e)) => assert!(e.message.contains("stem"), "{e}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn two_targets_on_one_key_in_one_base_are_refused() {
    let p = |key: &str, name: &str| {
        let values = if key == "thrusters.lag" {
            "[[0.1, 0.1]]"
        } else {
            "[0.1]"
        };
        format!("[[param]]\nname = \"{name}\"\nkey = \"{key}\"\nvalues = {values}\n")
    };
    // The same key, and a key inside an array another parameter sets whole, either order.
    for (a, b) in [
        ("thrusters.trigger", "thrusters.trigger"),
        ("thrusters.lag", "thrusters.lag[1]"),
        ("thrusters.lag[0]", "thrusters.lag"),
    ] {
        let e = invalid(&format!("{BASE}{}{}", p(a, "a"), p(b, "b")));
        assert_eq!(
            (e.key.as_str(), e.line),
            ("param[1].key", 8),
            "{a} {b}: {e}"
        );
        assert!(e.message.contains("param[0]"), "{e}");
    }
    // Within one parameter's `set`.
    let e = invalid(&format!(
        "{BASE}[[param]]\nname = \"x\"\nset = [{{ key = \"thrusters.force\" }}, {{ key = \"thrusters.force\", scale = 2.0 }}]\nvalues = [50.0]\n"
    ));
    assert!(e.message.contains("sets the same key as `param[0]`"), "{e}");
    // The same key in two different bases is two keys.
    let two = "[[bases]]\nlabel = \"a\"\nscenario = \"short_robust.toml\"\n\
               [[bases]]\nlabel = \"b\"\nscenario = \"short_robust.toml\"\n";
    let s = load(&format!(
        "{two}[[param]]\nname = \"f\"\nset = [{{ key = \"thrusters.force\", base = \"a\" }}, {{ key = \"thrusters.force\", base = \"b\" }}]\nvalues = [50.0]\n"
    ))
    .unwrap();
    assert_eq!(s.runs(), 2);
    // But a target for every base meets one for base `b`.
    let e = invalid(&format!(
        "{two}[[param]]\nname = \"f\"\nset = [{{ key = \"thrusters.force\" }}, {{ key = \"thrusters.force\", base = \"b\" }}]\nvalues = [50.0]\n"
    ));
    assert!(e.message.contains("in base `b`"), "{e}");
}

#[test]
fn every_struct_of_the_sweep_file_must_be_a_table() {
    let cases = [
        (
            "bases = [[\"a\", \"short_robust.toml\"]]\n".to_owned(),
            "bases[0]",
        ),
        (
            format!("{BASE}param = [[\"thrusters.force\", 1.0]]\n"),
            "param[0]",
        ),
        (
            format!("{BASE}[[param]]\nkey = \"thrusters.force\"\nrange = [40.0, 50.0, 3]\n"),
            "param[0].range",
        ),
        (
            format!(
                "{BASE}runs = 2\n[[param]]\nkey = \"thrusters.force\"\nuniform = [40.0, 50.0]\n"
            ),
            "param[0].uniform",
        ),
        (
            format!("{BASE}runs = 2\n[[param]]\nkey = \"thrusters.force\"\nnormal = [40.0, 1.0]\n"),
            "param[0].normal",
        ),
        (
            format!(
                "{BASE}[[param]]\nname = \"f\"\nset = [[\"thrusters.force\"]]\nvalues = [1.0]\n"
            ),
            "param[0].set[0]",
        ),
    ];
    for (text, key) in cases {
        let e = invalid(&text);
        assert_eq!(e.key, key, "{e}");
        assert!(e.message.contains("must be a table"), "{e}");
    }
}

#[test]
fn arrays_longer_than_their_meaning_are_refused_through_a_sweep() {
    // As a whole array, and inside a `set` with a scale.
    let e = invalid(&format!(
        "{BASE}[[param]]\nkey = \"thrusters.lag\"\nvalues = [[0.1, 0.2], [0.1, 0.2, \"x\"]]\n"
    ));
    assert!(
        e.message.contains("has 3 elements, expected exactly 2"),
        "{e}"
    );
    let e = invalid(&format!(
        "{BASE}[[param]]\nname = \"g\"\nset = [{{ key = \"controller.gains\" }}]\nvalues = [[1.0, 1.0, 1.0, 1.0]]\n"
    ));
    assert!(
        e.message.contains("has 4 elements, expected exactly 3"),
        "{e}"
    );
}

#[test]
fn sweep_files_are_read_like_scenarios_bounded_regular_utf8() {
    let dir = dir_with(&[]);
    match Sweep::from_path(&dir) {
        Err(SweepError::Read { source, .. }) => {
            assert!(source.to_string().contains("a directory"), "{source}")
        }
        other => panic!("{other:?}"),
    }
    let big = format!(
        "{BASE}#{}\n",
        " ".repeat(oosim_scenario::MAX_INPUT_BYTES as usize)
    );
    std::fs::write(dir.join("big.toml"), big).unwrap();
    match Sweep::from_path(&dir.join("big.toml")) {
        Err(SweepError::Read { source, .. }) => {
            assert!(
                source.to_string().contains("more than the limit"),
                "{source}"
            )
        }
        other => panic!("{other:?}"),
    }
    // A base scenario that is not a regular file is refused too.
    std::fs::create_dir_all(dir.join("dir.toml")).unwrap();
    std::fs::write(dir.join("s.toml"), "base = \"dir.toml\"\n").unwrap();
    assert!(matches!(
        Sweep::from_path(&dir.join("s.toml")),
        Err(SweepError::Read { .. })
    ));
    // Invalid UTF-8, in the sweep file and in a base, located.
    std::fs::write(
        dir.join("u.toml"),
        b"base = \"short_robust.toml\"\n# caf\xe9\n",
    )
    .unwrap();
    match Sweep::from_path(&dir.join("u.toml")) {
        Err(SweepError::Invalid(e)) => {
            assert_eq!((e.line, e.column), (2, 6), "{e}");
            assert!(e.message.contains("invalid UTF-8"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    std::fs::write(dir.join("ub.toml"), b"name = \"b\xff\"\n").unwrap();
    std::fs::write(dir.join("s2.toml"), "base = \"ub.toml\"\n").unwrap();
    match Sweep::from_path(&dir.join("s2.toml")) {
        Err(SweepError::Base(e)) => assert_eq!((e.line(), e.column()), (Some(1), Some(10))),
        other => panic!("{other:?}"),
    }
}

#[test]
fn duplicate_table_headers_of_a_sweep_file_are_named() {
    let e = invalid(&format!(
        "{BASE}[[param]]\nkey = \"thrusters.force\"\nvalues = [1.0]\n[param]\n"
    ));
    assert_eq!((e.key.as_str(), e.line), ("param", 5), "{e}");
    assert!(e.message.contains("duplicate table `[param]`"), "{e}");
    let e = invalid(&format!("{BASE}runs = 2\nruns = 3\n"));
    assert!(e.message.contains("duplicate key `runs`"), "{e}");
}
