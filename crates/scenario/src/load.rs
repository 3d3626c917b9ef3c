//! Reading a scenario: TOML parse, serde deserialization, validation, and the translation of
//! every failure into an [`InvalidScenario`] that points at the offending key.
//!
//! The document is parsed once into a spanned tree ([`toml::de::DeTable`]); serde errors and
//! semantic findings name a key path, and the tree gives that path's span.

use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

use serde::Deserialize;
use toml::de::{DeTable, DeValue, ValueDeserializer};
use toml::Spanned;

use crate::config::{
    BacksteppingConfig, FreeFlyersConfig, HoldConfig, PdOnOffConfig, RigidBodyConfig, Scenario,
    SineConfig, TrapezoidConfig,
};
use crate::diagnostic::{closest, ErrorClass, InvalidScenario, Location, ScenarioError, Warning};
use crate::validate::{self, Finding, WarningFinding};

/// A scenario that passed validation, with the warnings it raised.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The validated scenario.
    pub scenario: Scenario,
    /// Questionable settings that do not stop the run, in the order they were found.
    pub warnings: Vec<Warning>,
}

impl Scenario {
    /// Reads, parses and validates the scenario file at `path`.
    pub fn from_path(path: &Path) -> Result<Loaded, ScenarioError> {
        let src = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml_str(&src, &path.display().to_string())
    }

    /// Parses and validates the scenario text `src`; `file_name` names it in diagnostics.
    pub fn from_toml_str(src: &str, file_name: &str) -> Result<Loaded, ScenarioError> {
        let arc: Arc<str> = Arc::from(src);
        let root = match DeTable::parse(src) {
            Ok(root) => root,
            Err(e) => return Err(syntax_error(src, &arc, file_name, &e).into()),
        };
        let doc = Document {
            src,
            arc: Arc::clone(&arc),
            file: file_name,
            root,
        };
        let scenario = match Scenario::deserialize(doc.deserializer()) {
            Ok(s) => s,
            Err(e) => return Err(doc.serde_error(&e).into()),
        };
        let report = validate::check(&scenario);
        let mut errors = report.errors.into_iter().map(|f| doc.finding_error(f));
        if let Some(first) = errors.next() {
            return Err(first.with_related(errors.collect()).into());
        }
        let warnings = report
            .warnings
            .into_iter()
            .map(|f| doc.finding_warning(f))
            .collect();
        Ok(Loaded { scenario, warnings })
    }
}

/// One step of a key path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

/// Parses `a.b[1].c` into segments (keys of the schema never contain `.` or `[`).
pub(crate) fn parse_path(path: &str) -> Vec<Seg> {
    let mut segs = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let mut pieces = part.split('[');
        if let Some(key) = pieces.next().filter(|k| !k.is_empty()) {
            segs.push(Seg::Key(key.to_owned()));
        }
        for idx in pieces {
            if let Ok(i) = idx.trim_end_matches(']').parse() {
                segs.push(Seg::Index(i));
            }
        }
    }
    segs
}

