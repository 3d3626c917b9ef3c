//! The sweep file as written: its serde schema, and the checks before serde sees it (UTF-8,
//! TOML syntax with duplicate keys and `[table]` headers named, and tables where the schema
//! has structs: serde would read a struct from an array, positionally).

use std::ops::Range;
use std::sync::Arc;

use serde::Deserialize;
use toml::de::{DeTable, DeValue};
use toml::{Spanned, Value};

use super::check::serde_error;
use super::error::InvalidSweep;
use super::spec::Ctx;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SweepToml {
    pub(super) name: Option<Spanned<String>>,
    #[serde(default)]
    pub(super) description: String,
    pub(super) base: Option<Spanned<String>>,
    pub(super) bases: Option<Spanned<Vec<Spanned<BaseToml>>>>,
    pub(super) runs: Option<Spanned<i64>>,
    pub(super) seed: Option<Spanned<i64>>,
    #[serde(default)]
    pub(super) param: Vec<Spanned<ParamToml>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BaseToml {
    pub(super) label: Spanned<String>,
    pub(super) scenario: Spanned<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ParamToml {
    pub(super) name: Option<Spanned<String>>,
    pub(super) key: Option<Spanned<String>>,
    pub(super) set: Option<Spanned<Vec<Spanned<TargetToml>>>>,
    pub(super) values: Option<Spanned<Vec<Value>>>,
    pub(super) range: Option<Spanned<RangeToml>>,
    pub(super) uniform: Option<Spanned<UniformToml>>,
    pub(super) normal: Option<Spanned<NormalToml>>,
    pub(super) choice: Option<Spanned<Vec<Value>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TargetToml {
    pub(super) key: Spanned<String>,
    pub(super) base: Option<Spanned<String>>,
    pub(super) scale: Option<f64>,
    pub(super) power: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RangeToml {
    pub(super) start: f64,
    pub(super) stop: f64,
    pub(super) count: i64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct UniformToml {
    pub(super) low: f64,
    pub(super) high: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NormalToml {
    pub(super) mean: f64,
    pub(super) std: f64,
    pub(super) low: Option<f64>,
    pub(super) high: Option<f64>,
}

/// The sweep text's error when it is not UTF-8, at its first invalid byte.
pub(super) fn utf8_error(file: &str, fault: &oosim_scenario::Utf8Fault) -> InvalidSweep {
    let src: Arc<str> = Arc::from(fault.lossy.as_str());
    let end = fault.lossy[fault.offset..]
        .chars()
        .next()
        .map_or(fault.offset, |c| fault.offset + c.len_utf8());
    InvalidSweep::new(
        file,
        &src,
        fault.offset..end,
        "",
        format!(
            "invalid UTF-8 at byte {}: a TOML file is UTF-8 text (the bad bytes are shown as U+FFFD)",
            fault.offset
        ),
    )
    .allowed("UTF-8 text")
}

/// The header of a `[table]` or `[[array]]` line.
fn header_of(line: &str) -> Option<&str> {
    let l = line.trim();
    let inner = l.strip_prefix("[[").or_else(|| l.strip_prefix('['))?;
    let name = inner[..inner.find(']')?].trim();
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-. \"'".contains(c);
    (!name.is_empty() && name.chars().all(plain)).then_some(name)
}

/// Parses the sweep text and deserializes it, refusing a struct written as anything but a
/// table.
#[allow(clippy::result_large_err)]
pub(super) fn parse(cx: &Ctx<'_>, src: &str) -> Result<SweepToml, InvalidSweep> {
    let root = DeTable::parse(src).map_err(|e| {
        let mut err = serde_error(cx, &e);
        if e.message().trim().starts_with("duplicate key") {
            let line = src.lines().nth(err.line.saturating_sub(1)).unwrap_or("");
            let (key, what) = match header_of(line) {
                Some(h) => (
                    h.to_owned(),
                    format!("duplicate table `[{h}]`: the table is defined twice"),
                ),
                None => {
                    let k = line
                        .split_once('=')
                        .map_or("", |(k, _)| k.trim())
                        .to_owned();
                    let what = format!("duplicate key `{k}`: the key is given twice");
                    (k, what)
                }
            };
            err.key = key;
            err.message = format!("invalid TOML: {what}");
        }
        err
    })?;
    tables_where_structs(cx, root.get_ref())?;
    SweepToml::deserialize(toml::de::Deserializer::from(root)).map_err(|e| serde_error(cx, &e))
}

fn kind(v: &DeValue<'_>) -> &'static str {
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

#[allow(clippy::result_large_err)]
fn must_be_table(cx: &Ctx<'_>, key: String, v: &Spanned<DeValue<'_>>) -> Result<(), InvalidSweep> {
    if matches!(v.get_ref(), DeValue::Table(_)) {
        return Ok(());
    }
    let span: Range<usize> = v.span();
    Err(cx
        .err(
            span,
            key.clone(),
            format!(
                "`{key}` must be a table (`{{ key = value, ... }}` or a `[table]` section), found {}: its keys are named, not positional",
                kind(v.get_ref())
            ),
        )
        .allowed("a table"))
}

/// The elements of an array, none for anything else (serde reports those).
fn elements<'b, 'a>(v: &'b Spanned<DeValue<'a>>) -> &'b [Spanned<DeValue<'a>>] {
    match v.get_ref() {
        DeValue::Array(a) => a,
        _ => &[],
    }
}

/// Every key the schema holds as a struct is a table in the file: the elements of `bases`,
/// `param` and `param[i].set`, and `param[i].range`, `.uniform`, `.normal`.
#[allow(clippy::result_large_err)]
fn tables_where_structs(cx: &Ctx<'_>, root: &DeTable<'_>) -> Result<(), InvalidSweep> {
    for (k, v) in root.iter() {
        match k.get_ref().as_ref() {
            "bases" => {
                for (i, e) in elements(v).iter().enumerate() {
                    must_be_table(cx, format!("bases[{i}]"), e)?;
                }
            }
            "param" => {
                for (i, e) in elements(v).iter().enumerate() {
                    must_be_table(cx, format!("param[{i}]"), e)?;
                    let DeValue::Table(p) = e.get_ref() else {
                        continue;
                    };
                    for (pk, pv) in p.iter() {
                        let pk = pk.get_ref();
                        match pk.as_ref() {
                            "range" | "uniform" | "normal" => {
                                must_be_table(cx, format!("param[{i}].{pk}"), pv)?
                            }
                            "set" => {
                                for (j, t) in elements(pv).iter().enumerate() {
                                    must_be_table(cx, format!("param[{i}].set[{j}]"), t)?;
                                }
                            }
                            _ => {}
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}
