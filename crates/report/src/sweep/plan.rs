//! From a run index to that run's parameters and scenario: the grid's mixed-radix order, the
//! Monte Carlo draws, and the edited scenario tree.

use oosim_scenario::Scenario;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use toml::{Table, Value};

use super::spec::{Domain, Mode, Sweep};

/// The parameter draws of sample `j` use ChaCha8 stream `PARAM_STREAM + j`; the velocity
/// noise of sample `j` uses stream `j`. Both are keyed by the sweep's seed, and never meet.
pub const PARAM_STREAM: u64 = 1 << 63;

/// Attempts of the truncated-normal rejection sampler before the run is reported as failed.
const MAX_REJECTIONS: u32 = 1_000_000;

/// One run of a sweep: which sample, which base, which parameter values.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Run index `k = sample * bases + base` (the `run` column).
    pub run: u64,
    /// Grid point or Monte Carlo draw (the `sample` column).
    pub sample: u64,
    /// Index of the base scenario.
    pub base: usize,
    /// The value of each parameter, in the sweep's order; `Err` if a draw failed.
    pub values: Result<Vec<Value>, String>,
}

impl Sweep {
    /// Grid points, or Monte Carlo draws.
    pub fn samples(&self) -> u64 {
        match self.mode {
            Mode::Grid => self
                .params
                .iter()
                .map(|p| super::limits::grid_len(&p.domain))
                .product(),
            Mode::MonteCarlo { runs, .. } => runs,
        }
    }

    /// Number of runs: samples times bases.
    pub fn runs(&self) -> u64 {
        self.samples() * self.bases.len() as u64
    }

    /// The parameters of run `run` (which must be `< self.runs()`). Depends on the sweep and
    /// `run` only: not on the order, the thread or the shard that runs it.
    pub fn spec(&self, run: u64) -> RunSpec {
        let nb = self.bases.len() as u64;
        let (sample, base) = (run / nb, (run % nb) as usize);
        let values = match &self.mode {
            Mode::Grid => {
                // Mixed radix, the last parameter fastest.
                let mut rest = sample;
                let mut vals = vec![Value::Boolean(false); self.params.len()];
                for (i, p) in self.params.iter().enumerate().rev() {
                    let n = super::limits::grid_len(&p.domain);
                    vals[i] = p.domain.value(rest % n);
                    rest /= n;
                }
                Ok(vals)
            }
            Mode::MonteCarlo { seed, .. } => {
                let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                rng.set_stream(PARAM_STREAM + sample);
                self.params
                    .iter()
                    .map(|p| draw(&p.domain, &mut rng).map_err(|e| format!("{}: {e}", p.name)))
                    .collect()
            }
        };
        RunSpec {
            run,
            sample,
            base,
            values,
        }
    }

    /// The velocity-noise stream of a run: its sample for Monte Carlo (so the bases of one
    /// draw see the same noise), 0 for a grid (every grid point sees the same noise: common
    /// random numbers, so differences between points come from the parameters).
    pub fn noise_stream(&self, spec: &RunSpec) -> u64 {
        match self.mode {
            Mode::Grid => 0,
            Mode::MonteCarlo { .. } => spec.sample,
        }
    }

    /// The run's scenario as a value tree: the base with every parameter applied (and, for
    /// Monte Carlo, `sensor.seed` = the sweep's seed, unless a parameter sets it). With
    /// `record = false` the output grid is switched off (`output.step = 0`): a sweep keeps
    /// summaries only, and the grid does not change them.
    pub fn scenario_tree(&self, spec: &RunSpec, record: bool) -> Result<Table, String> {
        let values = spec.values.as_ref().map_err(Clone::clone)?;
        let mut tree = self.bases[spec.base].tree.clone();
        if let Mode::MonteCarlo { seed, .. } = self.mode {
            set_noise(&mut tree, seed, self.noise_stream(spec));
        }
        for (p, v) in self.params.iter().zip(values) {
            for t in &p.targets {
                if t.base.is_some_and(|b| b != spec.base) {
                    continue;
                }
                t.path.set(&mut tree, t.apply(v)).map_err(|e| e.message)?;
            }
        }
        if !record {
            let output = tree
                .entry("output")
                .or_insert_with(|| Value::Table(Table::new()));
            if let Value::Table(o) = output {
                o.insert("step".to_owned(), Value::Float(0.0));
            }
        }
        Ok(tree)
    }