/// Formats segments as a dotted path with `[i]` indices.
pub(crate) fn format_path(segs: &[Seg]) -> String {
    let mut out = String::new();
    for seg in segs {
        match seg {
            Seg::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// The parsed file with its spans.
pub(crate) struct Document<'a> {
    src: &'a str,
    arc: Arc<str>,
    file: &'a str,
    root: Spanned<DeTable<'a>>,
}

/// A node of the spanned tree: the key's span (none for array elements) and the value.
struct Node<'d, 'a> {
    key_span: Option<Range<usize>>,
    value: &'d Spanned<DeValue<'a>>,
}

impl<'a> Document<'a> {
    fn deserializer(&self) -> ValueDeserializer<'a> {
        let span = self.root.span();
        ValueDeserializer::from(Spanned::new(
            span,
            DeValue::Table(self.root.get_ref().clone()),
        ))
    }

    /// The node at `path`, if the file has it.
    fn node<'d>(&'d self, path: &[Seg]) -> Option<Node<'d, 'a>> {
        let (first, rest) = path.split_first()?;
        let Seg::Key(k) = first else { return None };
        let (key, value) = self
            .root
            .get_ref()
            .iter()
            .find(|(key, _)| key.get_ref() == k)?;
        let mut node = Node {
            key_span: Some(key.span()),
            value,
        };
        for seg in rest {
            node = match (seg, node.value.get_ref()) {
                (Seg::Key(k), DeValue::Table(t)) => {
                    let (key, value) = t.iter().find(|(key, _)| key.get_ref() == k)?;
                    Node {
                        key_span: Some(key.span()),
                        value,
                    }
                }
                (Seg::Index(i), DeValue::Array(a)) => Node {
                    key_span: None,
                    value: a.get(*i)?,
                },
                _ => return None,
            };
        }
        Some(node)
    }

    /// The location of the value at `path`; for a key the file does not write, the closest
    /// written ancestor (a table header), or the start of the file.
    pub(crate) fn value_location(&self, path: &str) -> Location {
        let segs = parse_path(path);
        for n in (1..=segs.len()).rev() {
            if let Some(node) = self.node(&segs[..n]) {
                return Location::new(self.src, path, node.value.span());
            }
        }
        Location::new(self.src, path, 0..0)
    }

    /// The location of the key at `path` (its value's, for array elements).
    fn key_location(&self, segs: &[Seg]) -> Option<Location> {
        let node = self.node(segs)?;
        let span = node.key_span.unwrap_or_else(|| node.value.span());
        Some(Location::new(self.src, format_path(segs), span))
    }

    /// The deepest key path whose key or value span contains `span`, and whether it was the
    /// key that contained it.
    fn path_at(&self, span: &Range<usize>) -> Vec<Seg> {
        if span.is_empty() && span.start == 0 {
            return Vec::new();
        }
        let mut best: Option<(usize, Vec<Seg>)> = None;
        let mut path = Vec::new();
        walk_table(self.root.get_ref(), span, &mut path, &mut best);
        best.map(|(_, p)| p).unwrap_or_default()
    }

    fn is_table(&self, segs: &[Seg]) -> bool {
        segs.is_empty()
            || self
                .node(segs)
                .is_some_and(|n| matches!(n.value.get_ref(), DeValue::Table(_)))
    }

    /// Re-deserializes a tagged section (`plant`, `controller`, `reference`) as the struct of
    /// its `kind`: serde buffers internally tagged enums, which loses the spans inside them.
    fn refine_tagged(&self, section: &[Seg]) -> Option<toml::de::Error> {
        let [Seg::Key(name)] = section else {
            return None;
        };
        let node = self.node(section)?;
        let DeValue::Table(table) = node.value.get_ref() else {
            return None;
        };
        let kind = table
            .iter()
            .find(|(k, _)| k.get_ref() == "kind")?
            .1
            .get_ref()
            .as_str()?
            .to_owned();
        let rest: DeTable<'a> = table
            .iter()
            .filter(|(k, _)| k.get_ref() != "kind")
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        let de = ValueDeserializer::from(Spanned::new(node.value.span(), DeValue::Table(rest)));
        fn probe<'de, T: Deserialize<'de>>(de: ValueDeserializer<'de>) -> Option<toml::de::Error> {
            T::deserialize(de).err()
        }
        match (name.as_str(), kind.as_str()) {
            ("plant", "free_flyers") => probe::<FreeFlyersConfig>(de),
            ("plant", "rigid_body") => probe::<RigidBodyConfig>(de),
            ("controller", "backstepping") => probe::<BacksteppingConfig>(de),
            ("controller", "pd_on_off") => probe::<PdOnOffConfig>(de),
            ("reference", "trapezoid") => probe::<TrapezoidConfig>(de),
            ("reference", "sine") => probe::<SineConfig>(de),
            ("reference", "hold") => probe::<HoldConfig>(de),
            _ => None,
        }
    }

    /// The first array with `len` elements directly in the table at `table`.
    fn array_of_len(&self, table: &[Seg], len: usize) -> Option<Vec<Seg>> {
        let entries: Vec<(String, &Spanned<DeValue<'a>>)> = if table.is_empty() {
            self.root
                .get_ref()
                .iter()
                .map(|(k, v)| (k.get_ref().to_string(), v))
                .collect()
        } else {
            let DeValue::Table(t) = self.node(table)?.value.get_ref() else {
                return None;
            };
            t.iter()
                .map(|(k, v)| (k.get_ref().to_string(), v))
                .collect()
        };
        let (key, _) = entries
            .into_iter()
            .find(|(_, v)| v.get_ref().as_array().is_some_and(|a| a.len() == len))?;
        let mut path = table.to_vec();
        path.push(Seg::Key(key));
        Some(path)
    }

    fn kind_of(&self, section: &[Seg]) -> Option<String> {
        let [Seg::Key(_)] = section else { return None };
        let DeValue::Table(t) = self.node(section)?.value.get_ref() else {
            return None;
        };
        Some(
            t.iter()
                .find(|(k, _)| k.get_ref() == "kind")?
                .1
                .get_ref()
                .as_str()?
                .to_owned(),
        )
    }

    fn error(
        &self,
        class: ErrorClass,
        location: Location,
        message: String,
        found: String,
        allowed: String,
    ) -> InvalidScenario {
        InvalidScenario::new(
            class, self.file, &self.arc, location, message, found, allowed,
        )
    }

    /// Translates a serde error into an error at the key it is about.
    fn serde_error(&self, err: &toml::de::Error) -> InvalidScenario {
        let mut message = err.message().to_owned();
        let mut span = err.span().unwrap_or(0..0);
        let mut at = self.path_at(&span);
        if self.is_table(&at) && !message.contains("`kind`") {
            if let Some(refined) = self.refine_tagged(&at) {
                message = refined.message().to_owned();
                span = refined.span().unwrap_or(span);
                at = self.path_at(&span);
            }
        }
        let kind_note = self
            .kind_of(&at[..at.len().min(1)])
            .map(|k| format!(" for kind = \"{k}\""))
            .unwrap_or_default();
        let section = |segs: &[Seg]| {
            if segs.is_empty() {
                "the top level of the file".to_owned()
            } else {
                format!("[{}]", format_path(segs))
            }
        };

        if let Some(rest) = message.strip_prefix("unknown field ") {
            let (word, expected) = split_quoted(rest);
            let mut path = at.clone();
            if path.last() != Some(&Seg::Key(word.clone())) {
                path.push(Seg::Key(word.clone()));
            }
            let location = self
                .key_location(&path)
                .unwrap_or_else(|| Location::new(self.src, format_path(&path), span));
            let candidates = quoted_words(&expected);
            let suggestion =
                closest(&word, candidates.iter().map(String::as_str)).map(str::to_owned);
            let container = section(&path[..path.len() - 1]);
            let msg = format!("unknown key `{}` in {container}{kind_note}", location.path);
            return self
                .error(
                    ErrorClass::UnknownKey,
                    location,
                    msg,
                    format!("`{word}`"),
                    one_of(&candidates),
                )
                .with_suggestion(suggestion);
        }
        if let Some(rest) = message.strip_prefix("unknown variant ") {
            let (word, expected) = split_quoted(rest);
            let location = Location::new(self.src, format_path(&at), span);
            let candidates = quoted_words(&expected);
            let suggestion =
                closest(&word, candidates.iter().map(String::as_str)).map(str::to_owned);
            let msg = format!("unknown value \"{word}\" for `{}`", location.path);
            return self
                .error(
                    ErrorClass::UnknownVariant,
                    location,
                    msg,
                    format!("\"{word}\""),
                    one_of(&candidates),
                )
                .with_suggestion(suggestion);
        }
        if let Some(rest) = message.strip_prefix("missing field ") {
            let (word, _) = split_quoted(rest);
            let mut container = at.clone();
            while !self.is_table(&container) {
                container.pop();
            }
            let mut path = container.clone();
            path.push(Seg::Key(word.clone()));
            let location = Location::new(self.src, format_path(&path), span);
            let msg = format!(
                "missing required key `{}` in {}{kind_note}",
                location.path,
                section(&container)
            );
            let allowed = format!("add `{word} = ...` to {}", section(&container));
            return self.error(
                ErrorClass::MissingKey,
                location,
                msg,
                "nothing".to_owned(),
                allowed,
            );
        }
        if let Some(rest) = message.strip_prefix("invalid length ") {
            let found: usize = leading_number(rest).unwrap_or(0);
            let expected = rest
                .split_once("expected ")
                .and_then(|(_, e)| leading_number(e.trim_start_matches("an array of length ")));
            // Serde reports a too-long array at the enclosing table: find the array there.
            let at = if self.is_table(&at) {
                self.array_of_len(&at, found).unwrap_or(at)
            } else {
                at
            };
            let location = Location::new(
                self.src,
                format_path(&at),
                self.node(&at).map_or(span, |n| n.value.span()),
            );
            let expected = expected.map_or_else(
                || "a different number of elements".to_owned(),
                |m| format!("exactly {m}"),
            );
            let msg = format!(
                "`{}` has {}, expected {expected}",
                location.path,
                elements(found)
            );
            return self.error(
                ErrorClass::WrongLength,
                location,
                msg,
                elements(found),
                format!("{expected} elements"),
            );
        }
        let location = Location::new(self.src, format_path(&at), span);
        if let Some(rest) = message
            .strip_prefix("invalid type: ")
            .or_else(|| message.strip_prefix("invalid value: "))
        {
            let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, ""));
            let expected = humanize_expected(expected);
            let msg = format!(
                "`{}` has the wrong type: expected {expected}, found {found}",
                location.path
            );
            return self.error(
                ErrorClass::WrongType,
                location,
                msg,
                found.to_owned(),
                expected,
            );
        }
        let msg = if location.path.is_empty() {
            message.clone()
        } else {
            format!("`{}`: {message}", location.path)
        };
        self.error(
            ErrorClass::WrongType,
            location,
            msg,
            String::new(),
            String::new(),
        )
    }

    fn finding_error(&self, f: Finding) -> InvalidScenario {
        let location = self.value_location(&f.path);
        self.error(f.class, location, f.message, f.found, f.allowed)
    }

    fn finding_warning(&self, f: WarningFinding) -> Warning {
        let location = self.value_location(&f.path);
        Warning::new(f.class, self.file, &self.arc, location, f.message)
    }
}

