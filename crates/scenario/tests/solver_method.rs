//! `solver.method`: the three values load, a fourth is rejected at its key, every scenario
//! file's loop is affine (so `"exact"` validates on each), and the summary names the engine.

mod common;

use oosim_scenario::config::{Engine, Method, AUTO_CHOOSES_EXACT};
use oosim_scenario::run::{simulate, NullSink, RunOptions};
use oosim_scenario::{ErrorClass, Scenario};

const BASE: &str = "name = \"m\"\nduration = 2.0\n\n[reference]\nkind = \"hold\"\nposition = 0.5\n";

fn with_method(value: &str) -> String {
    format!("{BASE}\n[solver]\nmethod = {value}\n")
}

#[test]
fn the_three_methods_load_and_auto_is_the_default() {
    let s = Scenario::from_toml_str(BASE, "m.toml")
        .expect("loads")
        .scenario;
    assert_eq!(s.solver.method, Method::Auto);
    for (text, method) in [
        ("\"exact\"", Method::Exact),
        ("\"dp5\"", Method::Dp5),
        ("\"auto\"", Method::Auto),
    ] {
        let s = Scenario::from_toml_str(&with_method(text), "m.toml")
            .unwrap_or_else(|e| panic!("{text}: {e}"))
            .scenario;
        assert_eq!(s.solver.method, method);
    }
}

#[test]
fn an_unknown_method_is_rejected_at_its_key() {
    let e = Scenario::from_toml_str(&with_method("\"rk4\""), "m.toml").expect_err("rejected");
    assert_eq!(e.class(), ErrorClass::UnknownVariant);
    assert_eq!((e.line(), e.column()), (Some(9), Some(10)));
    assert_eq!(e.location().map(|l| l.path.as_str()), Some("solver.method"));
    let text = e.to_string();
    assert!(text.contains("rk4"), "{text}");
}

/// Every loop the builder assembles is affine, so `"exact"` validates on every scenario file;
/// none can be built today that is not (the plant, law and reference kinds are all affine
/// within a mode), so the rejection is checked on the dispatch itself.
#[test]
fn exact_validates_on_every_scenario_file_and_is_refused_for_a_loop_that_is_not_affine() {
    for path in common::scenario_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut doc: toml::Table = text.parse().unwrap();
        let solver = doc
            .entry("solver")
            .or_insert_with(|| toml::Value::Table(Default::default()));
        solver
            .as_table_mut()
            .unwrap()
            .insert("method".into(), toml::Value::String("exact".into()));
        let loaded = Scenario::from_toml_str(&toml::to_string(&doc).unwrap(), "x.toml")
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (model, _, _) =
            oosim_scenario::assemble::ClosedLoop::from_scenario(&loaded.scenario, 0).unwrap();
        assert_eq!(model.affine(), Ok(()), "{}", path.display());
    }
    assert!(Method::Exact.engine(false).is_err());
    assert_eq!(Method::Auto.engine(false), Ok(Engine::Dp5));
    assert_eq!(Method::Dp5.engine(true), Ok(Engine::Dp5));
    let auto = if AUTO_CHOOSES_EXACT {
        Engine::Exact
    } else {
        Engine::Dp5
    };
    assert_eq!(Method::Auto.engine(true), Ok(auto));
    assert_eq!(Method::Exact.engine(true), Ok(Engine::Exact));
}

#[test]
fn the_summary_names_the_engine() {
    for (text, want) in [
        ("\"dp5\"", "dp5"),
        ("\"auto\"", Method::Auto.engine(true).unwrap().name()),
        ("\"exact\"", "exact"),
    ] {
        let s = Scenario::from_toml_str(&with_method(text), "m.toml")
            .unwrap()
            .scenario;
        let r = simulate(&s, RunOptions::default(), &mut NullSink).unwrap();
        assert_eq!(r.summary.engine, want);
        let json = serde_json::to_value(&r.summary).unwrap();
        assert_eq!(json["engine"], want);
    }
}
