//! Errors before the schema: text that is not UTF-8, and text that is not TOML.

use std::sync::Arc;

use crate::diagnostic::{ErrorClass, InvalidScenario, Location};

/// A TOML parse error at the parser's span, with the key path of its line; a duplicate key
/// or `[table]` header is named, with the line that first defined it.
pub(super) fn syntax_error(
    src: &str,
    arc: &Arc<str>,
    file: &str,
    e: &toml::de::Error,
) -> InvalidScenario {
    let span = e.span().unwrap_or(0..0);
    let path = syntax_path(src, span.start);
    let location = Location::new(src, path, span);
    let message = e.message().trim().to_owned();
    let message = match duplicate(src, &location, &message) {
        Some(m) => m,
        None if location.path.is_empty() => format!("invalid TOML: {message}"),
        None => format!("invalid TOML at `{}`: {message}", location.path),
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

/// The header text of a `[table]` or `[[array]]` line, if `line` is one.
pub(super) fn header_of(line: &str) -> Option<&str> {
    let l = line.trim();
    let inner = l.strip_prefix("[[").or_else(|| l.strip_prefix('['))?;
    let end = inner.find(']')?;
    let name = inner[..end].trim();
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-. \"'".contains(c);
    (!name.is_empty() && name.chars().all(plain)).then_some(name)
}

/// The message of a duplicate key or `[table]` header, naming it and the line that first
/// defined it (best effort: the first earlier line with the same header, or with the same key
/// in the same table).
fn duplicate(src: &str, at: &Location, message: &str) -> Option<String> {
    if !message.starts_with("duplicate key") {
        return None;
    }
    let lines: Vec<&str> = src.lines().collect();
    let here = lines.get(at.line - 1)?;
    if let Some(header) = header_of(here) {
        let first = lines[..at.line - 1]
            .iter()
            .position(|l| header_of(l) == Some(header));
        let note = first.map_or(String::new(), |i| format!(" (first on line {})", i + 1));
        return Some(format!(
            "invalid TOML: duplicate table `[{header}]`: the table is defined twice{note}; merge the two into one"
        ));
    }
    let key = here.split_once('=')?.0.trim();
    let mut table = String::new();
    let mut first = None;
    for (i, l) in lines[..at.line - 1].iter().enumerate() {
        if let Some(h) = header_of(l) {
            table = h.to_owned();
        } else if l.split_once('=').is_some_and(|(k, _)| k.trim() == key) {
            let path = if table.is_empty() {
                key.to_owned()
            } else {
                format!("{table}.{key}")
            };
            if path == at.path {
                first = Some(i + 1);
            }
        }
    }
    let note = first.map_or(String::new(), |n| format!(" (first on line {n})"));
    Some(format!(
        "invalid TOML: duplicate key `{}`: the key is given twice{note}",
        at.path
    ))
}

/// The error of an input that is not UTF-8, at its first invalid byte (line and column in
/// the text with invalid sequences shown as U+FFFD).
pub(super) fn utf8_error(fault: &crate::read::Utf8Fault, file: &str) -> InvalidScenario {
    let arc: Arc<str> = Arc::from(fault.lossy.as_str());
    let end = fault.lossy[fault.offset..]
        .chars()
        .next()
        .map_or(fault.offset, |c| fault.offset + c.len_utf8());
    let path = syntax_path(&fault.lossy, fault.offset);
    let location = Location::new(&fault.lossy, path, fault.offset..end);
    let at = if location.path.is_empty() {
        String::new()
    } else {
        format!(" in `{}`", location.path)
    };
    let message = format!(
        "invalid UTF-8{at} at byte {}: a TOML file is UTF-8 text (the bad bytes are shown as U+FFFD)",
        fault.offset
    );
    InvalidScenario::new(
        ErrorClass::Syntax,
        file,
        &arc,
        location,
        message,
        "bytes that are not UTF-8".to_owned(),
        "UTF-8 text".to_owned(),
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
    if let Some(header) = header_of(line) {
        return header.to_owned();
    }
    match (table.is_empty(), key) {
        (true, Some(k)) => k.to_owned(),
        (false, Some(k)) => format!("{table}.{k}"),
        (_, None) => table,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn syntax_path_names_table_and_key() {
        let src = "name = 1\n[thrusters]\nforce = 50.0.0\n";
        assert_eq!(
            syntax_path(src, src.find("50.0.0").unwrap()),
            "thrusters.force"
        );
        assert_eq!(syntax_path(src, 3), "name");
        assert_eq!(
            syntax_path(src, src.find("thrusters").unwrap()),
            "thrusters"
        );
    }

    #[test]
    fn headers_are_read_from_table_and_array_lines() {
        assert_eq!(header_of("[thrusters]"), Some("thrusters"));
        assert_eq!(header_of("  [[ param ]] # x"), Some("param"));
        assert_eq!(header_of("force = 1"), None);
        assert_eq!(header_of("[1, 2]"), None);
    }
}
