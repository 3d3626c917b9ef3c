//! Writing the sweep report's blocks as Markdown (plots as files under `plots/`) and as one
//! self-contained HTML page (plots inline).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::super::meta::SweepMeta;
use super::super::rows::RunsTable;
use super::{build, Data};

/// A piece of the report.
pub(super) enum Block {
    /// A heading of level 1-3.
    H(u8, String),
    /// A paragraph.
    P(String),
    /// A table: header, rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A plot: file stem, SVG (empty: left out).
    Svg(String, String),
}

/// Writes `dir/report.md`, `dir/plots/*.svg` and `dir/report.html` from `dir/sweep.json` and
/// `dir/runs.csv`; returns the path of the HTML file.
pub fn write_report(dir: &Path) -> Result<PathBuf, String> {
    let _lock = oosim_scenario::run::claim(dir, crate::sweep::exec::SWEEP_LAYOUT)
        .map_err(|e| e.to_string())?;
    let meta = SweepMeta::read(dir)?;
    let table = RunsTable::read(&dir.join("runs.csv"))?;
    let blocks = build(&Data {
        meta: &meta,
        t: &table,
    });
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| format!("{}: {e}", plots.display()))?;
    let mut md = String::new();
    let mut html = String::from(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>sweep report</title>\n<style>\
         body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}\
         table{border-collapse:collapse;margin:1em 0;font-size:90%}\
         td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}\
         th{background:#eee}code,pre{background:#f6f6f6}\
         .plots svg{display:inline-block;margin:4px}</style></head><body>\n",
    );
    let mut in_plots = false;
    for b in &blocks {
        let is_svg = matches!(b, Block::Svg(..));
        if in_plots && !is_svg {
            html.push_str("</div>\n");
            in_plots = false;
        }
        match b {
            Block::H(l, t) => {
                let _ = writeln!(md, "{} {t}\n", "#".repeat(usize::from(*l)));
                let _ = writeln!(html, "<h{l}>{}</h{l}>", inline_code(&esc(t)));
            }
            Block::P(t) => {
                let _ = writeln!(md, "{t}\n");
                let _ = writeln!(html, "<p>{}</p>", inline_code(&esc(t)));
            }
            Block::Table(h, rows) => {
                let cell = |s: &str| s.replace('|', "\\|");
                let _ = writeln!(
                    md,
                    "| {} |",
                    h.iter().map(|s| cell(s)).collect::<Vec<_>>().join(" | ")
                );
                let _ = writeln!(md, "|{}", "---|".repeat(h.len()));
                for r in rows {
                    let _ = writeln!(
                        md,
                        "| {} |",
                        r.iter().map(|s| cell(s)).collect::<Vec<_>>().join(" | ")
                    );
                }
                md.push('\n');
                html.push_str("<table><tr>");
                for c in h {
                    let _ = write!(html, "<th>{}</th>", esc(c));
                }
                html.push_str("</tr>\n");
                for r in rows {
                    html.push_str("<tr>");
                    for c in r {
                        let _ = write!(html, "<td>{}</td>", inline_code(&esc(c)));
                    }
                    html.push_str("</tr>\n");
                }
                html.push_str("</table>\n");
            }
            Block::Svg(name, svg) => {
                if svg.is_empty() {
                    continue;
                }
                let file = plots.join(format!("{name}.svg"));
                crate::sweep::write_atomic(&file, svg.as_bytes())
                    .map_err(|e| format!("{}: {e}", file.display()))?;
                let _ = writeln!(md, "![{name}](plots/{name}.svg)\n");
                if !in_plots {
                    html.push_str("<div class=\"plots\">\n");
                    in_plots = true;
                }
                // Drop the XML declaration: the SVG is inline.
                let body = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
                html.push_str(body);
                html.push('\n');
            }
        }
    }
    if in_plots {
        html.push_str("</div>\n");
    }
    html.push_str("</body></html>\n");
    super::super::write_atomic(&dir.join("report.md"), md.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    let html_path = dir.join("report.html");
    super::super::write_atomic(&html_path, html.as_bytes())
        .map_err(|e| format!("{}: {e}", html_path.display()))?;
    Ok(html_path)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `code` spans to `<code>`.
fn inline_code(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            out.push_str(part);
        }
    }
    out
}