    /// The run's scenario as TOML text, with a comment naming the sweep and run.
    pub fn scenario_text(&self, spec: &RunSpec, record: bool) -> Result<String, String> {
        let tree = self.scenario_tree(spec, record)?;
        let body = toml::to_string(&tree).map_err(|e| e.to_string())?;
        Ok(format!(
            "# run {} of sweep `{}` ({}), base `{}`, noise stream {}\n{body}",
            spec.run,
            self.name,
            self.file.display(),
            self.bases[spec.base].label,
            self.noise_stream(spec)
        ))
    }

    /// The run's validated scenario, or the loader's message on one line.
    pub fn scenario(&self, spec: &RunSpec, record: bool) -> Result<Scenario, String> {
        let text = self.scenario_text(spec, record)?;
        let name = format!("run {}", spec.run);
        match Scenario::from_toml_str(&text, &name) {
            Ok(loaded) => Ok(loaded.scenario),
            Err(e) => Err(match e.invalid() {
                Some(inv) => {
                    let mut m = inv.message.clone();
                    if !inv.related.is_empty() {
                        m.push_str(&format!(" (and {} more)", inv.related.len()));
                    }
                    m
                }
                None => e.to_string(),
            }),
        }
    }
}

/// Sets `sensor.seed`.
pub(crate) fn set_noise(tree: &mut Table, seed: u64, stream: u64) {
    let sensor = tree
        .entry("sensor")
        .or_insert_with(|| Value::Table(Table::new()));
    if let Value::Table(s) = sensor {
        // Both fit in TOML's i64: the seed was read from TOML, the stream is a sample index
        // below `MAX_RUNS`.
        s.insert("seed".to_owned(), Value::Integer(seed as i64));
        s.insert("stream".to_owned(), Value::Integer(stream as i64));
    }
}

impl Domain {
    /// Value `i` of a grid parameter (`i` below its number of values): the `i`-th listed
    /// value, or `start + (stop - start) i / (count - 1)` of a range, exactly `stop` at its
    /// end. A distribution has no indexed values: its first bound stands in.
    pub fn value(&self, i: u64) -> Value {
        match self {
            Domain::Values(v) | Domain::Choice(v) => v[(i as usize).min(v.len() - 1)].clone(),
            Domain::Range { start, stop, count } => Value::Float(if *count == 1 {
                *start
            } else if i + 1 >= *count {
                *stop
            } else {
                start + (stop - start) * i as f64 / (count - 1) as f64
            }),
            Domain::Uniform { low, .. } => Value::Float(*low),
            Domain::Normal {
                mean, low, high, ..
            } => Value::Float(mean.clamp(*low, *high)),
        }
    }
}

fn draw(d: &Domain, rng: &mut ChaCha8Rng) -> Result<Value, String> {
    Ok(match d {
        Domain::Values(_) | Domain::Range { .. } => d.value(0),
        Domain::Uniform { low, high } => {
            let u: f64 = rng.random();
            Value::Float((low + (high - low) * u).min(*high))
        }
        Domain::Normal {
            mean,
            std,
            low,
            high,
        } => {
            let mut tries = 0;
            loop {
                let z: f64 = rng.sample(StandardNormal);
                let x = mean + std * z;
                if (*low..=*high).contains(&x) {
                    break Value::Float(x);
                }
                tries += 1;
                if tries == MAX_REJECTIONS {
                    return Err(format!(
                        "no normal draw fell inside [{low}, {high}] in {MAX_REJECTIONS} tries"
                    ));
                }
            }
        }
        Domain::Choice(v) => v[rng.random_range(0..v.len())].clone(),
    })
}

/// A parameter value as a runs.csv field: numbers in the shortest form that reads back to
/// the same value, strings bare, anything else as inline TOML.
pub fn format_value(v: &Value) -> String {
    match v {
        Value::Float(x) => oosim_scenario::run::csv_number(*x),
        Value::Integer(i) => format!("{i}"),
        Value::String(s) => s.clone(),
        Value::Boolean(b) => format!("{b}"),
        other => other.to_string(),
    }
}
