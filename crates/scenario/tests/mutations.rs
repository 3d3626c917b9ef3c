//! Mutated scenario files never make the loader panic, every rejection is a located
//! message naming the file, and every accepted file assembles and runs (briefly) without
//! panicking.

mod common;

use std::sync::atomic::{AtomicUsize, Ordering};

use oosim_hybrid::HybridModel;
use oosim_scenario::assemble::ClosedLoop;
use oosim_scenario::run::{simulate, NullSink, RunOptions};
use oosim_scenario::Scenario;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(Index),
    DuplicateLine(Index),
    /// Replace the digits of the n-th number by these, optionally flipping its sign.
    ChangeNumber(Index, String, bool),
    ReplaceValueByString(Index),
    InsertGarbage(Index, &'static str),
    Truncate(Index),
}

const GARBAGE: &[&str] = &[
    "[",
    "]",
    "\"",
    "=",
    "[[x]]",
    "{",
    "\n[plant]\n",
    "é",
    "\u{0}",
    "inf",
    "nan",
    "#",
    "1e999",
    ".",
    ",",
    "\t",
    "'''",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<Index>().prop_map(Mutation::DeleteLine),
        any::<Index>().prop_map(Mutation::DuplicateLine),
        (
            any::<Index>(),
            "[0-9]{0,4}(\\.[0-9]{0,3})?(e-?[0-9]{1,3})?",
            any::<bool>()
        )
            .prop_map(|(i, d, s)| Mutation::ChangeNumber(i, d, s)),
        any::<Index>().prop_map(Mutation::ReplaceValueByString),
        (any::<Index>(), prop::sample::select(GARBAGE))
            .prop_map(|(i, g)| Mutation::InsertGarbage(i, g)),
        any::<Index>().prop_map(Mutation::Truncate),
    ]
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(src: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = src.lines().collect();
    let join = |ls: Vec<&str>| ls.join("\n") + "\n";
    match m {
        Mutation::DeleteLine(i) => {
            let mut ls = lines.clone();
            ls.remove(i.index(ls.len()));
            join(ls)
        }
        Mutation::DuplicateLine(i) => {
            let mut ls = lines.clone();
            let k = i.index(ls.len());
            ls.insert(k, lines[k]);
            join(ls)
        }
        Mutation::ChangeNumber(i, digits, flip) => {
            let spans = number_spans(src);
            if spans.is_empty() {
                return src.to_owned();
            }
            let (a, b) = spans[i.index(spans.len())];
            let sign = if *flip { "-" } else { "" };
            format!("{}{sign}{digits}{}", &src[..a], &src[b..])
        }
        Mutation::ReplaceValueByString(i) => {
            let with_values: Vec<usize> = (0..lines.len())
                .filter(|&k| lines[k].contains('='))
                .collect();
            if with_values.is_empty() {
                return src.to_owned();
            }
            let k = with_values[i.index(with_values.len())];
            let mut ls: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
            let key = ls[k].split('=').next().unwrap().to_owned();
            ls[k] = format!("{key}= \"not a number\"");
            ls.join("\n") + "\n"
        }
        Mutation::InsertGarbage(i, g) => {
            let at = floor_boundary(src, i.index(src.len() + 1));
            format!("{}{g}{}", &src[..at], &src[at..])
        }
        Mutation::Truncate(i) => src[..floor_boundary(src, i.index(src.len() + 1))].to_owned(),
    }
}

/// Byte ranges of the numbers outside comments.
fn number_spans(src: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in src.split_inclusive('\n') {
        let code = line.split('#').next().unwrap();
        let bytes = code.as_bytes();
        let mut k = 0;
        while k < bytes.len() {
            let starts = bytes[k].is_ascii_digit()
                && (k == 0 || !(bytes[k - 1].is_ascii_alphanumeric() || bytes[k - 1] == b'_'));
            if starts {
                let a = k;
                while k < bytes.len()
                    && (bytes[k].is_ascii_alphanumeric() || b".-+".contains(&bytes[k]))
                {
                    k += 1;
                }
                out.push((offset + a, offset + k));
            } else {
                k += 1;
            }
        }
        offset += line.len();
    }
    out
}

/// Mutated files that loaded, so that the assembly and run checks are known to have run.
static ACCEPTED: AtomicUsize = AtomicUsize::new(0);

