//! The sweep file: its serde schema, and loading it into a checked [`Sweep`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use oosim_scenario::{ErrorClass, Scenario};
use serde::Deserialize;
use toml::{Spanned, Table, Value};

use super::error::{InvalidSweep, SweepError};
use super::path::{describe, KeyPath};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepToml {
    name: Option<String>,
    #[serde(default)]
    description: String,
    base: Option<Spanned<String>>,
    bases: Option<Spanned<Vec<Spanned<BaseToml>>>>,
    runs: Option<Spanned<i64>>,
    seed: Option<Spanned<i64>>,
    #[serde(default)]
    param: Vec<Spanned<ParamToml>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BaseToml {
    label: Spanned<String>,
    scenario: Spanned<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamToml {
    name: Option<Spanned<String>>,
    key: Option<Spanned<String>>,
    set: Option<Spanned<Vec<Spanned<TargetToml>>>>,
    values: Option<Spanned<Vec<Value>>>,
    range: Option<Spanned<RangeToml>>,
    uniform: Option<Spanned<UniformToml>>,
    normal: Option<Spanned<NormalToml>>,
    choice: Option<Spanned<Vec<Value>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetToml {
    key: Spanned<String>,
    base: Option<Spanned<String>>,
    scale: Option<f64>,
    power: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeToml {
    start: f64,
    stop: f64,
    count: i64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct UniformToml {
    low: f64,
    high: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NormalToml {
    mean: f64,
    std: f64,
    low: Option<f64>,
    high: Option<f64>,
}

/// Grid or Monte Carlo.
#[derive(Debug, Clone, PartialEq)]
pub enum Mode {
    /// The cartesian product of every parameter's values; the first parameter varies slowest.
    Grid,
    /// `runs` independent draws; draw `j`'s parameters come from ChaCha8 seeded with `seed`
    /// on stream `2^63 + j`, its velocity noise from ChaCha8 seeded with `seed` on stream `j`.
    MonteCarlo {
        /// Number of draws.
        runs: u64,
        /// The seed of everything random in the sweep.
        seed: u64,
    },
}

/// Where a parameter's values come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// Grid: these values, in order (`values = [...]` or `range = {start, stop, count}`).
    Values(Vec<Value>),
    /// Monte Carlo: uniform on `[low, high]`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Monte Carlo: normal with `mean` and `std`, truncated to `[low, high]` by rejection
    /// (redrawn until inside: the truncated normal, not a clamp that piles mass on the bounds).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        std: f64,
        /// Lower bound (`-inf` if not given).
        low: f64,
        /// Upper bound (`+inf` if not given).
        high: f64,
    },
    /// Monte Carlo: one of these, each equally likely.
    Choice(Vec<Value>),
}

/// One scenario key a parameter sets: `value = scale * parameter^power` for numbers, the
/// parameter itself otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Index of the base this applies to, or `None` for every base.
    pub base: Option<usize>,
    /// The scenario key.
    pub path: KeyPath,
    /// Factor (default 1).
    pub scale: Option<f64>,
    /// Exponent (default 1).
    pub power: Option<f64>,
}

impl Target {
    /// The scenario value for the parameter value `v`.
    pub fn apply(&self, v: &Value) -> Value {
        if self.scale.is_none() && self.power.is_none() {
            return v.clone();
        }
        let x = match v {
            Value::Float(x) => *x,
            Value::Integer(i) => *i as f64,
            other => return other.clone(), // rejected at load
        };
        let p = self.power.unwrap_or(1.0);
        let pow = if p.fract() == 0.0 && p.abs() < 64.0 {
            x.powi(p as i32)
        } else {
            x.powf(p)
        };
        Value::Float(self.scale.unwrap_or(1.0) * pow)
    }
}

/// A swept parameter: a column of runs.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Column name (the key, unless `name` is given).
    pub name: String,
    /// The keys it sets.
    pub targets: Vec<Target>,
    /// Its values or distribution.
    pub domain: Domain,
}

/// A base scenario: its label (the `base` column), file and value tree.
#[derive(Debug, Clone)]
pub struct Base {
    /// Label (`base` column of runs.csv).
    pub label: String,
    /// The scenario file, as resolved from the sweep file.
    pub path: PathBuf,
    /// The full value tree of the validated scenario, defaults filled in.
    pub tree: Table,
}

/// A loaded and checked sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Name (default: the sweep file's stem).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The sweep file as given.
    pub file: PathBuf,
    /// Grid or Monte Carlo.
    pub mode: Mode,
    /// The base scenarios, in file order.
    pub bases: Vec<Base>,
    /// The parameters, in file order.
    pub params: Vec<Param>,
    /// FNV-1a 64 of the sweep file's text and every base scenario's text, in hex: shards of
    /// the same sweep have the same fingerprint.
    pub fingerprint: String,
}

/// Column names that parameters may not take.
pub const RESERVED: &[&str] = &["run", "sample", "base", "status", "error"];

/// A target as written: key, base label, scale, power.
type TargetSrc = (
    Spanned<String>,
    Option<Spanned<String>>,
    Option<f64>,
    Option<f64>,
);

struct Ctx<'a> {
    file: &'a str,
    src: Arc<str>,
}

