//! A report as data, rendered to Markdown (figures as SVG files beside it) and to one
//! self-contained HTML page (figures inline), written atomically.
//!
//! Text may use two inline marks, rendered in both formats: `` `code` `` and `**bold**`.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use crate::ReportError;

/// A table: header and rows of cells.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column titles.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column titles.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        Self {
            header: header.iter().map(|s| s.as_ref().to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn row<S: AsRef<str>>(&mut self, cells: &[S]) {
        self.rows
            .push(cells.iter().map(|s| s.as_ref().to_string()).collect());
    }
}

/// A figure: panels (SVG) under one caption.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem of its panels in Markdown (`fig05`: `figures/fig05_a.svg`, ...).
    pub id: String,
    /// Caption.
    pub caption: String,
    /// Panels as SVG documents.
    pub panels: Vec<String>,
}

/// An animated SVG, one file of its own: linked (and shown) from Markdown, inline in HTML.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// Its file under `figures/` (e.g. `slew_animation.svg`).
    pub file: String,
    /// Caption.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

/// One block of the document.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading of level 2 or 3.
    Heading(u8, String),
    /// A paragraph.
    Para(String),
    /// A bulleted list.
    List(Vec<String>),
    /// A table.
    Table(Table),
    /// A figure.
    Figure(Figure),
    /// An animation.
    Animation(Animation),
}

/// A whole report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Document {
    /// Title (level-1 heading).
    pub title: String,
    /// The blocks in order.
    pub blocks: Vec<Block>,
}

impl Document {
    /// A document with this title.
    pub fn new(title: &str) -> Self {
        Self {
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    /// Appends a level-2 heading.
    pub fn h2(&mut self, s: impl Into<String>) {
        self.blocks.push(Block::Heading(2, s.into()));
    }

    /// Appends a level-3 heading.
    pub fn h3(&mut self, s: impl Into<String>) {
        self.blocks.push(Block::Heading(3, s.into()));
    }

    /// Appends a paragraph.
    pub fn para(&mut self, s: impl Into<String>) {
        self.blocks.push(Block::Para(s.into()));
    }

    /// Appends a list.
    pub fn list(&mut self, items: Vec<String>) {
        self.blocks.push(Block::List(items));
    }

    /// Appends a table.
    pub fn table(&mut self, t: Table) {
        self.blocks.push(Block::Table(t));
    }

    /// Appends a figure.
    pub fn figure(&mut self, id: &str, caption: impl Into<String>, panels: Vec<String>) {
        self.blocks.push(Block::Figure(Figure {
            id: id.into(),
            caption: caption.into(),
            panels,
        }));
    }

    /// Appends an animation written to `figures/<file>`.
    pub fn animation(&mut self, file: &str, caption: impl Into<String>, svg: String) {
        self.blocks.push(Block::Animation(Animation {
            file: file.into(),
            caption: caption.into(),
            svg,
        }));
    }

    /// Markdown, with the figure files it links to (`figures/<id>_<letter>.svg`).
    pub fn to_markdown(&self) -> (String, Vec<(String, String)>) {
        let mut md = format!("# {}\n\n", self.title);
        let mut files = Vec::new();
        for b in &self.blocks {
            match b {
                Block::Heading(l, s) => {
                    let _ = write!(md, "{} {s}\n\n", "#".repeat(usize::from(*l)));
                }
                Block::Para(s) => {
                    let _ = write!(md, "{s}\n\n");
                }
                Block::List(items) => {
                    for i in items {
                        let _ = writeln!(md, "- {i}");
                    }
                    md.push('\n');
                }
                Block::Table(t) => {
                    let cell = |s: &str| s.replace('|', "\\|");
                    let _ = writeln!(
                        md,
                        "| {} |",
                        t.header
                            .iter()
                            .map(|h| cell(h))
                            .collect::<Vec<_>>()
                            .join(" | ")
                    );
                    let _ = writeln!(md, "|{}", "---|".repeat(t.header.len()));
                    for r in &t.rows {
                        let _ = writeln!(
                            md,
                            "| {} |",
                            r.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | ")
                        );
                    }
                    md.push('\n');
                }
                Block::Figure(f) => {
                    for (k, svg) in f.panels.iter().enumerate() {
                        let name = format!("figures/{}_{}.svg", f.id, panel_letter(k));
                        let _ = writeln!(md, "![{} ({})]({name})", f.id, panel_letter(k));
                        files.push((name, svg.clone()));
                    }
                    let _ = write!(md, "\n*{}*\n\n", f.caption);
                }
                Block::Animation(a) => {
                    let name = format!("figures/{}", a.file);
                    let _ = writeln!(md, "[![{}]({name})]({name})", a.file);
                    let _ = write!(md, "\n*{}*\n\n", a.caption);
                    files.push((name, a.svg.clone()));
                }
            }
        }
        (md, files)
    }

    /// One HTML page, figures inline, no scripts, no external resources.
    pub fn to_html(&self) -> String {
        let mut h =
            String::from("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n");
        let _ = write!(
            h,
            "<title>{}</title>\n<style>{CSS}</style></head><body>\n",
            escape(&self.title)
        );
        let _ = writeln!(h, "<h1>{}</h1>", inline(&self.title));
        for b in &self.blocks {
            match b {
                Block::Heading(l, s) => {
                    let _ = writeln!(h, "<h{l} id=\"{}\">{}</h{l}>", anchor(s), inline(s));
                }
                Block::Para(s) => {
                    let _ = writeln!(h, "<p>{}</p>", inline(s));
                }
                Block::List(items) => {
                    h.push_str("<ul>\n");
                    for i in items {
                        let _ = writeln!(h, "<li>{}</li>", inline(i));
                    }
                    h.push_str("</ul>\n");
                }
                Block::Table(t) => {
                    h.push_str("<table>\n<tr>");
                    for c in &t.header {
                        let _ = write!(h, "<th>{}</th>", inline(c));
                    }
                    h.push_str("</tr>\n");
                    for r in &t.rows {
                        h.push_str("<tr>");
                        for c in r {
                            let _ = write!(h, "<td>{}</td>", inline(c));
                        }
                        h.push_str("</tr>\n");
                    }
                    h.push_str("</table>\n");
                }
                Block::Figure(f) => {
                    let _ = writeln!(h, "<figure id=\"{}\"><div class=\"panels\">", escape(&f.id));
                    for svg in &f.panels {
                        let _ = writeln!(h, "<div class=\"panel\">{}</div>", strip_xml_decl(svg));
                    }
                    let _ = writeln!(
                        h,
                        "</div><figcaption>{}</figcaption></figure>",
                        inline(&f.caption)
                    );
                }
                Block::Animation(a) => {
                    let _ = writeln!(
                        h,
                        "<figure class=\"animation\"><div class=\"panel\">{}</div><figcaption>{}</figcaption></figure>",
                        strip_xml_decl(&a.svg),
                        inline(&a.caption)
                    );
                }
            }
        }
        h.push_str("</body></html>\n");
        h
    }

    /// Writes `dir/report.md`, `dir/report.html` and `dir/figures/*.svg`, each to a temporary
    /// name first and then renamed, so a reader never sees half a file. Returns the two
    /// report paths.
    pub fn write(&self, dir: &Path) -> Result<[PathBuf; 2], ReportError> {
        let (md, files) = self.to_markdown();
        let figures = dir.join("figures");
        fs::create_dir_all(&figures).map_err(|source| ReportError::Io {
            path: figures.clone(),
            source,
        })?;
        for (name, svg) in &files {
            write_atomic(&dir.join(name), svg)?;
        }
        let md_path = dir.join("report.md");
        let html_path = dir.join("report.html");
        write_atomic(&md_path, &md)?;
        write_atomic(&html_path, &self.to_html())?;
        Ok([md_path, html_path])
    }
}

/// Writes `text` to `path` through `path.tmp` and a rename. On failure the temporary file is
/// removed and `path` is left as it was.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), ReportError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let written = fs::write(&tmp, text).and_then(|()| fs::rename(&tmp, path));
    written.map_err(|source| {
        // Best effort: the error reported is the write's, not the clean-up's.
        let _ = fs::remove_file(&tmp);
        ReportError::Io {
            path: path.to_path_buf(),
            source,
        }
    })
}

const CSS: &str = "body{font-family:sans-serif;max-width:1340px;margin:1em auto;padding:0 1em;color:#222;line-height:1.4}\
table{border-collapse:collapse;margin:0.6em 0;font-size:0.9em}th,td{border:1px solid #bbb;padding:3px 7px;text-align:left;vertical-align:top}\
th{background:#eee}code{background:#f3f3f3;padding:0 2px}figure{margin:1em 0}.panels{display:flex;flex-wrap:wrap;gap:6px}\
.panel svg{display:block}figcaption{font-style:italic;margin-top:0.3em}h2{border-bottom:1px solid #ccc;margin-top:1.6em}";

fn panel_letter(k: usize) -> char {
    (b'a' + (k % 26) as u8) as char
}

fn anchor(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect()
}

fn strip_xml_decl(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    }
}