/// An accepted file assembles without panicking (or says why it cannot), and a short run of
/// it (at most a few thousand steps) ends without panicking: with the outcome in the summary.
fn check_accepted(scenario: &Scenario) -> Result<(), TestCaseError> {
    ACCEPTED.fetch_add(1, Ordering::Relaxed);
    match ClosedLoop::from_scenario(scenario, 0) {
        Ok((model, x, _mode)) => {
            prop_assert_eq!(x.len(), model.dim());
            prop_assert!(x.iter().all(|v| v.is_finite()), "initial state {:?}", x);
        }
        Err(e) => {
            prop_assert!(!e.to_string().trim().is_empty());
            return Ok(());
        }
    }
    // Bounded work: a few thousand steps and at most ~1e4 grid rows, whatever the mutated
    // duration (a valid file may ask for 1e9 rows).
    let mut short = scenario.clone();
    short.solver.max_steps = short.solver.max_steps.min(2_000);
    if short.output.step > 0.0 {
        short.output.step = short.output.step.max(short.duration / 1e4);
    }
    let result = simulate(&short, RunOptions::default(), &mut NullSink)
        .map_err(|e| TestCaseError::fail(format!("assembled once, not twice: {e}")))?;
    let s = &result.summary;
    prop_assert_eq!(s.status == "failed", result.failure.is_some());
    prop_assert_eq!(s.error.is_some(), result.failure.is_some());
    if let Some(e) = &s.error {
        prop_assert!(
            e.contains("t = ") && e.contains("Try:") || e.contains("integrator stopped"),
            "{}",
            e
        );
    }
    Ok(())
}

fn check(file_name: &str, src: &str) -> Result<(), TestCaseError> {
    let err = match Scenario::from_toml_str(src, file_name) {
        Ok(loaded) => return check_accepted(&loaded.scenario),
        Err(err) => err,
    };
    let text = err.to_string();
    prop_assert!(
        text.contains(file_name),
        "message does not name the file: {text}"
    );
    let invalid = err.invalid().expect("text input cannot fail to be read");
    prop_assert!(!invalid.message.trim().is_empty(), "empty message: {text}");
    let loc = &invalid.location;
    prop_assert!(loc.line >= 1 && loc.column >= 1);
    prop_assert!(
        loc.line <= src.lines().count().max(1) + 1,
        "line {} beyond the file",
        loc.line
    );
    prop_assert!(loc.span.start <= loc.span.end && loc.span.end <= src.len());
    let mut rendered = String::new();
    miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
        .render_report(&mut rendered, &err)
        .map_err(|e| TestCaseError::fail(format!("render failed: {e}")))?;
    prop_assert!(rendered.contains(file_name));
    Ok(())
}

#[test]
fn mutated_scenarios_never_panic_and_every_rejection_is_located() {
    let files = common::scenario_files();
    assert!(!files.is_empty());
    let mut rejected = 0usize;
    let mut total = 0usize;
    for path in files {
        let src = std::fs::read_to_string(&path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let mut runner = TestRunner::new(Config {
            cases: 256,
            failure_persistence: None,
            ..Config::default()
        });
        runner
            .run(&mutation(), |m| {
                let mutated = apply(&src, &m);
                check(&name, &mutated)
            })
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        // Deleting each line in turn: some deletions must be rejected (required keys) and
        // some accepted (comments, defaulted keys), so the property above is not vacuous.
        for k in 0..src.lines().count() {
            total += 1;
            let mut ls: Vec<&str> = src.lines().collect();
            ls.remove(k);
            if Scenario::from_toml_str(&(ls.join("\n") + "\n"), &name).is_err() {
                rejected += 1;
            }
        }
    }
    assert!(
        ACCEPTED.load(Ordering::Relaxed) > 100,
        "only {} mutated files were accepted, assembled and run",
        ACCEPTED.load(Ordering::Relaxed)
    );
    assert!(
        rejected > 0 && rejected < total,
        "deleting single lines rejected {rejected} of {total}"
    );
}

#[test]
fn replacing_any_value_by_a_string_is_rejected_as_a_wrong_type() {
    for path in common::scenario_files() {
        let src = std::fs::read_to_string(&path).unwrap();
        for (k, line) in src.lines().enumerate() {
            let code = line.split('#').next().unwrap();
            let Some((key, value)) = code.split_once('=') else {
                continue;
            };
            let key = key.trim();
            // `name` and `description` are strings; `kind`s and `thrust_law` are checked as
            // unknown values; an array written over several lines is not one line's value.
            if ["name", "description", "kind", "thrust_law"].contains(&key)
                || value.trim().starts_with('"')
                || value.trim() == "["
            {
                continue;
            }
            let mutated: Vec<String> = src
                .lines()
                .enumerate()
                .map(|(j, l)| {
                    if j == k {
                        format!("{key} = \"x\"")
                    } else {
                        l.to_owned()
                    }
                })
                .collect();
            let err = Scenario::from_toml_str(&mutated.join("\n"), "m.toml").expect_err(line);
            assert_eq!(
                err.class(),
                oosim_scenario::ErrorClass::WrongType,
                "{}: {line}: {err}",
                path.display()
            );
            assert_eq!(err.line(), Some(k + 1), "{}: {line}: {err}", path.display());
            assert!(
                err.path().unwrap().ends_with(key),
                "{}: {line}: {err}",
                path.display()
            );
        }
    }
}