impl Ctx<'_> {
    fn err(
        &self,
        span: std::ops::Range<usize>,
        key: impl Into<String>,
        msg: impl Into<String>,
    ) -> InvalidSweep {
        InvalidSweep::new(self.file, &self.src, span, key, msg)
    }
}

impl Sweep {
    /// Reads and checks the sweep file at `path` and its base scenarios (paths relative to
    /// the sweep file).
    pub fn from_path(path: &Path) -> Result<Self, SweepError> {
        let src = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
            path: path.to_owned(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Self::from_toml_str(&src, path, |p| {
            let full = dir.join(p);
            std::fs::read_to_string(&full)
                .map(|text| (full.clone(), text))
                .map_err(|source| SweepError::Read { path: full, source })
        })
    }

    /// Checks the sweep text `src` (named `file` in messages); `read_base` reads a base
    /// scenario given its path as written, returning its resolved path and text.
    pub fn from_toml_str(
        src: &str,
        file: &Path,
        mut read_base: impl FnMut(&str) -> Result<(PathBuf, String), SweepError>,
    ) -> Result<Self, SweepError> {
        let file_name = file.display().to_string();
        let cx = Ctx {
            file: &file_name,
            src: Arc::from(src),
        };
        let doc: SweepToml = toml::from_str(src).map_err(|e| serde_error(&cx, &e))?;
        let whole = 0..0;

        // Bases.
        let mut fingerprint_text = format!("oosim-sweep-v1\0{src}");
        let base_specs: Vec<(Spanned<String>, Spanned<String>)> = match (doc.base, doc.bases) {
            (Some(b), None) => {
                let stem = Path::new(b.get_ref())
                    .file_stem()
                    .map_or("base".to_owned(), |s| s.to_string_lossy().into_owned());
                vec![(Spanned::new(b.span(), stem), b)]
            }
            (None, Some(bs)) => {
                if bs.get_ref().is_empty() {
                    return Err(cx
                        .err(bs.span(), "bases", "`bases` is empty")
                        .allowed("at least one [[bases]] table with `label` and `scenario`")
                        .into());
                }
                bs.into_inner()
                    .into_iter()
                    .map(|b| {
                        let b = b.into_inner();
                        (b.label, b.scenario)
                    })
                    .collect()
            }
            (Some(b), Some(_)) => {
                return Err(cx
                    .err(
                        b.span(),
                        "base",
                        "give either `base` or `[[bases]]`, not both",
                    )
                    .into())
            }
            (None, None) => return Err(cx
                .err(whole, "base", "the sweep names no base scenario")
                .allowed(
                    "`base = \"scenario.toml\"` or [[bases]] tables with `label` and `scenario`",
                )
                .into()),
        };
        let mut bases = Vec::new();
        for (label, scenario) in base_specs {
            let l = label.get_ref();
            if l.is_empty()
                || !l
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return Err(cx
                    .err(label.span(), "bases.label", format!("bad base label `{l}`"))
                    .allowed("letters, digits, `_` and `-`")
                    .into());
            }
            if bases.iter().any(|b: &Base| &b.label == l) {
                return Err(cx
                    .err(
                        label.span(),
                        "bases.label",
                        format!("base label `{l}` is used twice"),
                    )
                    .into());
            }
            let (path, text) = read_base(scenario.get_ref())?;
            fingerprint_text.push_str(&format!("\0{l}\0{text}"));
            let loaded = Scenario::from_toml_str(&text, &path.display().to_string())?;
            let tree = Table::try_from(&loaded.scenario).map_err(|e| {
                cx.err(
                    scenario.span(),
                    "base",
                    format!("cannot express the base scenario as TOML: {e}"),
                )
            })?;
            bases.push(Base {
                label: l.clone(),
                path,
                tree,
            });
        }

        // Mode.
        let mode = match (doc.runs, doc.seed) {
            (Some(runs), seed) => {
                if *runs.get_ref() < 1 {
                    return Err(cx
                        .err(runs.span(), "runs", format!("`runs = {}`", runs.get_ref()))
                        .allowed(">= 1")
                        .into());
                }
                let seed = match seed {
                    Some(s) if *s.get_ref() < 0 => {
                        return Err(cx
                            .err(s.span(), "seed", format!("`seed = {}`", s.get_ref()))
                            .allowed(">= 0")
                            .into())
                    }
                    Some(s) => *s.get_ref() as u64,
                    None => 1,
                };
                Mode::MonteCarlo {
                    runs: *runs.get_ref() as u64,
                    seed,
                }
            }
            (None, Some(s)) => {
                return Err(cx
                    .err(
                        s.span(),
                        "seed",
                        "`seed` is for Monte Carlo sweeps, which need `runs`",
                    )
                    .allowed("`runs = N` with `seed`, or a grid without either")
                    .into())
            }
            (None, None) => Mode::Grid,
        };

        // Parameters.
        let mut params: Vec<Param> = Vec::new();
        for (i, p) in doc.param.into_iter().enumerate() {
            let span = p.span();
            let p = p.into_inner();
            let at = format!("param[{i}]");
            let targets_src: Vec<TargetSrc> =
                match (p.key, p.set) {
                    (Some(k), None) => vec![(k, None, None, None)],
                    (None, Some(set)) => {
                        if set.get_ref().is_empty() {
                            return Err(cx
                                .err(set.span(), format!("{at}.set"), "`set` is empty")
                                .allowed("a list of {key, base, scale, power}")
                                .into());
                        }
                        set.into_inner()
                            .into_iter()
                            .map(|t| {
                                let t = t.into_inner();
                                (t.key, t.base, t.scale, t.power)
                            })
                            .collect()
                    }
                    (Some(k), Some(_)) => {
                        return Err(cx
                            .err(k.span(), format!("{at}.key"), "give either `key` or `set`, not both")
                            .into())
                    }
                    (None, None) => {
                        return Err(cx
                            .err(span, at, "a [[param]] needs the scenario key it varies")
                            .allowed("`key = \"thrusters.trigger\"` or `set = [{key = ..., base = ..., scale = ..., power = ...}]`")
                            .into())
                    }
                };
            let name = match (&p.name, targets_src.len()) {
                (Some(n), _) => n.clone(),
                (None, 1) => targets_src[0].0.clone(),
                (None, _) => {
                    return Err(cx
                        .err(
                            span,
                            format!("{at}.name"),
                            "a parameter with `set` needs a `name` (its column in runs.csv)",
                        )
                        .into())
                }
            };
            let n = name.get_ref();
            if n.is_empty() || n.contains(|c: char| c == ',' || c == '"' || c.is_whitespace()) {
                return Err(cx
                    .err(
                        name.span(),
                        format!("{at}.name"),
                        format!("bad parameter name `{n}`"),
                    )
                    .allowed("a non-empty name without commas, quotes or spaces")
                    .into());
            }
            if RESERVED.contains(&n.as_str())
                || super::rows::METRICS.iter().any(|m| m.name == n)
                || params.iter().any(|q| &q.name == n)
            {
                return Err(cx
                    .err(
                        name.span(),
                        format!("{at}.name"),
                        format!("parameter name `{n}` is taken (by another parameter or a runs.csv column)"),
                    )
                    .allowed("a name of its own: give `name = ...`")
                    .into());
            }

            let domain = domain(
                &cx,
                &at,
                span.clone(),
                &mode,
                p.values,
                p.range,
                p.uniform,
                p.normal,
                p.choice,
            )?;

            let mut targets = Vec::new();
            for (key, base, scale, power) in targets_src {
                let path = KeyPath::parse(key.get_ref()).map_err(|e| {
                    cx.err(key.span(), format!("{at}.key"), e.message)
                        .allowed(e.allowed)
                })?;
                let base_index = match &base {
                    None => None,
                    Some(b) => Some(
                        bases
                            .iter()
                            .position(|x| &x.label == b.get_ref())
                            .ok_or_else(|| {
                                cx.err(
                                    b.span(),
                                    format!("{at}.set.base"),
                                    format!("no base labelled `{}`", b.get_ref()),
                                )
                                .allowed(format!(
                                    "one of: {}",
                                    bases
                                        .iter()
                                        .map(|x| x.label.as_str())
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                ))
                                .suggest(
                                    oosim_scenario::closest(
                                        b.get_ref(),
                                        bases.iter().map(|x| x.label.as_str()),
                                    )
                                    .map(str::to_owned),
                                )
                            })?,
                    ),
                };
                for v in [scale, power].into_iter().flatten() {
                    if !v.is_finite() {
                        return Err(cx
                            .err(
                                key.span(),
                                format!("{at}.set"),
                                "`scale` and `power` must be finite",
                            )
                            .into());
                    }
                }
                let target = Target {
                    base: base_index,
                    path,
                    scale,
                    power,
                };
                if scale.is_some() || power.is_some() {
                    if let Some(v) = probes(&domain)
                        .into_iter()
                        .find(|v| !matches!(v, Value::Float(_) | Value::Integer(_)))
                    {
                        return Err(cx
                            .err(
                                key.span(),
                                format!("{at}.set"),
                                format!(
                                    "`scale`/`power` need numbers, but the parameter takes {}",
                                    describe(&v)
                                ),
                            )
                            .into());
                    }
                }
                check_target(&cx, &at, key.span(), &bases, &target, &domain, &mode)?;
                targets.push(target);
            }
            params.push(Param {
                name: n.clone(),
                targets,
                domain,
            });
        }

        let name = doc.name.unwrap_or_else(|| {
            file.file_stem()
                .map_or("sweep".to_owned(), |s| s.to_string_lossy().into_owned())
        });
        Ok(Sweep {
            name,
            description: doc.description,
            file: file.to_owned(),
            mode,
            bases,
            params,
            fingerprint: format!("{:016x}", fnv1a64(fingerprint_text.as_bytes())),
        })
    }
}

