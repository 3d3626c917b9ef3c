//! Translating a serde error of the scenario schema into an error at the key it is about,
//! in the loader's words: unknown keys and values with the closest valid one, missing keys,
//! wrong lengths and types.

use super::document::Document;
use super::{format_path, Seg};
use crate::diagnostic::{closest, ErrorClass, InvalidScenario, Location};

impl Document<'_> {
    /// Translates a serde error into an error at the key it is about.
    pub(super) fn serde_error(&self, err: &toml::de::Error) -> InvalidScenario {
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
            // Serde reports a too-long array in a tagged section at the section: the section
            // deserialized as its kind's struct says which array it is.
            if self.is_table(&at) {
                if let Some(e) = self.tagged_shape(&at) {
                    return e;
                }
            }
            // Otherwise, find an array of that length in the enclosing table.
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