fn walk_table(
    t: &DeTable<'_>,
    span: &Range<usize>,
    path: &mut Vec<Seg>,
    best: &mut Option<(usize, Vec<Seg>)>,
) {
    for (k, v) in t.iter() {
        path.push(Seg::Key(k.get_ref().to_string()));
        consider(&k.span(), span, path, best);
        walk_value(v, span, path, best);
        path.pop();
    }
}

fn walk_value(
    v: &Spanned<DeValue<'_>>,
    span: &Range<usize>,
    path: &mut Vec<Seg>,
    best: &mut Option<(usize, Vec<Seg>)>,
) {
    consider(&v.span(), span, path, best);
    match v.get_ref() {
        DeValue::Table(t) => walk_table(t, span, path, best),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                walk_value(e, span, path, best);
                path.pop();
            }
        }
        _ => {}
    }
}

fn consider(
    candidate: &Range<usize>,
    span: &Range<usize>,
    path: &[Seg],
    best: &mut Option<(usize, Vec<Seg>)>,
) {
    if candidate.start <= span.start && span.end <= candidate.end {
        let len = candidate.end - candidate.start;
        if best
            .as_ref()
            .is_none_or(|(l, p)| len < *l || (len == *l && path.len() > p.len()))
        {
            *best = Some((len, path.to_vec()));
        }
    }
}