// Errors are built once per bad file: their size does not matter.
#[allow(clippy::too_many_arguments, clippy::result_large_err)]
fn domain(
    cx: &Ctx<'_>,
    at: &str,
    span: std::ops::Range<usize>,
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
            if kind == "values" {
                Domain::Values(v)
            } else {
                Domain::Choice(v)
            }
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
            let n = r.count as usize;
            Domain::Values(
                (0..n)
                    .map(|i| {
                        let x = if n == 1 {
                            r.start
                        } else if i + 1 == n {
                            r.stop
                        } else {
                            r.start + (r.stop - r.start) * i as f64 / (n - 1) as f64
                        };
                        Value::Float(x)
                    })
                    .collect(),
            )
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

/// Representative values to check a target with: every listed value, a bound of a
/// distribution.
fn probes(d: &Domain) -> Vec<Value> {
    match d {
        Domain::Values(v) | Domain::Choice(v) => v.clone(),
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
fn check_target(
    cx: &Ctx<'_>,
    at: &str,
    span: std::ops::Range<usize>,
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
                super::plan::set_noise_seed(&mut tree, *seed);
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
            let Some(inv) = err.invalid() else { continue };
            let path = target.path.to_string();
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
            if related && structural {
                let suggestion = inv.suggestion.as_ref().map(|s| {
                    let segs = path.rsplit_once('.').map_or("", |(p, _)| p);
                    if inv.class == ErrorClass::UnknownKey && !segs.is_empty() {
                        format!("{segs}.{s}")
                    } else {
                        s.clone()
                    }
                });
                let what = if inv.class == ErrorClass::UnknownKey {
                    format!("`{path}` is not a key of the scenario{in_base}")
                } else {
                    format!("`{path}` = {v}{in_base}: {}", inv.message)
                };
                return Err(cx
                    .err(span.clone(), key.clone(), what)
                    .allowed(inv.allowed.clone())
                    .suggest(suggestion));
            }
        }
    }
    Ok(())
}

/// A serde error of the sweep file, at its span, with the closest key for an unknown one.
fn serde_error(cx: &Ctx<'_>, e: &toml::de::Error) -> InvalidSweep {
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
