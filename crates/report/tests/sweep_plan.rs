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
