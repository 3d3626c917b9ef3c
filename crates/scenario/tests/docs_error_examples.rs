//! The error examples of `docs/errors*.md` are the loader's output: every example headline
//! `STEM.toml:LINE:COLUMN: message` in a `text` block (plain, or after the `×` of the
//! graphical form) whose `STEM.toml` is a fixture of `tests/fixtures/bad/` is, to the letter,
//! what loading that fixture displays, and the first `help:` line after it in the block is
//! that error's help. Examples of files that are not fixtures (built from other files, or
//! shown with placeholders) are not checked here.

mod common;

use miette::Diagnostic;
use oosim_scenario::Scenario;

/// An example error in the docs.
#[derive(Debug)]
struct Example {
    /// `docs/<file>:<line>` of the headline.
    at: String,
    /// The fixture's file stem.
    stem: String,
    /// The headline after `STEM.toml`: `:LINE:COLUMN: message`.
    rest: String,
    /// The text after `help: ` of the first help line under the headline, if any.
    help: Option<String>,
}

/// The docs that show scenario errors.
fn error_docs() -> Vec<std::path::PathBuf> {
    let dir = common::workspace_root().join("docs");
    let mut docs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.starts_with("errors") && name.ends_with(".md")
        })
        .collect();
    docs.sort();
    docs
}

/// `(stem, rest)` of a headline `STEM.toml:...` (after an optional `×`), or `None`.
fn headline(line: &str) -> Option<(&str, &str)> {
    let line = line.trim_start();
    let line = line.strip_prefix("× ").unwrap_or(line);
    let (stem, rest) = line.split_once(".toml:")?;
    let plain = !stem.is_empty() && stem.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    let located = rest.split(':').take(2).all(|n| n.parse::<usize>().is_ok());
    (plain && located).then_some((stem, rest))
}

/// Every example of the error docs whose file is a fixture in `fixtures`.
fn examples(fixtures: &std::path::Path) -> Vec<Example> {
    let mut out: Vec<Example> = Vec::new();
    for doc in error_docs() {
        let text = std::fs::read_to_string(&doc).unwrap();
        let name = doc.file_name().unwrap().to_string_lossy().into_owned();
        let mut in_text = false;
        // The example whose help line is still to come, as an index into `out`.
        let mut open: Option<usize> = None;
        for (i, line) in text.lines().enumerate() {
            if line.starts_with("```") {
                in_text = !in_text && line.trim() == "```text";
                open = None;
                continue;
            }
            if !in_text {
                continue;
            }
            if let Some(help) = line.trim_start().strip_prefix("help: ") {
                if let Some(k) = open.take() {
                    out[k].help = Some(help.to_owned());
                }
            } else if let Some((stem, rest)) = headline(line) {
                open = None;
                if fixtures.join(format!("{stem}.toml")).is_file() {
                    open = Some(out.len());
                    out.push(Example {
                        at: format!("docs/{name}:{}", i + 1),
                        stem: stem.to_owned(),
                        rest: rest.to_owned(),
                        help: None,
                    });
                }
            }
        }
    }
    out
}

#[test]
fn the_error_docs_show_what_the_loader_says_for_each_fixture() {
    let fixtures = common::workspace_root().join("tests/fixtures/bad");
    let examples = examples(&fixtures);
    // Most fixtures are shown (57 headlines when this test was written): a parser that finds
    // none must not pass.
    assert!(
        examples.len() >= 50,
        "only {} examples found",
        examples.len()
    );
    let mut failures = Vec::new();
    for ex in &examples {
        let file = fixtures.join(format!("{}.toml", ex.stem));
        let Err(err) = Scenario::from_path(&file) else {
            failures.push(format!("{}: {} loads", ex.at, ex.stem));
            continue;
        };
        let got = err.to_string();
        let want = format!("{}:{}", file.display(), ex.rest);
        if got != want {
            failures.push(format!(
                "{}: the docs say\n    {}.toml:{}\n  the loader says\n    {}",
                ex.at,
                ex.stem,
                ex.rest,
                got.replacen(&file.display().to_string(), &format!("{}.toml", ex.stem), 1)
            ));
        }
        let got_help = err.help().map(|h| h.to_string());
        if ex.help.is_some() && got_help != ex.help {
            failures.push(format!(
                "{}: help in the docs {:?}, from the loader {got_help:?}",
                ex.at, ex.help
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
