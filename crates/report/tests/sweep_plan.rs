//! The runs of a sweep: the grid's cartesian product in order, and Monte Carlo draws that
//! depend on (seed, run index) only.

mod sweep_support;

use oosim_report::sweep::{Sweep, PARAM_STREAM};
use sweep_support::{dir_with, mc};
use toml::Value;

fn load(text: &str) -> Sweep {
    let dir = dir_with(&[("s.toml", text)]);
    Sweep::from_path(&dir.join("s.toml")).unwrap_or_else(|e| panic!("{e:?}"))
}

fn floats(v: &[Value]) -> Vec<f64> {
    v.iter().map(|x| x.as_float().unwrap()).collect()
}

#[test]
fn grid_is_the_cartesian_product_last_parameter_fastest() {
    let s = load(
        "base = \"short_robust.toml\"\n\
         [[param]]\nkey = \"thrusters.trigger\"\nvalues = [30.0, 40.0]\n\
         [[param]]\nkey = \"controller.gains[0]\"\nrange = { start = 1.0, stop = 2.0, count = 3 }\n",
    );
    assert_eq!(s.runs(), 6);
    let got: Vec<Vec<f64>> = (0..6)
        .map(|k| floats(s.spec(k).values.as_ref().unwrap()))
        .collect();
    assert_eq!(
        got,
        vec![
            vec![30.0, 1.0],
            vec![30.0, 1.5],
            vec![30.0, 2.0],
            vec![40.0, 1.0],
            vec![40.0, 1.5],
            vec![40.0, 2.0],
        ]
    );
    // Applied to the run's scenario, validated.
    let sc = s.scenario(&s.spec(4), true).unwrap();
    assert_eq!(sc.thrusters.trigger, 40.0);
    match sc.controller {
        oosim_scenario::config::ControllerConfig::Backstepping(b) => {
            assert_eq!(b.gains, [1.5, 0.8, 0.8])
        }
        other => panic!("{other:?}"),
    }
    // The sweep switches the output grid off; a re-run keeps it.
    assert_eq!(s.scenario(&s.spec(4), false).unwrap().output.step, 0.0);
    assert_eq!(sc.output.step, 0.1);
    // Common random numbers across a grid.
    assert!((0..6).all(|k| s.noise_stream(&s.spec(k)) == 0));
}

#[test]
fn monte_carlo_draws_depend_on_seed_and_index_only() {
    let s = load(&mc(50));
    let a: Vec<_> = (0..50).map(|k| s.spec(k)).collect();
    // Any order, any subset: the same draws.
    let b: Vec<_> = (0..50).rev().map(|k| s.spec(k)).collect();
    for (x, y) in a.iter().zip(b.iter().rev()) {
        assert_eq!(x, y);
    }
    let again = load(&mc(50));
    assert_eq!(again.spec(17), a[17]);
    // More runs do not change the first ones.
    assert_eq!(load(&mc(500)).spec(17), a[17]);
    // Another seed, other draws.
    let other = load(&mc(50).replace("seed = 7", "seed = 8"));
    assert_ne!(other.spec(17), a[17]);
    // Noise stream = sample; parameter stream far from it.
    assert_eq!(s.noise_stream(&a[17]), 17);
    // The documented derivation: parameters from stream 2^63 + j, noise from stream j.
    let draw = |stream: u64| {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        rng.set_stream(stream);
        -0.15 + 0.3 * rng.random::<f64>()
    };
    let m17 = a[17].values.as_ref().unwrap()[0].as_float().unwrap();
    assert_eq!(m17, draw(PARAM_STREAM + 17));
    assert_ne!(m17, draw(17), "parameter and noise streams differ");

    let mut laws = std::collections::BTreeSet::new();
    for spec in &a {
        let v = spec.values.as_ref().unwrap();
        let m = v[0].as_float().unwrap();
        assert!(
            (-0.15..=0.15).contains(&m),
            "uniform inside its bounds: {m}"
        );
        let lag = v[1].as_float().unwrap();
        assert!(
            (0.0..=0.3).contains(&lag),
            "truncated normal inside its bounds: {lag}"
        );
        laws.insert(v[2].as_str().unwrap().to_owned());
    }
    assert_eq!(laws.len(), 2, "choice draws both options in 50 runs");
    let distinct: std::collections::BTreeSet<u64> = a
        .iter()
        .map(|s| s.values.as_ref().unwrap()[0].as_float().unwrap().to_bits())
        .collect();
    assert_eq!(distinct.len(), 50);
    // The run's scenario carries the sweep's seed as the noise seed.
    assert_eq!(s.scenario(&a[3], false).unwrap().sensor.seed, 7);
}

