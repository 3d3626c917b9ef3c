//! Checks of a sweep file beyond its schema: each parameter's values or distribution, and
//! each target key tried on each base scenario it concerns.

use std::ops::Range;

use oosim_scenario::{ErrorClass, Scenario};
use toml::{Spanned, Value};

use super::error::InvalidSweep;
use super::schema::{NormalToml, RangeToml, UniformToml};
use super::spec::{Base, Ctx, Domain, Mode, Target};

// Errors are built once per bad file: their size does not matter.
#[allow(clippy::too_many_arguments, clippy::result_large_err)]
pub(super) fn domain(
    cx: &Ctx<'_>,
    at: &str,
    span: Range<usize>,
    mode: &Mode,
    values: Option<Spanned<Vec<Value>>>,
    range: Option<Spanned<RangeToml>>,
    uniform: Option<Spanned<UniformToml>>,
    normal: Option<Spanned<NormalToml>>,
    choice: Option<Spanned<Vec<Value>>>,
) -> Result<Domain, InvalidSweep> {
    let grid = matches!(mode, Mode::Grid);
    let allowed = if grid {
        "a grid (no `runs`) takes `values = [...]` or `range = {start, stop, count}`"
    } else {
        "a Monte Carlo sweep (`runs`) takes `uniform = {low, high}`, `normal = {mean, std, low, high}` or `choice = [...]`"
    };
    let given = [
        values.as_ref().map(|v| ("values", v.span())),
        range.as_ref().map(|v| ("range", v.span())),
        uniform.as_ref().map(|v| ("uniform", v.span())),
        normal.as_ref().map(|v| ("normal", v.span())),
        choice.as_ref().map(|v| ("choice", v.span())),
    ];
    let given: Vec<_> = given.into_iter().flatten().collect();
    match given.as_slice() {
        [] => {
            return Err(cx
                .err(span, at, "the parameter has no values or distribution")
                .allowed(allowed))
        }
        [_] => {}
        [_, (k, s), ..] => {
            return Err(cx
                .err(
                    s.clone(),
                    format!("{at}.{k}"),
                    "give one of values, range, uniform, normal, choice",
                )
                .allowed(allowed))
        }
    }
    let (kind, kspan) = given[0].clone();
    let key = format!("{at}.{kind}");
    if grid != matches!(kind, "values" | "range") {
        return Err(cx
            .err(
                kspan,
                key,
                format!(
                    "`{kind}` does not fit a {}",
                    if grid { "grid" } else { "Monte Carlo sweep" }
                ),
            )
            .allowed(allowed));
    }
    let finite = |x: f64, what: &str| {
        if x.is_finite() {
            Ok(())
        } else {
            Err(cx.err(
                kspan.clone(),
                format!("{at}.{kind}.{what}"),
                format!("`{what}` is not finite"),
            ))
        }
    };
    Ok(match kind {
        "values" | "choice" => {
            let v = values.or(choice).expect("given").into_inner();
            if v.is_empty() {
                return Err(cx
                    .err(kspan, key, format!("`{kind}` is empty"))
                    .allowed("at least one value"));
            }
            let d = if kind == "values" {
                Domain::Values(v)
            } else {
                Domain::Choice(v)
            };
            let shapes = probes(&d).len();
            if shapes > super::limits::MAX_SHAPES {
                return Err(cx
                    .err(
                        kspan,
                        key,
                        format!(
                            "`{kind}` holds {shapes} values of distinct types, lengths or strings, more than the {} \
                             that are each checked against the base scenarios",
                            super::limits::MAX_SHAPES
                        ),
                    )
                    .allowed(format!(
                        "at most {} distinct kinds of value (any number of numbers)",
                        super::limits::MAX_SHAPES
                    )));
            }
            d
        }
        "range" => {
            let r = range.expect("given").into_inner();
            finite(r.start, "start")?;
            finite(r.stop, "stop")?;
            if r.count < 1 {
                return Err(cx
                    .err(
                        kspan,
                        format!("{key}.count"),
                        format!("`count = {}`", r.count),
                    )
                    .allowed(">= 1"));
            }
            if r.count as u64 > super::limits::MAX_RUNS {
                return Err(cx
                    .err(
                        kspan,
                        format!("{key}.count"),
                        format!(
                            "`count = {}` is more values than a sweep may run (at most {} runs)",
                            r.count,
                            super::limits::MAX_RUNS
                        ),
                    )
                    .allowed(format!("1 <= count <= {}", super::limits::MAX_RUNS)));
            }
            // Computed on demand (`Domain::value`), never stored.
            Domain::Range {
                start: r.start,
                stop: r.stop,
                count: r.count as u64,
            }
        }
        "uniform" => {
            let u = uniform.expect("given").into_inner();
            finite(u.low, "low")?;
            finite(u.high, "high")?;
            if u.low > u.high {
                return Err(cx
                    .err(
                        kspan,
                        key,
                        format!("`low = {}` is above `high = {}`", u.low, u.high),
                    )
                    .allowed("low <= high"));
            }
            Domain::Uniform {
                low: u.low,
                high: u.high,
            }
        }
        _ => {
            let n = normal.expect("given").into_inner();
            finite(n.mean, "mean")?;
            finite(n.std, "std")?;
            if n.std <= 0.0 {
                return Err(cx
                    .err(kspan, format!("{key}.std"), format!("`std = {}`", n.std))
                    .allowed("> 0"));
            }
            let low = n.low.unwrap_or(f64::NEG_INFINITY);
            let high = n.high.unwrap_or(f64::INFINITY);
            if low.is_nan() || high.is_nan() || low >= high {
                return Err(cx
                    .err(kspan, key, format!("the bounds [{low}, {high}] are empty"))
                    .allowed("low < high"));
            }
            // Rejection sampling must accept often enough: the interval must reach within
            // 4 standard deviations of the mean.
            if low > n.mean + 4.0 * n.std || high < n.mean - 4.0 * n.std {
                return Err(cx
                    .err(kspan, key, format!("[{low}, {high}] lies more than 4 std from the mean {}: truncation keeps almost nothing", n.mean))
                    .allowed("bounds that overlap [mean - 4 std, mean + 4 std]"));
            }
            Domain::Normal {
                mean: n.mean,
                std: n.std,
                low,
                high,
            }
        }
    })
}

