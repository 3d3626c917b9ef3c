//! The rows of a run kept as columns, ready for numpy and pandas: one `Vec<f64>` per numeric
//! column (no allocation per row), and the text columns (`kind`, `actuator`, `contact1`,
//! `contact2`) as small integer codes into a list of categories, so that pandas builds them
//! as `Categorical`s without looking at a single string.
//!
//! The column sets are those of events.csv and trajectory.csv (docs/outputs.md): free flyers
//! or the rigid body, with the contact columns (`detail`; `contact1, contact2, lambda1,
//! lambda2`) for free flyers with stops.

use std::io;

use oosim_scenario::run::{EventRow, EventRowKind, Sink, TrajectoryRow};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};

use crate::interrupt::Interrupt;

/// The categories of `actuator` (empty: the event concerns no actuator).
const ACTUATORS: &[&str] = &[
    "",
    "thruster1",
    "thruster2",
    "manipulator1",
    "manipulator2",
    "distance1",
    "distance2",
    "arm1",
    "arm2",
];

/// The categories of `contact1`, `contact2` (an arm's contact state).
const CONTACTS: &[&str] = &["stroke", "locked_0", "locked_reach", "open"];

/// A text column as codes into its categories: `categories[codes[i]]` is row `i`'s text.
struct Coded {
    name: &'static str,
    /// Its position among all the table's columns (as in the CSV file).
    at: usize,
    codes: Vec<u8>,
    categories: Vec<&'static str>,
}

impl Coded {
    fn new(
        name: &'static str,
        at: usize,
        categories: impl IntoIterator<Item = &'static str>,
    ) -> Self {
        Self {
            name,
            at,
            codes: Vec::new(),
            categories: categories.into_iter().collect(),
        }
    }

    fn push(&mut self, text: &'static str) {
        let code = match self.categories.iter().position(|c| *c == text) {
            Some(i) => i,
            None => {
                self.categories.push(text);
                self.categories.len() - 1
            }
        };
        // numpy reads the codes as int8: at most 128 categories (the sets above are fixed).
        assert!(code < 128, "more than 128 categories in `{}`", self.name);
        self.codes.push(code as u8);
    }
}

/// A table: numeric columns and coded text columns.
struct Table {
    names: Vec<&'static str>,
    columns: Vec<Vec<f64>>,
    coded: Vec<Coded>,
}

impl Table {
    fn new(names: Vec<&'static str>, coded: Vec<Coded>) -> Self {
        Self {
            columns: vec![Vec::new(); names.len()],
            names,
            coded,
        }
    }

    /// The table for Python: `names` (the numeric columns, in file order), `rows`, `data`
    /// (the numeric columns one after the other, little-endian `f64` bytes: a `(columns,
    /// rows)` block numpy wraps without a copy) and `coded`, a list of `(position, name,
    /// codes, categories)` (codes: one byte per row; position: among all the columns, to be
    /// inserted in list order).
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rows = self.columns.first().map_or(0, Vec::len);
        let d = PyDict::new(py);
        d.set_item("names", self.names.clone())?;
        d.set_item("rows", rows)?;
        let bytes = PyBytes::new_with(py, 8 * rows * self.columns.len(), |buf| {
            for (chunk, v) in buf.chunks_exact_mut(8).zip(self.columns.iter().flatten()) {
                chunk.copy_from_slice(&v.to_le_bytes());
            }
            Ok(())
        })?;
        d.set_item("data", bytes)?;
        let coded = self
            .coded
            .iter()
            .map(|c| {
                Ok((
                    c.at,
                    c.name,
                    PyBytes::new(py, &c.codes),
                    PyTuple::new(py, &c.categories)?,
                ))
            })
            .collect::<PyResult<Vec<_>>>()?;
        d.set_item("coded", coded)?;
        Ok(d)
    }
}

/// Which columns a run's files have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Free flyers (`x0, v0, x1, v1, x2, v2`), not the rigid body (`x, v`).
    pub free_flyers: bool,
    /// Free flyers with stops: the contact columns.
    pub contacts: bool,
}

impl Layout {
    /// The layout of a scenario's files, as the CLI's writer chooses it.
    pub fn of(scenario: &oosim_scenario::Scenario) -> Self {
        let free_flyers = matches!(
            scenario.plant,
            oosim_scenario::config::PlantConfig::FreeFlyers(_)
        );
        Self {
            free_flyers,
            contacts: free_flyers && scenario.manipulators.stops,
        }
    }