#[test]
fn uniform_draws_fill_their_interval() {
    let s = load(&mc(400));
    let m: Vec<f64> = (0..400)
        .map(|k| s.spec(k).values.unwrap()[0].as_float().unwrap())
        .collect();
    let mean = m.iter().sum::<f64>() / m.len() as f64;
    assert!(
        mean.abs() < 0.02,
        "mean of U(-0.15, 0.15) over 400 draws: {mean}"
    );
    assert!(m.iter().any(|&x| x < -0.13) && m.iter().any(|&x| x > 0.13));
}

#[test]
fn several_bases_share_each_sample_and_scale_their_keys() {
    let s = load(
        "[[bases]]\nlabel = \"pd\"\nscenario = \"short_pd.toml\"\n\
         [[bases]]\nlabel = \"manip\"\nscenario = \"short_robust.toml\"\n\
         [[param]]\nkey = \"thrusters.trigger\"\nvalues = [20.0, 40.0]\n\
         [[param]]\nname = \"K\"\nvalues = [1.0, 2.0]\n\
         set = [{ key = \"controller.kp\", base = \"pd\", scale = 580.0, power = 2 },\n\
                { key = \"controller.kd\", base = \"pd\", scale = 580.0 },\n\
                { key = \"controller.gains[0]\", base = \"manip\" }]\n",
    );
    assert_eq!(s.samples(), 4);
    assert_eq!(s.runs(), 8);
    let (pd, manip) = (s.spec(6), s.spec(7));
    assert_eq!((pd.sample, pd.base, manip.sample, manip.base), (3, 0, 3, 1));
    assert_eq!(pd.values, manip.values);
    let pd = s.scenario(&pd, true).unwrap();
    match pd.controller {
        oosim_scenario::config::ControllerConfig::PdOnOff(c) => {
            assert_eq!((c.kp, c.kd), (2320.0, 1160.0));
        }
        other => panic!("{other:?}"),
    }
    let manip = s.scenario(&manip, true).unwrap();
    match manip.controller {
        oosim_scenario::config::ControllerConfig::Backstepping(b) => assert_eq!(b.gains[0], 2.0),
        other => panic!("{other:?}"),
    }
    assert_eq!(manip.thrusters.trigger, 40.0);
}

#[test]
fn an_out_of_range_value_is_the_run_s_error_not_the_sweep_s() {
    let s = load("base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\nvalues = [40.0, -1.0]\n");
    assert!(s.scenario(&s.spec(0), false).is_ok());
    let e = s.scenario(&s.spec(1), false).unwrap_err();
    assert!(
        e.contains("`thrusters.trigger`") && e.contains("> 0"),
        "{e}"
    );
}

#[test]
fn emitted_scenario_text_loads_to_the_run_s_scenario() {
    let s = load(&mc(5));
    let spec = s.spec(2);
    let text = s.scenario_text(&spec, true).unwrap();
    assert!(text.starts_with("# run 2 of sweep"));
    let loaded = oosim_scenario::Scenario::from_toml_str(&text, "run_2.toml").unwrap();
    assert_eq!(loaded.scenario, s.scenario(&spec, true).unwrap());
}

fn invalid(text: &str) -> oosim_report::sweep::InvalidSweep {
    let dir = dir_with(&[("s.toml", text)]);
    match Sweep::from_path(&dir.join("s.toml")) {
        Err(oosim_report::sweep::SweepError::Invalid(e)) => *e,
        other => panic!("expected an invalid sweep, got {other:?}"),
    }
}

const MAX: u64 = oosim_report::sweep::MAX_RUNS;

#[test]
fn monte_carlo_plans_above_the_limit_are_refused_at_runs() {
    let mc = |runs: u64, bases: &str| {
        format!("runs = {runs}\n{bases}[[param]]\nkey = \"thrusters.trigger\"\nuniform = {{ low = 30.0, high = 40.0 }}\n")
    };
    let one = "base = \"short_robust.toml\"\n";
    assert_eq!(load(&mc(MAX, one)).runs(), MAX);
    for runs in [MAX + 1, 1_000_000_000_000, i64::MAX as u64] {
        let e = invalid(&mc(runs, one));
        assert_eq!((e.key.as_str(), e.line), ("runs", 1), "{e}");
        assert!(
            e.message.contains(&format!("more than the limit of {MAX}")),
            "{e}"
        );
    }
    // Two bases double the runs: half the draws plus one is too many.
    let two = "[[bases]]\nlabel = \"a\"\nscenario = \"short_robust.toml\"\n\
               [[bases]]\nlabel = \"b\"\nscenario = \"short_robust.toml\"\n";
    assert_eq!(load(&mc(MAX / 2, two)).runs(), MAX);
    assert_eq!(invalid(&mc(MAX / 2 + 1, two)).key, "runs");
}

