//! Dotted key paths into a TOML value tree: `thrusters.trigger`, `controller.gains[0]`.

use std::fmt;

use toml::{Table, Value};

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A key of a table.
    Key(String),
    /// An index into an array (0-based).
    Index(usize),
}

/// A parsed dotted key path such as `controller.gains[0]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyPath {
    segments: Vec<Segment>,
}

/// Why a key path cannot be parsed or applied.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct PathError {
    /// What is wrong, naming the path.
    pub message: String,
    /// What is allowed there (keys of the table, index range), if known.
    pub allowed: String,
    /// The closest allowed key, for a typo.
    pub suggestion: Option<String>,
}

impl PathError {
    fn new(message: String) -> Self {
        Self {
            message,
            allowed: String::new(),
            suggestion: None,
        }
    }
}

impl KeyPath {
    /// Parses `a.b[1].c`: keys are `[A-Za-z0-9_-]+`, each optionally followed by `[i]`.
    pub fn parse(text: &str) -> Result<Self, PathError> {
        let bad = |why: &str| {
            let mut e = PathError::new(format!("bad key path `{text}`: {why}"));
            e.allowed = "keys separated by `.`, each optionally followed by `[index]`, e.g. \
                         `controller.gains[0]`"
                .to_owned();
            e
        };
        if text.is_empty() {
            return Err(bad("empty"));
        }
        let mut segments = Vec::new();
        for part in text.split('.') {
            let (key, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if key.is_empty()
                || !key
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return Err(bad("every part needs a key of letters, digits, `_` or `-`"));
            }
            segments.push(Segment::Key(key.to_owned()));
            while !rest.is_empty() {
                let close = rest
                    .find(']')
                    .filter(|_| rest.starts_with('['))
                    .ok_or_else(|| bad("an index is written `[0]`"))?;
                let index = rest[1..close]
                    .parse()
                    .map_err(|_| bad("an index is a non-negative integer"))?;
                segments.push(Segment::Index(index));
                rest = &rest[close + 1..];
            }
        }
        Ok(Self { segments })
    }

    /// The segments, first to last.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The value at this path, if the tree has it.
    pub fn get<'t>(&self, root: &'t Table) -> Option<&'t Value> {
        let (Segment::Key(first), rest) = self.segments.split_first()? else {
            return None;
        };
        let mut v = root.get(first)?;
        for seg in rest {
            v = match (seg, v) {
                (Segment::Key(k), Value::Table(t)) => t.get(k)?,
                (Segment::Index(i), Value::Array(a)) => a.get(*i)?,
                _ => return None,
            };
        }
        Some(v)
    }

    /// Sets the value at this path. Every segment but the last must exist; the last may be a
    /// new key of an existing table (the scenario loader then decides whether that key is
    /// valid). An index must be inside its array. A float replaces an integer-free slot as
    /// is; an integer written where the tree holds a float becomes that float (TOML `40` for
    /// `40.0`).
    pub fn set(&self, root: &mut Table, value: Value) -> Result<(), PathError> {
        let mut table = root;
        let n = self.segments.len();
        let mut i = 0;
        // Walk tables while the segments are keys.
        loop {
            let Segment::Key(k) = &self.segments[i] else {
                unreachable!("a path starts with a key and a key follows every table");
            };
            let last = i + 1 == n;
            if last {
                let value = coerce(table.get(k), value);
                table.insert(k.clone(), value);
                return Ok(());
            }
            if !table.contains_key(k) {
                return Err(self.missing(i, table.keys().map(String::as_str).collect()));
            }
            let slot = table.get_mut(k).expect("checked above");
            match (&self.segments[i + 1], slot) {
                (Segment::Key(_), Value::Table(t)) => {
                    table = t;
                    i += 1;
                }
                (Segment::Index(_), Value::Array(a)) => {
                    return self.set_in_array(a, i + 1, value);
                }
                (_, other) => {
                    return Err(PathError::new(format!(
                        "`{}` is {}, so `{self}` does not exist",
                        self.prefix(i + 1),
                        describe(other)
                    )))
                }
            }
        }
    }

    fn set_in_array(
        &self,
        mut a: &mut Vec<Value>,
        mut i: usize,
        value: Value,
    ) -> Result<(), PathError> {
        loop {
            let Segment::Index(idx) = self.segments[i] else {
                return Err(PathError::new(format!(
                    "`{}` is an array, so `{self}` does not exist",
                    self.prefix(i)
                )));
            };
            let len = a.len();
            if idx >= len {
                let mut e = PathError::new(format!(
                    "`{}` has {len} element{}, so index {idx} in `{self}` does not exist",
                    self.prefix(i),
                    if len == 1 { "" } else { "s" }
                ));
                e.allowed = if len == 0 {
                    "no index".to_owned()
                } else {
                    format!("indices 0 to {}", len - 1)
                };
                return Err(e);
            }
            let slot = &mut a[idx];
            if i + 1 == self.segments.len() {
                let value = coerce(Some(slot), value);
                *slot = value;
                return Ok(());
            }
            match (&self.segments[i + 1], slot) {
                (Segment::Index(_), Value::Array(inner)) => {
                    a = inner;
                    i += 1;
                }
                (Segment::Key(_), Value::Table(t)) => {
                    let rest = KeyPath {
                        segments: self.segments[i + 1..].to_vec(),
                    };
                    return rest.set(t, value).map_err(|mut e| {
                        e.message = format!("in `{self}`: {}", e.message);
                        e
                    });
                }
                (_, other) => {
                    return Err(PathError::new(format!(
                        "`{}` is {}, so `{self}` does not exist",
                        self.prefix(i + 1),
                        describe(other)
                    )))
                }
            }
        }
    }

    fn missing(&self, i: usize, keys: Vec<&str>) -> PathError {
        let Segment::Key(k) = &self.segments[i] else {
            unreachable!("called for keys only");
        };
        let mut e = PathError::new(format!(
            "the scenario has no table `{}` (in `{self}`)",
            self.prefix(i + 1)
        ));
        let mut allowed = keys.clone();
        allowed.sort_unstable();
        e.allowed = format!("one of: {}", allowed.join(", "));
        e.suggestion = oosim_scenario::closest(k, keys).map(|s| {
            let mut p = self.prefix(i);
            if !p.is_empty() {
                p.push('.');
            }
            p + s
        });
        e
    }

    /// The first `n` segments as text.
    fn prefix(&self, n: usize) -> String {
        KeyPath {
            segments: self.segments[..n].to_vec(),
        }
        .to_string()
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, seg) in self.segments.iter().enumerate() {
            match seg {
                Segment::Key(k) if i == 0 => write!(f, "{k}")?,
                Segment::Key(k) => write!(f, ".{k}")?,
                Segment::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// An integer written for a slot that holds a float becomes a float.
fn coerce(old: Option<&Value>, new: Value) -> Value {
    match (old, new) {
        (Some(Value::Float(_)), Value::Integer(i)) => Value::Float(i as f64),
        (_, v) => v,
    }
}

/// "a table", "a number", ... for messages.
pub(crate) fn describe(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a datetime",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_display_round_trip() {
        for p in [
            "thrusters.trigger",
            "controller.gains[0]",
            "a.b[1][2].c",
            "x",
        ] {
            assert_eq!(KeyPath::parse(p).unwrap().to_string(), p);
        }
        for bad in ["", "a..b", "a[", "a[x]", "[0]", "a.b[1]c", "a b"] {
            assert!(KeyPath::parse(bad).is_err(), "{bad}");
        }
    }
}