    fn state(self) -> &'static [&'static str] {
        if self.free_flyers {
            &["x0", "v0", "x1", "v1", "x2", "v2"]
        } else {
            &["x", "v"]
        }
    }

    /// trajectory.csv's columns: the numeric ones, and the coded `contact1, contact2`.
    fn trajectory(self) -> Table {
        let mut names = vec!["t"];
        names.extend(self.state());
        names.extend(["x_des", "e0"]);
        if self.free_flyers {
            names.extend(["d1", "d2"]);
        }
        names.extend(["c1", "c2", "u1", "u2"]);
        if self.free_flyers {
            names.extend(["u10", "u02"]);
        }
        let mut coded = Vec::new();
        if self.contacts {
            let at = names.len();
            coded.push(Coded::new("contact1", at, CONTACTS.iter().copied()));
            coded.push(Coded::new("contact2", at + 1, CONTACTS.iter().copied()));
            names.extend(["lambda1", "lambda2"]);
        }
        Table::new(names, coded)
    }

    /// events.csv's columns: `t`, coded `kind` and `actuator`, `value`, `detail` (with
    /// contacts), the state.
    fn events(self) -> Table {
        let mut names = vec!["t", "value"];
        if self.contacts {
            names.push("detail");
        }
        names.extend(self.state());
        let coded = vec![
            Coded::new("kind", 1, EventRowKind::ALL.iter().map(|k| k.name())),
            Coded::new("actuator", 2, ACTUATORS.iter().copied()),
        ];
        Table::new(names, coded)
    }
}

/// A [`Sink`] that keeps the rows as columns ([`Table`]) and stops the run on Ctrl-C
/// ([`Interrupt`]).
pub struct ColumnSink {
    layout: Layout,
    trajectory: Table,
    events: Table,
    /// The poll for Ctrl-C, asked after every accepted step.
    pub interrupt: Interrupt,
}

impl ColumnSink {
    /// An empty sink for a run with files of `layout`.
    pub fn new(layout: Layout) -> Self {
        Self {
            layout,
            trajectory: layout.trajectory(),
            events: layout.events(),
            interrupt: Interrupt::default(),
        }
    }

    /// The trajectory table for Python (see [`Table::to_py`]).
    pub fn trajectory_to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.trajectory.to_py(py)
    }

    /// The events table for Python (see [`Table::to_py`]).
    pub fn events_to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.events.to_py(py)
    }
}

impl Sink for ColumnSink {
    fn trajectory(&mut self, r: &TrajectoryRow) -> io::Result<()> {
        let s = &r.signals;
        let ff = self.layout.free_flyers;
        let mut cols = self.trajectory.columns.iter_mut();
        let mut push = |v: f64| cols.next().expect("one column per value").push(v);
        push(r.t);
        r.state.iter().for_each(|&v| push(v));
        push(s.x_des);
        push(s.e0);
        if ff {
            push(s.distances[0]);
            push(s.distances[1]);
        }
        push(s.commands[0]);
        push(s.commands[1]);
        push(s.thrust[0]);
        push(s.thrust[1]);
        if ff {
            push(s.manipulators[0]);
            push(s.manipulators[1]);
        }
        if self.layout.contacts {
            push(s.constraints[0]);
            push(s.constraints[1]);
            for (c, state) in self.trajectory.coded.iter_mut().zip(s.contact) {
                c.push(state.name());
            }
        }
        Ok(())
    }

    fn event(&mut self, r: &EventRow) -> io::Result<()> {
        let mut cols = self.events.columns.iter_mut();
        let mut push = |v: f64| cols.next().expect("one column per value").push(v);
        push(r.t);
        push(r.value);
        if self.layout.contacts {
            push(r.detail);
        }
        r.state.iter().for_each(|&v| push(v));
        self.events.coded[0].push(r.kind.name());
        self.events.coded[1].push(r.actuator);
        Ok(())
    }

    fn should_stop(&self) -> bool {
        self.interrupt.poll()
    }

    fn stop_reason(&self) -> Option<String> {
        self.interrupt
            .fired()
            .then(|| "interrupted (Ctrl-C)".to_owned())
    }
}
