//! `oosim compare`'s document: a scenario keeps its colour in every panel, also where other
//! runs are left out of a panel, and an empty description leaves no "()" in the caption.

mod sweep_support;

use oosim_report::compare::{compare, labelled};
use oosim_scenario::Scenario;
use sweep_support::{SHORT_PD, SHORT_ROBUST};

/// The first two Okabe-Ito colours of the line plots.
const BLUE: &str = "#0072b2";
const ORANGE: &str = "#d55e00";

fn strokes(svg: &str) -> Vec<String> {
    svg.to_ascii_lowercase()
        .split("<polyline")
        .skip(1)
        .filter_map(|p| {
            let at = p.find("stroke=\"")? + 8;
            Some(p[at..at + 7].to_owned())
        })
        .collect()
}

#[test]
fn a_scenario_keeps_its_colour_in_every_panel() {
    let load = |text: &str, name: &str| Scenario::from_toml_str(text, name).unwrap().scenario;
    let pd = load(SHORT_PD, "short_pd.toml");
    let m = load(SHORT_ROBUST, "short_robust.toml");
    let report = compare(&[pd, m], &|_| {}).unwrap();
    let (md, files) = report.document.to_markdown();
    let svg = |suffix: &str| -> &str {
        &files
            .iter()
            .find(|(name, _)| name.ends_with(suffix))
            .unwrap_or_else(|| {
                panic!(
                    "{suffix}: {:?}",
                    files.iter().map(|f| &f.0).collect::<Vec<_>>()
                )
            })
            .1
    };
    // (a) both runs: the PD run (first argument) blue, the manipulators orange.
    let a = strokes(svg("compare_a.svg"));
    assert!(
        a.iter().any(|c| c == BLUE) && a.iter().any(|c| c == ORANGE),
        "{a:?}"
    );
    // (b), (c) distances: only the manipulator run, still orange, never blue.
    for panel in ["compare_b.svg", "compare_c.svg"] {
        let s = strokes(svg(panel));
        assert!(s.iter().any(|c| c == ORANGE), "{panel}: {s:?}");
        assert!(!s.iter().any(|c| c == BLUE), "{panel}: {s:?}");
    }
    // Neither scenario has a description: no empty parentheses.
    assert!(md.contains("`short_pd`; `short_robust`"), "{md}");
    assert!(!md.contains("()"), "{md}");
}

#[test]
fn an_empty_description_leaves_the_label_alone() {
    assert_eq!(labelled("a", ""), "`a`");
    assert_eq!(labelled("a", "  "), "`a`");
    assert_eq!(labelled("a", "the trapezoid"), "`a` (the trapezoid)");
}
