//! Sweeps and Monte Carlo: a sweep file names base scenarios and the keys to vary; every run
//! is the base's value tree with those keys set, loaded and validated like a hand-written
//! scenario, and run without outputs. See `docs/sweeps.md`.
//!
//! Run `k` depends on the sweep file and `k` only ([`Sweep::spec`]), so results do not
//! depend on the thread count, the order of completion or the shard.

mod check;
mod error;
mod exec;
mod limits;
mod merge;
mod meta;
mod path;
mod plan;
mod plot;
mod report;
mod resume;
mod rows;
mod schema;
mod spec;

pub use check::{key_mistake, KeyMistake};
pub use error::{InvalidSweep, SweepError};
pub use exec::{
    execute, run_one, run_one_within, write_atomic, ExecError, ExecOptions, ExecOutcome, RunDone,
    SWEEP_DIRS, SWEEP_FILES,
};
pub use limits::{MAX_RUNS, MAX_SHAPES};
pub use merge::{merge, merge_with, MergeError};
pub use meta::{base_warnings, BaseProvenance, Shard, SweepMeta};
pub use path::{KeyPath, PathError, Segment};
pub use plan::{format_value, RunSpec, PARAM_STREAM};
pub use report::write_report;
pub use rows::{header, Metric, RunsTable, Status, METRICS};
pub use spec::{Base, Domain, Mode, Param, Sweep, Target, RESERVED};