#[test]
fn grid_plans_above_the_limit_are_refused_at_the_parameter_that_exceeds_it() {
    let range = |key: &str, count: u64| {
        format!(
            "[[param]]\nkey = \"{key}\"\nrange = {{ start = 1.0, stop = 2.0, count = {count} }}\n"
        )
    };
    let base = "base = \"short_robust.toml\"\n";
    // One range: its count alone, at the count.
    let e = invalid(&format!(
        "{base}{}",
        range("thrusters.trigger", 100_000_000_000)
    ));
    assert_eq!(e.key, "param[0].range.count", "{e}");
    // Four ranges of a million: the product passes the limit at the second, however many
    // values follow (no overflow either).
    let keys = [
        "thrusters.trigger",
        "thrusters.force",
        "controller.gains[0]",
        "controller.gains[1]",
    ];
    let text: String = std::iter::once(base.to_owned())
        .chain(keys.iter().map(|k| range(k, 1_000_000)))
        .collect();
    let e = invalid(&text);
    assert_eq!(e.key, "param[1]", "{e}");
    assert!(e.message.contains("1000000000000 runs"), "{e}");
    // Exactly the limit is a valid plan, loaded without computing its values.
    let text = format!(
        "{base}{}{}",
        range("thrusters.trigger", 10_000),
        range("thrusters.force", MAX / 10_000)
    );
    assert_eq!(load(&text).runs(), MAX);
}

#[test]
fn range_values_are_computed_on_demand_and_match_the_closed_form() {
    let s = load(
        "base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\n\
         range = { start = 30.0, stop = 40.0, count = 7 }\n",
    );
    let oosim_report::sweep::Domain::Range { start, stop, count } = s.params[0].domain else {
        panic!("{:?}", s.params[0].domain)
    };
    assert_eq!((start, stop, count), (30.0, 40.0, 7));
    for k in 0..7u64 {
        let v = s.spec(k).values.unwrap()[0].as_float().unwrap();
        let want = if k == 6 {
            40.0
        } else {
            30.0 + 10.0 * k as f64 / 6.0
        };
        assert_eq!(v, want, "run {k}");
    }
    // The last value is the stop exactly, even where the formula would round.
    let s = load(
        "base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\n\
         range = { start = 0.1, stop = 0.7, count = 3 }\n",
    );
    assert_eq!(s.spec(2).values.unwrap()[0].as_float(), Some(0.7));
}

#[test]
fn long_value_lists_are_checked_by_shape_and_distinct_shapes_are_bounded() {
    // A hundred thousand numbers are one shape: loaded at once.
    let many: Vec<String> = (0..100_000).map(|i| format!("{}.5", 30 + i % 10)).collect();
    let s = load(&format!(
        "base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\nvalues = [{}]\n",
        many.join(", ")
    ));
    assert_eq!(s.runs(), 100_000);
    // A bad shape anywhere in the list is still found at load.
    let mut mixed = many.clone();
    mixed[77_777] = "\"x\"".to_owned();
    let e = invalid(&format!(
        "base = \"short_robust.toml\"\n[[param]]\nkey = \"thrusters.trigger\"\nvalues = [{}]\n",
        mixed.join(", ")
    ));
    assert!(e.message.contains("thrusters.trigger"), "{e}");
    // More distinct strings than MAX_SHAPES: refused at the list.
    let n = oosim_report::sweep::MAX_SHAPES + 1;
    let strings: Vec<String> = (0..n).map(|i| format!("\"d{i}\"")).collect();
    let e = invalid(&format!(
        "base = \"short_robust.toml\"\n[[param]]\nkey = \"description\"\nvalues = [{}]\n",
        strings.join(", ")
    ));
    assert_eq!(e.key, "param[0].values", "{e}");
    assert!(
        e.message.contains(&format!("{n} values of distinct")),
        "{e}"
    );
}
