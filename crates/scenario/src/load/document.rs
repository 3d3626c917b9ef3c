//! The parsed scenario file with its spans: finding the node at a key path, the key path at
//! a span, and building located errors and warnings there.

use std::ops::Range;
use std::sync::Arc;

use serde::Deserialize;
use toml::de::{DeTable, DeValue, ValueDeserializer};
use toml::Spanned;

use super::{format_path, parse_path, Seg};
use crate::config::{
    BacksteppingConfig, FreeFlyersConfig, HoldConfig, PdOnOffConfig, RigidBodyConfig, SineConfig,
    TrapezoidConfig, WaypointsConfig,
};
use crate::diagnostic::{ErrorClass, InvalidScenario, Location, Warning};
use crate::validate::{Finding, WarningFinding};

/// The parsed file with its spans.
pub(crate) struct Document<'a> {
    pub(super) src: &'a str,
    pub(super) arc: Arc<str>,
    pub(super) file: &'a str,
    pub(super) root: Spanned<DeTable<'a>>,
}

/// A node of the spanned tree: the key's span (none for array elements) and the value.
pub(super) struct Node<'d, 'a> {
    pub(super) key_span: Option<Range<usize>>,
    pub(super) value: &'d Spanned<DeValue<'a>>,
}

impl<'a> Document<'a> {
    pub(super) fn deserializer(&self) -> ValueDeserializer<'a> {
        let span = self.root.span();
        ValueDeserializer::from(Spanned::new(
            span,
            DeValue::Table(self.root.get_ref().clone()),
        ))
    }

    /// The node at `path`, if the file has it.
    pub(super) fn node<'d>(&'d self, path: &[Seg]) -> Option<Node<'d, 'a>> {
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
    pub(super) fn key_location(&self, segs: &[Seg]) -> Option<Location> {
        let node = self.node(segs)?;
        let span = node.key_span.unwrap_or_else(|| node.value.span());
        Some(Location::new(self.src, format_path(segs), span))
    }

    /// The deepest key path whose key or value span contains `span`, and whether it was the
    /// key that contained it.
    pub(super) fn path_at(&self, span: &Range<usize>) -> Vec<Seg> {
        if span.is_empty() && span.start == 0 {
            return Vec::new();
        }
        let mut best: Option<(usize, Vec<Seg>)> = None;
        let mut path = Vec::new();
        walk_table(self.root.get_ref(), span, &mut path, &mut best);
        best.map(|(_, p)| p).unwrap_or_default()
    }

    pub(super) fn is_table(&self, segs: &[Seg]) -> bool {
        segs.is_empty()
            || self
                .node(segs)
                .is_some_and(|n| matches!(n.value.get_ref(), DeValue::Table(_)))
    }

    /// Re-deserializes a tagged section (`plant`, `controller`, `reference`) as the struct of
    /// its `kind`: serde buffers internally tagged enums, which loses the spans inside them.
    pub(super) fn refine_tagged(&self, section: &[Seg]) -> Option<toml::de::Error> {
        self.tagged_as_struct(section)?.err()
    }

    /// A tagged section deserialized as the struct of its `kind` (without the buffering of
    /// the enum) and serialized back: the value tree the schema makes of it, or serde's error.
    pub(super) fn tagged_as_struct(
        &self,
        section: &[Seg],
    ) -> Option<Result<toml::Table, toml::de::Error>> {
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
        fn probe<'de, T: Deserialize<'de> + serde::Serialize>(
            de: ValueDeserializer<'de>,
        ) -> Option<Result<toml::Table, toml::de::Error>> {
            match T::deserialize(de) {
                Ok(v) => toml::Table::try_from(&v).ok().map(Ok),
                Err(e) => Some(Err(e)),
            }
        }
        match (name.as_str(), kind.as_str()) {
            ("plant", "free_flyers") => probe::<FreeFlyersConfig>(de),
            ("plant", "rigid_body") => probe::<RigidBodyConfig>(de),
            ("controller", "backstepping") => probe::<BacksteppingConfig>(de),
            ("controller", "pd_on_off") => probe::<PdOnOffConfig>(de),
            ("reference", "trapezoid") => probe::<TrapezoidConfig>(de),
            ("reference", "sine") => probe::<SineConfig>(de),
            ("reference", "hold") => probe::<HoldConfig>(de),
            ("reference", "waypoints") => probe::<WaypointsConfig>(de),
            _ => None,
        }
    }

    /// The first array with `len` elements directly in the table at `table`.
    pub(super) fn array_of_len(&self, table: &[Seg], len: usize) -> Option<Vec<Seg>> {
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

    pub(super) fn kind_of(&self, section: &[Seg]) -> Option<String> {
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

    pub(super) fn error(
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

    pub(super) fn finding_error(&self, f: Finding) -> InvalidScenario {
        let location = self.value_location(&f.path);
        self.error(f.class, location, f.message, f.found, f.allowed)
    }

    pub(super) fn finding_warning(&self, f: WarningFinding) -> Warning {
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