/// What of a value can decide whether the scenario loader accepts its structure: its type,
/// the sign of an integer (unsigned keys), a string's text (a `kind`), an array's length and
/// elements, a table's keys. Two floats never differ here: neither do the runs they give,
/// structurally (their ranges are the runs' business).
fn shape_key(v: &Value) -> String {
    match v {
        Value::Float(_) => "f".to_owned(),
        Value::Integer(i) if *i < 0 => "i-".to_owned(),
        Value::Integer(_) => "i+".to_owned(),
        Value::Boolean(_) => "b".to_owned(),
        Value::Datetime(_) => "d".to_owned(),
        Value::String(s) => format!("s{s:?}"),
        Value::Array(a) => format!(
            "[{}]",
            a.iter().map(shape_key).collect::<Vec<_>>().join(",")
        ),
        Value::Table(t) => format!(
            "{{{}}}",
            t.iter()
                .map(|(k, v)| format!("{k:?}={}", shape_key(v)))
                .collect::<Vec<_>>()
                .join(",")
        ),
    }
}

/// Representative values to check a target with: one value of each distinct shape
/// ([`shape_key`]) of a list, both ends of a range, a bound of a distribution.
pub(super) fn probes(d: &Domain) -> Vec<Value> {
    match d {
        Domain::Values(v) | Domain::Choice(v) => {
            let mut seen = std::collections::HashSet::new();
            v.iter()
                .filter(|x| seen.insert(shape_key(x)))
                .cloned()
                .collect()
        }
        Domain::Range { start, stop, .. } => vec![Value::Float(*start), Value::Float(*stop)],
        Domain::Uniform { low, .. } => vec![Value::Float(*low)],
        Domain::Normal {
            mean, low, high, ..
        } => vec![Value::Float(mean.clamp(*low, *high))],
    }
}