fn leading_number(s: &str) -> Option<usize> {
    s.chars()
        .take_while(char::is_ascii_digit)
        .collect::<String>()
        .parse()
        .ok()
}

fn elements(n: usize) -> String {
    if n == 1 {
        "1 element".to_owned()
    } else {
        format!("{n} elements")
    }
}

/// Splits "`word`, rest" into the word and the rest.
fn split_quoted(s: &str) -> (String, String) {
    let mut parts = s.splitn(3, '`');
    let _ = parts.next();
    let word = parts.next().unwrap_or("").to_owned();
    (word, parts.next().unwrap_or("").to_owned())
}

/// The backtick-quoted words of serde's "expected one of `a`, `b`".
fn quoted_words(s: &str) -> Vec<String> {
    s.split('`').skip(1).step_by(2).map(str::to_owned).collect()
}

fn one_of(words: &[String]) -> String {
    match words {
        [] => "no keys here".to_owned(),
        [w] => format!("`{w}`"),
        _ => format!(
            "one of {}",
            words
                .iter()
                .map(|w| format!("`{w}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn humanize_expected(e: &str) -> String {
    match e {
        "f64" | "f32" => "a number".to_owned(),
        "u64" | "u32" | "usize" => "a non-negative integer".to_owned(),
        "i64" | "i32" => "an integer".to_owned(),
        "a string" | "string" => "a string".to_owned(),
        "an array of length 2" | "an array of length 3" => format!("{e} of numbers"),
        other => other.to_owned(),
    }
}

fn syntax_error(src: &str, arc: &Arc<str>, file: &str, e: &toml::de::Error) -> InvalidScenario {
    let span = e.span().unwrap_or(0..0);
    let path = syntax_path(src, span.start);
    let location = Location::new(src, path, span);
    let message = e.message().trim().to_owned();
    let message = if location.path.is_empty() {
        format!("invalid TOML: {message}")
    } else {
        format!("invalid TOML at `{}`: {message}", location.path)
    };
    let found = src
        .get(location.span.clone())
        .filter(|s| !s.is_empty())
        .map(|s| format!("`{s}`"))
        .unwrap_or_default();
    InvalidScenario::new(
        ErrorClass::Syntax,
        file,
        arc,
        location,
        message,
        found,
        "TOML 1.0 (https://toml.io)".to_owned(),
    )
}

/// Best-effort key path of a syntax error: the last `[table]` header before it and the key
/// of its line, if the line starts with one.
fn syntax_path(src: &str, offset: usize) -> String {
    let offset = offset.min(src.len());
    let mut table = String::new();
    let line_start = src[..offset].rfind('\n').map_or(0, |i| i + 1);
    for line in src[..line_start].lines() {
        let l = line.trim();
        if l.starts_with('[') {
            table = l
                .trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .to_owned();
        }
    }
    let line = src[line_start..].lines().next().unwrap_or("").trim();
    let key = line.split_once('=').map(|(k, _)| k.trim()).filter(|k| {
        !k.is_empty()
            && k.chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
    });
    match (table.is_empty(), key) {
        (_, None) if line.starts_with('[') => String::new(),
        (true, Some(k)) => k.to_owned(),
        (false, Some(k)) => format!("{table}.{k}"),
        (_, None) => table,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_round_trip() {
        for p in [
            "name",
            "thrusters.trigger",
            "controller.gains[1]",
            "a.b[2][0].c",
        ] {
            assert_eq!(format_path(&parse_path(p)), p);
        }
        assert_eq!(
            parse_path("controller.gains[1]"),
            vec![
                Seg::Key("controller".into()),
                Seg::Key("gains".into()),
                Seg::Index(1)
            ]
        );
    }

    #[test]
    fn serde_expected_lists_are_split() {
        assert_eq!(quoted_words("expected `a` or `b`"), vec!["a", "b"]);
        assert_eq!(
            quoted_words("expected one of `x`, `y`, `z`"),
            vec!["x", "y", "z"]
        );
        assert_eq!(
            split_quoted("`trigerr`, expected `a`"),
            ("trigerr".to_owned(), ", expected `a`".to_owned())
        );
    }

    #[test]
    fn syntax_path_names_table_and_key() {
        let src = "name = 1\n[thrusters]\nforce = 50.0.0\n";
        assert_eq!(
            syntax_path(src, src.find("50.0.0").unwrap()),
            "thrusters.force"
        );
        assert_eq!(syntax_path(src, 3), "name");
    }
}
