//! End to end: the paper report from every scenario under scenarios/paper, written to a
//! temporary directory, with every figure section and the claims table; self-contained (it
//! cites nothing outside the repository), no table without rows, and the backstepping body
//! error with exact masses stated as zero to rounding, not plotted or divided by.

mod paper_support;

use paper_support::{empty_tables, external_citations, y_tick_labels};

use std::path::Path;

use oosim_report::paper::paper;
use oosim_scenario::Scenario;

#[test]
fn paper_writes_both_reports_with_every_section() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    let scenarios: Vec<Scenario> = paths
        .iter()
        .map(|p| Scenario::from_path(p).unwrap().scenario)
        .collect();
    let count = std::sync::atomic::AtomicUsize::new(0);
    let report = paper(&scenarios, &|_| {
        count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(count.into_inner(), report.runs.len());
    assert!(report.failed.is_empty(), "{:?}", report.failed);
    let out = std::env::temp_dir().join(format!("oosim-paper-{}", std::process::id()));
    let [md, html] = report.document.write(&out).unwrap();
    let md = std::fs::read_to_string(md).unwrap();
    let html = std::fs::read_to_string(html).unwrap();
    for section in [
        "## The paper's claims, checked",
        "## Fig. 3: on-off PD response and its limit cycle",
        "## Figs. 5-6: trapezoidal velocity profile",
        "## Figs. 7-8: sinusoidal desired position",
        "## Figs. 9-10: the robustness case",
        "## Fig. 11: without (a, c) and with (b, d) manipulators",
        "## On-off PD against manipulators",
        "## Thrust laws",
        "## The PD baseline's limit cycle against the valve model",
    ] {
        assert!(md.contains(section), "report.md lacks {section}");
    }
    for fig in [
        "fig03", "fig05", "fig06", "fig07", "fig08", "fig09", "fig10", "fig11",
    ] {
        assert!(md.contains(&format!("figures/{fig}_a.svg")), "{fig}");
        assert!(out.join(format!("figures/{fig}_a.svg")).exists(), "{fig}");
        assert!(html.contains(&format!("<figure id=\"{fig}\">")), "{fig}");
    }
    assert!(out.join("figures/fig11_d.svg").exists());
    // The claims table: a verdict on every line, never without numbers.
    let claims: Vec<&str> = md
        .lines()
        .skip_while(|l| !l.starts_with("| claim |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert!(claims.len() >= 10, "{}", claims.len());
    for l in &claims {
        assert!(
            l.contains("**holds**") || l.contains("**partly**") || l.contains("**does not hold**"),
            "{l}"
        );
        assert!(l.chars().any(|c| c.is_ascii_digit()), "{l}");
    }
    // Nothing cited from outside the repository; no table printed without rows.
    for text in [&md, &html] {
        let found = external_citations(text);
        assert!(found.is_empty(), "{found:?}");
    }
    assert!(empty_tables(&md).is_empty(), "{:?}", empty_tables(&md));
    // Zero to rounding: the error claim gives no ratio to rounding noise ...
    let error_claim = claims
        .iter()
        .find(|l| l.contains("two orders") && l.contains("fig11bd"))
        .unwrap();
    assert!(error_claim.contains("zero to rounding"), "{error_claim}");
    assert!(!error_claim.contains("orders)"), "{error_claim}");
    // ... the comparison table neither ...
    let row = md
        .lines()
        .find(|l| l.starts_with("| max abs body error (m) |"))
        .unwrap();
    assert!(
        row.ends_with("| zero to rounding | unbounded (zero to rounding) |"),
        "{row}"
    );
    // ... and Fig. 11 (b) is drawn against the band, with distinct tick labels.
    let fig11b = std::fs::read_to_string(out.join("figures/fig11_b.svg")).unwrap();
    assert!(fig11b.contains("zero to rounding"));
    let ticks = y_tick_labels(&fig11b);
    let mut distinct = ticks.clone();
    distinct.sort();
    distinct.dedup();
    assert!(
        distinct.len() >= 3 && distinct.len() == ticks.len(),
        "{ticks:?}"
    );
    // Fig. 11 (a), a real error, is plotted as it is.
    let fig11a = std::fs::read_to_string(out.join("figures/fig11_a.svg")).unwrap();
    assert!(!fig11a.contains("zero to rounding"));
    // Self-contained: inline SVG, no scripts, no external resources.
    assert!(html.matches("<svg").count() >= 25);
    assert!(!html.contains("<script") && !html.contains("<link") && !html.contains("<img"));
    assert!(!html.contains("src=\"http"));
    std::fs::remove_dir_all(&out).unwrap();
}