/// Applies each probe value at the target in each base it concerns and loads the result: a
/// key the scenario does not have, a wrong type or length or an unknown variant is a mistake
/// of the sweep file. Values out of range are left to the runs (a failed row each).
#[allow(clippy::result_large_err)]
pub(super) fn check_target(
    cx: &Ctx<'_>,
    at: &str,
    span: Range<usize>,
    bases: &[Base],
    target: &Target,
    domain: &Domain,
    mode: &Mode,
) -> Result<(), InvalidSweep> {
    let key = format!("{at}.key");
    for (b, base) in bases.iter().enumerate() {
        if target.base.is_some_and(|t| t != b) {
            continue;
        }
        let in_base = if bases.len() > 1 {
            format!(" (base `{}`)", base.label)
        } else {
            String::new()
        };
        for v in probes(domain) {
            let mut tree = base.tree.clone();
            if let Mode::MonteCarlo { seed, .. } = mode {
                super::plan::set_noise(&mut tree, *seed, 0);
            }
            target.path.set(&mut tree, target.apply(&v)).map_err(|e| {
                cx.err(span.clone(), key.clone(), format!("{}{in_base}", e.message))
                    .allowed(e.allowed)
                    .suggest(e.suggestion)
            })?;
            let text = toml::to_string(&tree).expect("a value tree serializes");
            let Err(err) = Scenario::from_toml_str(&text, &base.label) else {
                continue;
            };
            if let Some(m) = key_mistake(&err, &target.path, &v, &in_base) {
                return Err(cx
                    .err(span.clone(), key.clone(), m.message)
                    .allowed(m.allowed)
                    .suggest(m.suggestion));
            }
        }
    }
    Ok(())
}

/// A loader error that is the fault of a value set at a key path: the message, what is
/// allowed and the closest valid key, as `oosim sweep` reports them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyMistake {
    /// `` `key` is not a key of the scenario`` or `` `key` = value: <the loader's message>``.
    pub message: String,
    /// What is allowed at the key.
    pub allowed: String,
    /// The closest valid key (as a whole dotted path) or value.
    pub suggestion: Option<String>,
}

/// Whether `err`, the loader's verdict on a scenario whose key path `path` was set to
/// `value`, is a structural mistake at that key (a key the scenario does not have, a wrong
/// type or length, an unknown variant, a key missing below it): then the key's fault, with
/// the message a sweep gives it (`in_base`, e.g. `` (base `a`)``, appended to the key).
/// `None` for anything else (a value out of range, a mistake elsewhere): the loader's own
/// message stands. Shared by the sweep's target check and the Python `Scenario.set`.
pub fn key_mistake(
    err: &oosim_scenario::ScenarioError,
    path: &super::KeyPath,
    value: &Value,
    in_base: &str,
) -> Option<KeyMistake> {
    let inv = err.invalid()?;
    let path = path.to_string();
    let related = inv.location.path == path
        || inv.location.path.starts_with(&format!("{path}."))
        || inv.location.path.starts_with(&format!("{path}["))
        || path.starts_with(&format!("{}.", inv.location.path));
    let structural = matches!(
        inv.class,
        ErrorClass::UnknownKey
            | ErrorClass::WrongType
            | ErrorClass::WrongLength
            | ErrorClass::UnknownVariant
            | ErrorClass::MissingKey
    );
    if !(related && structural) {
        return None;
    }
    let suggestion = inv.suggestion.as_ref().map(|s| {
        let parent = path.rsplit_once('.').map_or("", |(p, _)| p);
        if inv.class == ErrorClass::UnknownKey && !parent.is_empty() {
            format!("{parent}.{s}")
        } else {
            s.clone()
        }
    });
    let message = if inv.class == ErrorClass::UnknownKey {
        format!("`{path}` is not a key of the scenario{in_base}")
    } else {
        format!("`{path}` = {value}{in_base}: {}", inv.message)
    };
    Some(KeyMistake {
        message,
        allowed: inv.allowed.clone(),
        suggestion,
    })
}

/// A serde error of the sweep file, at its span, with the closest key for an unknown one.
pub(super) fn serde_error(cx: &Ctx<'_>, e: &toml::de::Error) -> InvalidSweep {
    let span = e.span().unwrap_or(0..0);
    let msg = e.message().trim().to_owned();
    let mut err = cx.err(span, "", msg.clone());
    // "unknown field `valuse`, expected one of `name`, `key`, ..."
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        if let Some((word, expected)) = rest.split_once('`') {
            let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
            err.key = word.to_owned();
            err = err
                .allowed(format!("one of: {}", candidates.join(", ")))
                .suggest(
                    oosim_scenario::closest(word, candidates.iter().copied()).map(str::to_owned),
                );
        }
    }
    err
}

/// FNV-1a, 64 bit: a stable fingerprint (not a cryptographic hash).
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}
