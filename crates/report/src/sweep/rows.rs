//! The rows of `runs.csv`: columns, formatting, and reading a file back (tolerating the
//! partial last line an interruption may leave).

use std::path::Path;

use oosim_scenario::run::{csv_number, ContactSummary, Storage, Summary};

use super::plan::{format_value, RunSpec};
use super::spec::Sweep;

/// A summary metric: a column of runs.csv.
pub struct Metric {
    /// Column name.
    pub name: &'static str,
    /// Unit, for reports.
    pub unit: &'static str,
    /// The value of a summary, as a field (empty when it does not apply).
    pub get: fn(&Summary) -> String,
}

/// A summary figure as a runs.csv field (see [`csv_number`]); empty where not finite.
fn num(v: f64) -> String {
    if v.is_finite() {
        csv_number(v)
    } else {
        String::new()
    }
}

/// An optional figure as a field: empty when absent (`null` in summary.json).
fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), num)
}

/// A contact figure as a field: empty for a run without stops (no `contacts` block).
fn contact(s: &Summary, f: impl Fn(&ContactSummary) -> String) -> String {
    s.contacts.as_ref().map_or(String::new(), f)
}

macro_rules! metric {
    ($name:literal, $unit:literal, |$s:ident| $e:expr) => {
        Metric {
            name: $name,
            unit: $unit,
            get: |$s: &Summary| $e,
        }
    };
}

/// Every metric column, in order (the definitions of docs/outputs.md, "summary.json"; arrays are
/// split into `_1`, `_2`). `solver_seconds` is not here: it is not reproducible, and goes to
/// timing.json.
pub const METRICS: &[Metric] = &[
    metric!("t_end", "s", |s| num(s.t_end)),
    metric!("max_abs_body_error", "m", |s| num(s.max_abs_body_error)),
    metric!("rms_body_error", "m", |s| num(s.rms_body_error)),
    metric!("final_body_error", "m", |s| num(s.final_body_error)),
    metric!("thruster_impulse", "N s", |s| num(s.thruster_impulse)),
    metric!("thruster_impulse_1", "N s", |s| num(
        s.thruster_impulse_each[0]
    )),
    metric!("thruster_impulse_2", "N s", |s| num(
        s.thruster_impulse_each[1]
    )),
    metric!("propellant_mass", "kg", |s| s
        .propellant_mass
        .map_or(String::new(), num)),
    metric!("firings", "", |s| s.firings.to_string()),
    metric!("firings_1", "", |s| s.firings_each[0].to_string()),
    metric!("firings_2", "", |s| s.firings_each[1].to_string()),
    metric!("thruster_on_time_1", "s", |s| num(s.thruster_on_time[0])),
    metric!("thruster_on_time_2", "s", |s| num(s.thruster_on_time[1])),
    metric!("sliding_phases", "", |s| s.sliding_phases.to_string()),
    metric!("sliding_time", "s", |s| num(s.sliding_time)),
    metric!("thruster_work", "J", |s| num(s.thruster_work)),
    metric!("manipulator_energy", "J", |s| num(s.manipulator_energy)),
    metric!("manipulator_energy_recuperated", "J", |s| num(
        s.manipulator_energy_recuperated
    )),
    metric!("distance_min_1", "m", |s| s
        .distance_min
        .map_or(String::new(), |d| num(d[0]))),
    metric!("distance_min_2", "m", |s| s
        .distance_min
        .map_or(String::new(), |d| num(d[1]))),
    metric!("distance_max_1", "m", |s| s
        .distance_max
        .map_or(String::new(), |d| num(d[0]))),
    metric!("distance_max_2", "m", |s| s
        .distance_max
        .map_or(String::new(), |d| num(d[1]))),
    metric!("reach", "m", |s| s.reach.map_or(String::new(), num)),
    metric!("within_reach", "", |s| s.within_reach.to_string()),
    metric!("reach_violations", "", |s| s.reach_violations.to_string()),
    metric!("settling_band", "m", |s| num(s.metrics.settling_band)),
    metric!("settling_time", "s", |s| opt(s.metrics.settling_time)),
    metric!("overshoot", "m", |s| opt(s.metrics.overshoot)),
    metric!("overshoot_relative", "", |s| opt(s
        .metrics
        .overshoot_relative)),
    metric!("peak_manipulator_force_1", "N", |s| s
        .metrics
        .peak_manipulator_force
        .map_or(String::new(), |f| num(f[0]))),
    metric!("peak_manipulator_force_2", "N", |s| s
        .metrics
        .peak_manipulator_force
        .map_or(String::new(), |f| num(f[1]))),
    metric!("time_at_force_limit_1", "s", |s| s
        .metrics
        .time_at_force_limit
        .map_or(String::new(), |f| num(f[0]))),
    metric!("time_at_force_limit_2", "s", |s| s
        .metrics
        .time_at_force_limit
        .map_or(String::new(), |f| num(f[1]))),
    metric!("opposing_firing_time", "s", |s| num(s
        .metrics
        .opposing_firing_time)),
    metric!("opposing_impulse", "N s", |s| num(s
        .metrics
        .opposing_impulse)),
    metric!("impulse_manoeuvre", "N s", |s| num(s
        .metrics
        .impulse_manoeuvre)),
    metric!("impulse_hold", "N s", |s| num(s.metrics.impulse_hold)),
    // Contacts (runs with `manipulators.stops = true`; empty otherwise).
    metric!("impacts_1", "", |s| contact(s, |c| c.impacts[0]
        .to_string())),
    metric!("impacts_2", "", |s| contact(s, |c| c.impacts[1]
        .to_string())),
    metric!("largest_impact_impulse", "N s", |s| contact(s, |c| num(
        c.largest_impact_impulse
    ))),
    metric!("impact_energy_dissipated", "J", |s| contact(s, |c| num(
        c.impact_energy_dissipated
    ))),
    metric!("accumulations_1", "", |s| contact(s, |c| c.accumulations
        [0]
    .to_string())),
    metric!("accumulations_2", "", |s| contact(s, |c| c.accumulations
        [1]
    .to_string())),
    metric!("time_locked_1", "s", |s| contact(s, |c| num(
        c.time_locked[0]
    ))),
    metric!("time_locked_2", "s", |s| contact(s, |c| num(
        c.time_locked[1]
    ))),
    metric!("time_out_of_contact_1", "s", |s| contact(s, |c| num(
        c.time_out_of_contact[0]
    ))),
    metric!("time_out_of_contact_2", "s", |s| contact(s, |c| num(
        c.time_out_of_contact[1]
    ))),
    metric!("contact_losses_1", "", |s| contact(s, |c| c.contact_losses
        [0]
    .to_string())),
    metric!("contact_losses_2", "", |s| contact(s, |c| c.contact_losses
        [1]
    .to_string())),
    metric!("steps", "", |s| s.steps.to_string()),
    metric!("rejected_steps", "", |s| s.rejected_steps.to_string()),
    metric!("rhs_evals", "", |s| s.rhs_evals.to_string()),
    metric!("events", "", |s| s.events.to_string()),
];

