//! Checks shared by the paper-report tests: citations from outside the repository, tables
//! without rows, an SVG's y tick labels.
#![allow(dead_code)]

/// The strings a self-contained report must not contain: references to the project's notes
/// outside the repository and to the text that asked for the work. Spelled in pieces so that
/// a search of the sources for them finds real citations only.
pub const EXTERNAL: [&str; 4] = [
    concat!("shared", "/"),
    concat!("MODEL", ".md"),
    concat!("DESIGN", ".md"),
    concat!("the ", "issue"),
];

/// Which of [`EXTERNAL`] occur in `text`.
pub fn external_citations(text: &str) -> Vec<&'static str> {
    EXTERNAL
        .iter()
        .copied()
        .filter(|s| text.contains(s))
        .collect()
}

/// The header lines of Markdown tables that have no row under their separator.
pub fn empty_tables(md: &str) -> Vec<String> {
    let lines: Vec<&str> = md.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let is_header = l.starts_with('|')
            && lines.get(i + 1).is_some_and(|n| n.starts_with("|---"))
            && (i == 0 || !lines[i - 1].starts_with('|'));
        if is_header && !lines.get(i + 2).is_some_and(|n| n.starts_with('|')) {
            out.push((*l).to_owned());
        }
    }
    out
}

/// The y-axis tick labels of a plotters SVG: texts right-aligned at the left axis
/// (`text-anchor="end"`).
pub fn y_tick_labels(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter(|t| t.contains("text-anchor=\"end\""))
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..t.find("</text>")?];
            Some(body.trim().to_owned())
        })
        .collect()
}
