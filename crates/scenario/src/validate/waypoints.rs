//! `[reference] kind = "waypoints"`: the points themselves (the loader has read a `file` into
//! them by now, checking the file line by line; these checks cover inline points).

use super::{num, Checker};
use crate::config::WaypointsConfig;
use crate::diagnostic::{ErrorClass, WarningClass};

/// Inline or from a file (not both, not neither), at least 2 points, equal lengths, finite
/// values, times strictly increasing; a warning if the last waypoint is after the end of the
/// run (`duration`, s).
pub(super) fn check_waypoints(c: &mut Checker, w: &WaypointsConfig, duration: f64) {
    if w.file.is_some() {
        if w.times.is_some() || w.positions.is_some() || w.velocities.is_some() {
            c.conflict(
                "reference.file",
                "`reference.file` and inline waypoints (`times`, `positions`, `velocities`) are both given: \
                 the waypoints come from one or the other"
                    .to_owned(),
                "`file` and inline points".to_owned(),
                "either `file` alone or `times` and `positions` (and optionally `velocities`)",
            );
        } else {
            // Only a scenario built in code can get here: the loader reads the file.
            c.conflict(
                "reference.file",
                "`reference.file` is read by the scenario loader only: in a scenario built in code, give `times` and `positions`"
                    .to_owned(),
                "`file`".to_owned(),
                "`times` and `positions` (and optionally `velocities`)",
            );
        }
        return;
    }
    let (Some(times), Some(positions)) = (&w.times, &w.positions) else {
        let key = if w.times.is_none() {
            "times"
        } else {
            "positions"
        };
        c.error(
            ErrorClass::MissingKey,
            &format!("reference.{key}"),
            format!(
                "`reference.{key}` is required for kind = \"waypoints\" (or give the points in `reference.file`, a CSV file `t,x[,v]`)"
            ),
            String::new(),
            "an array of numbers, or `file = \"points.csv\"` instead of `times` and `positions`",
        );
        return;
    };
    let n = times.len();
    if n < 2 {
        c.error(
            ErrorClass::WrongLength,
            "reference.times",
            format!("`reference.times` has {n} element(s): waypoints need at least 2"),
            format!("{n} element(s)"),
            "at least 2 times",
        );
    }
    let mut lengths_ok = true;
    for (key, len) in [
        ("positions", Some(positions.len())),
        ("velocities", w.velocities.as_ref().map(Vec::len)),
    ] {
        if let Some(len) = len.filter(|&len| len != n) {
            lengths_ok = false;
            c.error(
                ErrorClass::WrongLength,
                &format!("reference.{key}"),
                format!("`reference.{key}` has {len} element(s) but `reference.times` has {n}: one per waypoint"),
                format!("{len} element(s)"),
                &format!("{n} elements, as many as `reference.times`"),
            );
        }
    }
    let columns = [
        ("times", Some(times), "waypoint time, s"),
        ("positions", Some(positions), "waypoint position, m"),
        (
            "velocities",
            w.velocities.as_ref(),
            "waypoint velocity, m/s",
        ),
    ];
    for (key, values, what) in columns {
        for (i, &v) in values.into_iter().flatten().enumerate() {
            c.finite(&format!("reference.{key}[{i}]"), v, what);
        }
    }
    if !lengths_ok {
        return;
    }
    let last = times[n - 1];
    if last.is_finite() && duration.is_finite() && last > duration {
        c.warn(
            WarningClass::ReferenceEndsAfterRun,
            "reference.times",
            format!(
                "`reference`: the last waypoint is at {} s, after the end of the run (`duration` = {} s): the run stops \
                 while the reference still moves",
                num(last),
                num(duration)
            ),
        );
    }
    for i in 1..n {
        let (a, b) = (times[i - 1], times[i]);
        if a.is_finite() && b.is_finite() && b <= a {
            c.error(
                ErrorClass::OutOfRange,
                &format!("reference.times[{i}]"),
                format!(
                    "`reference.times[{i}]` = {} s is not after `reference.times[{}]` = {} s: waypoint times must be strictly increasing",
                    num(b),
                    i - 1,
                    num(a)
                ),
                num(b),
                &format!("> {} s", num(a)),
            );
        }
    }
}