/// How a run ended (the `status` column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Ran to the end.
    Ok,
    /// Started but stopped part-way (the metrics cover the partial run).
    Failed,
    /// Its scenario was rejected (a drawn value out of range, ...): no metrics.
    Invalid,
    /// Stopped at the sweep's wall-clock limit per run (`--run-timeout`): no metrics, since
    /// how far it got depends on the machine.
    Timeout,
}

impl Status {
    /// Every status, in the order of the report's counts.
    pub const ALL: [Status; 4] = [Status::Ok, Status::Failed, Status::Invalid, Status::Timeout];

    /// As written in runs.csv.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Failed => "failed",
            Status::Invalid => "invalid",
            Status::Timeout => "timeout",
        }
    }
}

/// The header of runs.csv for `sweep`.
pub fn header(sweep: &Sweep) -> Vec<String> {
    let mut h: Vec<String> = ["run", "sample", "base"].map(String::from).to_vec();
    h.extend(sweep.params.iter().map(|p| p.name.clone()));
    h.push("status".into());
    h.push("error".into());
    h.extend(METRICS.iter().map(|m| m.name.to_owned()));
    h
}

/// One row: the run's identity and parameters, its status and message, its metrics.
pub fn row(
    sweep: &Sweep,
    spec: &RunSpec,
    status: Status,
    error: Option<&str>,
    summary: Option<&Summary>,
) -> Vec<String> {
    let mut r = vec![
        spec.run.to_string(),
        spec.sample.to_string(),
        sweep.bases[spec.base].label.clone(),
    ];
    match &spec.values {
        Ok(v) => r.extend(v.iter().map(format_value)),
        Err(_) => r.extend(sweep.params.iter().map(|_| String::new())),
    }
    r.push(status.as_str().to_owned());
    // One line per row, whatever the message.
    r.push(error.map_or(String::new(), |e| {
        e.split(['\n', '\r'])
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join("; ")
    }));
    match summary {
        Some(s) => r.extend(METRICS.iter().map(|m| (m.get)(s))),
        None => r.extend(METRICS.iter().map(|_| String::new())),
    }
    r
}

/// A runs.csv read back: its header and complete rows.
#[derive(Debug, Clone, PartialEq)]
pub struct RunsTable {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, in file order.
    pub rows: Vec<Vec<String>>,
}

impl RunsTable {
    /// Reads `path`. Only newline-terminated lines count: a row cut short by an interruption
    /// is dropped (its run is not done). Rows whose field count differs from the header's
    /// are an error.
    pub fn read(path: &Path) -> Result<Self, String> {
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let end = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(&bytes[..end]);
        let header: Vec<String> = rdr
            .headers()
            .map_err(|e| format!("{}: {e}", path.display()))?
            .iter()
            .map(str::to_owned)
            .collect();
        if header.is_empty() {
            return Err(format!("{}: no header line", path.display()));
        }
        let mut rows = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| format!("{}: {e}", path.display()))?;
            rows.push(rec.iter().map(str::to_owned).collect());
        }
        Ok(Self { header, rows })
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The run index of each row (the `run` column).
    pub fn run_indices(&self) -> Result<Vec<u64>, String> {
        let c = self.column("run").ok_or("runs.csv has no `run` column")?;
        self.rows
            .iter()
            .map(|r| {
                r[c].parse()
                    .map_err(|_| format!("bad run index `{}`", r[c]))
            })
            .collect()
    }

    /// Sorts the rows by run index.
    pub fn sort(&mut self) -> Result<(), String> {
        let idx = self.run_indices()?;
        let mut keyed: Vec<(u64, Vec<String>)> = idx.into_iter().zip(self.rows.drain(..)).collect();
        keyed.sort_by_key(|(k, _)| *k);
        self.rows = keyed.into_iter().map(|(_, r)| r).collect();
        Ok(())
    }

    /// Writes the table to `path` atomically (a temporary file, then a rename).
    pub fn write_atomic(&self, path: &Path) -> std::io::Result<()> {
        self.write_atomic_on(&Storage::disk(), path)
    }

    /// [`RunsTable::write_atomic`] through `storage`.
    pub fn write_atomic_on(&self, storage: &Storage, path: &Path) -> std::io::Result<()> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.header)?;
        for r in &self.rows {
            w.write_record(r)?;
        }
        let bytes = w.into_inner().map_err(|e| e.into_error())?;
        storage.write_atomic(path, &bytes)
    }
}
