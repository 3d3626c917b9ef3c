//! The sweep file: its serde schema, and loading it into a checked [`Sweep`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use oosim_scenario::Scenario;
use toml::{Spanned, Table, Value};

use super::check::{check_target, domain, fnv1a64, probes};
use super::error::{InvalidSweep, SweepError};
use super::limits::{
    bases_word, check_name, check_plan_size, check_targets_disjoint, grid_len, Claim,
};
use super::path::{describe, KeyPath};
use super::schema::{parse, utf8_error};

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
    /// Grid: these values, in order (`values = [...]`).
    Values(Vec<Value>),
    /// Grid: `count` evenly spaced floats from `start` to `stop` (both included), computed
    /// when asked for ([`Domain::value`]), never stored.
    Range {
        /// First value.
        start: f64,
        /// Last value (the only value if `count` = 1).
        stop: f64,
        /// Number of values (>= 1).
        count: u64,
    },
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

pub(super) struct Ctx<'a> {
    pub(super) file: &'a str,
    pub(super) src: Arc<str>,
}

impl Ctx<'_> {
    pub(super) fn err(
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
        let read = |p: &Path| {
            oosim_scenario::read_input_file(p).map_err(|source| SweepError::Read {
                path: p.to_owned(),
                source,
            })
        };
        let bytes = read(path)?;
        let src = oosim_scenario::utf8_text(&bytes)
            .map_err(|f| utf8_error(&path.display().to_string(), &f))?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Self::from_toml_str(src, path, |p| {
            let full = dir.join(p);
            let bytes = read(&full)?;
            match String::from_utf8(bytes) {
                Ok(text) => Ok((full, text)),
                Err(e) => {
                    let name = full.display().to_string();
                    Err(Scenario::from_toml_bytes(e.as_bytes(), &name)
                        .err()
                        .map_or_else(
                            || SweepError::Read {
                                path: full,
                                source: std::io::Error::new(
                                    std::io::ErrorKind::InvalidData,
                                    "not UTF-8",
                                ),
                            },
                            SweepError::Base,
                        ))
                }
            }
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
        let doc = parse(&cx, src)?;
        let name = check_name(&cx, doc.name.as_ref(), file)?;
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
                let n = *runs.get_ref() as u64;
                check_plan_size(
                    &cx,
                    runs.span(),
                    "runs",
                    n.checked_mul(bases.len() as u64),
                    &format!("`runs = {n}` draws times {}", bases_word(bases.len())),
                )?;
                Mode::MonteCarlo { runs: n, seed }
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
        let mut claimed: Vec<Claim> = Vec::new();
        let labels: Vec<String> = bases.iter().map(|b| b.label.clone()).collect();
        let mut grid_samples: Option<u64> = Some(1);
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
            if mode == Mode::Grid {
                grid_samples = grid_samples.and_then(|g| g.checked_mul(grid_len(&domain)));
                check_plan_size(
                    &cx,
                    span.clone(),
                    &at,
                    grid_samples.and_then(|g| g.checked_mul(bases.len() as u64)),
                    &format!(
                        "the grid of the parameters up to `{at}` times {}",
                        bases_word(bases.len())
                    ),
                )?;
            }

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
                check_targets_disjoint(&cx, &at, key.span(), &claimed, &target, &labels)?;
                check_target(&cx, &at, key.span(), &bases, &target, &domain, &mode)?;
                claimed.push(Claim {
                    target: target.clone(),
                    at: at.clone(),
                });
                targets.push(target);
            }
            params.push(Param {
                name: n.clone(),
                targets,
                domain,
            });
        }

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
