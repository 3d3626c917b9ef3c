//! `oosim paper --scenarios DIR` with only some of the paper's scenarios: the report names
//! DIR wherever it names the scenarios' directory, and a study whose runs are absent says why
//! instead of printing a table header with no rows.

mod paper_support;

use std::path::Path;

use oosim_report::paper::paper_from;
use oosim_scenario::Scenario;
use paper_support::{empty_tables, external_citations, EXTERNAL};

#[test]
fn the_report_names_the_given_directory_and_prints_no_empty_table() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper");
    let dir = std::env::temp_dir().join(format!("oosim-my-scenarios-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // Only the PD trapezoid: no backstepping runs, so no thrust-law comparison.
    let name = "fig11ac_pd_trapezoid.toml";
    std::fs::copy(src.join(name), dir.join(name)).unwrap();
    let s = Scenario::from_path(&dir.join(name)).unwrap().scenario;
    let report = paper_from(&dir, &[s], &|_| {}).unwrap();
    let (md, _) = report.document.to_markdown();
    let shown = format!("`{}/`", dir.display());
    assert!(md.contains(&format!("scenarios under {shown}")), "{md}");
    assert!(!md.contains("scenarios/paper"), "{md}");
    assert!(
        md.contains(&format!(
            "Not run: {shown} has neither `fig05_06_trapezoid` nor `fig07_08_sine`"
        )),
        "{md}"
    );
    assert!(md.contains(&format!(
        "Not run: {shown} has no scenario named `fig03_pd_limit_cycle`"
    )));
    assert!(empty_tables(&md).is_empty(), "{:?}", empty_tables(&md));
    assert!(
        external_citations(&md).is_empty(),
        "{:?}",
        external_citations(&md)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_empty_table_check_finds_a_header_without_rows() {
    let md = "text\n\n| a | b |\n|---|---|\n\nmore\n\n| c |\n|---|\n| 1 |\n";
    assert_eq!(empty_tables(md), vec!["| a | b |".to_owned()]);
    let cited = format!("see {}{}", EXTERNAL[0], EXTERNAL[1]);
    assert_eq!(external_citations(&cited), EXTERNAL[..2].to_vec());
    assert!(external_citations("see docs/model.md").is_empty());
}