/// HTML-escapes `&`, `<`, `>` and `"`.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escapes, then renders `` `code` `` and `**bold**`.
fn inline(s: &str) -> String {
    let e = escape(s);
    let mut out = String::new();
    for (i, part) in e.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            for (j, p) in part.split("**").enumerate() {
                if j % 2 == 1 {
                    let _ = write!(out, "<b>{p}</b>");
                } else {
                    out.push_str(p);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_html_carry_the_same_content() {
        let mut d = Document::new("R");
        d.h2("Claims");
        d.para("ratio `x` is **big** & <ok>");
        let mut t = Table::new(&["a", "b"]);
        t.row(&["1|2", "3"]);
        d.table(t);
        d.figure("fig", "cap", vec!["<svg a/>".into(), "<svg b/>".into()]);
        let (md, files) = d.to_markdown();
        assert!(md.contains("## Claims") && md.contains("| 1\\|2 | 3 |"));
        assert!(md.contains("![fig (b)](figures/fig_b.svg)"));
        assert_eq!(files.len(), 2);
        let h = d.to_html();
        assert!(h.contains("<code>x</code> is <b>big</b> &amp; &lt;ok&gt;"));
        assert!(h.contains("<svg a/>") && h.contains("<td>1|2</td>"));
        assert!(!h.contains("<script"));
    }

    #[test]
    fn writes_atomically_into_a_directory() {
        let dir = std::env::temp_dir().join(format!("oosim-doc-{}", std::process::id()));
        let mut d = Document::new("R");
        d.figure("f", "c", vec!["<svg/>".into()]);
        let [md, html] = d.write(&dir).unwrap();
        assert!(md.exists() && html.exists() && dir.join("figures/f_a.svg").exists());
        assert!(!dir.join("report.md.tmp").exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    /// Regression: a failed rename (the target is a directory) used to leave `NAME.tmp` behind.
    #[test]
    fn a_failed_atomic_write_leaves_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("oosim-doc-fail-{}", std::process::id()));
        let target = dir.join("report.md");
        fs::create_dir_all(target.join("occupied")).unwrap();
        let err = write_atomic(&target, "text").unwrap_err();
        assert!(matches!(err, ReportError::Io { ref path, .. } if path == &target));
        assert!(!dir.join("report.md.tmp").exists());
        assert!(target.join("occupied").is_dir());
        fs::remove_dir_all(&dir).unwrap();
    }
}
