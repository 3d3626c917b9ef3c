//! The file's shape against the schema's. serde reads a struct from an array (its fields in
//! order, the missing ones defaulted) and stops reading a fixed-length array once it has its
//! elements, ignoring any further ones, of any type. Both are mistakes of the file: a section
//! must be a table, and an array must have exactly the elements it means.
//!
//! Two checks, both generic over the schema: before deserialization, every key that the schema
//! holds as a table (the serialized default scenario says which) must be a table in the file;
//! after it, the file's tree is walked beside the serialized scenario, and every array must
//! have the length, every table the shape, of its counterpart.

use toml::de::{DeTable, DeValue};
use toml::{Spanned, Table, Value};

use super::document::Document;
use super::{format_path, Seg};
use crate::config::{HoldConfig, ReferenceConfig, Scenario};
use crate::diagnostic::{ErrorClass, InvalidScenario, Location};

/// The top-level keys the schema holds as tables (`plant`, `thrusters`, ...), from the
/// serialized default scenario, so that a new section is covered without a list to update.
pub(crate) fn schema_sections() -> Vec<String> {
    let s = Scenario {
        name: "x".to_owned(),
        duration: 1.0,
        description: String::new(),
        plant: Default::default(),
        thrusters: Default::default(),
        controller: Default::default(),
        sensor: Default::default(),
        manipulators: Default::default(),
        reference: ReferenceConfig::Hold(HoldConfig { position: 0.0 }),
        initial: Default::default(),
        solver: Default::default(),
        output: Default::default(),
    };
    Table::try_from(&s)
        .map(|t| {
            t.into_iter()
                .filter(|(_, v)| v.is_table())
                .map(|(k, _)| k)
                .collect()
        })
        .unwrap_or_default()
}

fn describe(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a datetime",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

impl Document<'_> {
    fn not_a_table(&self, path: &[Seg], value: &Spanned<DeValue<'_>>) -> InvalidScenario {
        let p = format_path(path);
        let found = describe(value.get_ref());
        let how = if path.len() == 1 {
            format!("a `[{p}]` section or `{p} = {{ key = value, ... }}`")
        } else {
            "`{ key = value, ... }`".to_owned()
        };
        let message = format!(
            "`{p}` must be a table ({how}), found {found}: its keys are named, not positional"
        );
        let location = Location::new(self.src, p, value.span());
        self.error(
            ErrorClass::WrongType,
            location,
            message,
            found.to_owned(),
            "a table".to_owned(),
        )
    }

    /// Before deserialization: every schema section the file writes is a table.
    pub(super) fn sections_are_tables(&self) -> Option<InvalidScenario> {
        let sections = schema_sections();
        self.root.get_ref().iter().find_map(|(k, v)| {
            let key = k.get_ref();
            (sections.iter().any(|s| s == key) && !matches!(v.get_ref(), DeValue::Table(_)))
                .then(|| self.not_a_table(&[Seg::Key(key.to_string())], v))
        })
    }

    /// After deserialization: the file's tree has the shape of the scenario it produced.
    pub(super) fn shape_matches(&self, scenario: &Scenario) -> Option<InvalidScenario> {
        let out = Table::try_from(scenario).ok()?;
        let mut path = Vec::new();
        self.compare_table(self.root.get_ref(), &out, &mut path)
    }

    /// The shape mismatch inside a tagged section (an array longer than its meaning), found
    /// by deserializing the section as the struct of its `kind`.
    pub(super) fn tagged_shape(&self, section: &[Seg]) -> Option<InvalidScenario> {
        let Ok(schema) = self.tagged_as_struct(section)? else {
            return None;
        };
        let DeValue::Table(file) = self.node(section)?.value.get_ref() else {
            return None;
        };
        let mut path = section.to_vec();
        self.compare_table(file, &schema, &mut path)
    }

    fn compare_table(
        &self,
        file: &DeTable<'_>,
        schema: &Table,
        path: &mut Vec<Seg>,
    ) -> Option<InvalidScenario> {
        for (k, v) in file.iter() {
            let Some(s) = schema.get(k.get_ref().as_ref()) else {
                continue;
            };
            path.push(Seg::Key(k.get_ref().to_string()));
            let found = self.compare_value(v, s, path);
            path.pop();
            if found.is_some() {
                return found;
            }
        }
        None
    }

    fn compare_value(
        &self,
        file: &Spanned<DeValue<'_>>,
        schema: &Value,
        path: &mut Vec<Seg>,
    ) -> Option<InvalidScenario> {
        match (file.get_ref(), schema) {
            (DeValue::Table(t), Value::Table(s)) => self.compare_table(t, s, path),
            (DeValue::Table(_), _) | (DeValue::Array(_), Value::Table(_)) => {
                Some(self.not_a_table(path, file))
            }
            (DeValue::Array(a), Value::Array(s)) if a.len() != s.len() => {
                let p = format_path(path);
                let message = format!(
                    "`{p}` has {}, expected exactly {}: every element has a meaning, and there is none for the extra ones",
                    elements(a.len()),
                    s.len()
                );
                let location = Location::new(self.src, p, file.span());
                Some(self.error(
                    ErrorClass::WrongLength,
                    location,
                    message,
                    elements(a.len()),
                    format!("exactly {} elements", s.len()),
                ))
            }
            (DeValue::Array(a), Value::Array(s)) => {
                for (i, (e, se)) in a.iter().zip(s).enumerate() {
                    path.push(Seg::Index(i));
                    let found = self.compare_value(e, se, path);
                    path.pop();
                    if found.is_some() {
                        return found;
                    }
                }
                None
            }
            _ => None,
        }
    }
}

fn elements(n: usize) -> String {
    if n == 1 {
        "1 element".to_owned()
    } else {
        format!("{n} elements")
    }
}

#[cfg(test)]
mod tests {
    use super::schema_sections;

    #[test]
    fn the_schema_sections_are_the_tables_of_a_scenario() {
        let mut s = schema_sections();
        s.sort();
        assert_eq!(
            s,
            [
                "controller",
                "initial",
                "manipulators",
                "output",
                "plant",
                "reference",
                "sensor",
                "solver",
                "thrusters"
            ]
        );
    }
}
