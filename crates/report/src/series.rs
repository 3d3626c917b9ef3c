//! Time series taken from a run's trajectory rows, and the cumulative energies of Fig. 11.

use oosim_scenario::run::TrajectoryRow;

/// `(t, f(row))` for every row.
pub fn signal(rows: &[TrajectoryRow], f: impl Fn(&TrajectoryRow) -> f64) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.t, f(r))).collect()
}

/// Velocities `[v0, v1, v2]` of a row (the rigid body's `v` for all three).
fn velocities(r: &TrajectoryRow) -> [f64; 3] {
    match r.state.len() {
        6 => [r.state[1], r.state[3], r.state[5]],
        _ => [r.state[1]; 3],
    }
}

/// Thruster power `|u1 v1| + |u2 v2|` (W).
pub fn thruster_power(r: &TrajectoryRow) -> f64 {
    let v = velocities(r);
    (r.signals.thrust[0] * v[1]).abs() + (r.signals.thrust[1] * v[2]).abs()
}

/// Manipulator powers `[P1, P2] = [u10 (v1 - v0), u02 (v2 - v0)]` (W).
pub fn manipulator_power(r: &TrajectoryRow) -> [f64; 2] {
    let v = velocities(r);
    [
        r.signals.manipulators[0] * (v[1] - v[0]),
        r.signals.manipulators[1] * (v[2] - v[0]),
    ]
}

/// Thruster impulse rate `|u1| + |u2|` (N).
pub fn thrust_magnitude(r: &TrajectoryRow) -> f64 {
    r.signals.thrust[0].abs() + r.signals.thrust[1].abs()
}

/// The running integral of `f` over the rows by the trapezoidal rule (rows at the same
/// instant, the two sides of an event, add nothing but carry the jump).
pub fn cumulative(rows: &[TrajectoryRow], f: impl Fn(&TrajectoryRow) -> f64) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(rows.len());
    let mut acc = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    for r in rows {
        let y = f(r);
        if let Some((t0, y0)) = prev {
            acc += 0.5 * (y + y0) * (r.t - t0);
        }
        out.push((r.t, acc));
        prev = Some((r.t, y));
    }
    out
}

/// The cumulative energies of Fig. 11(c, d) (J): thruster work, manipulator energy without
/// recuperation (`max(P1, 0) + max(P2, 0)`), with recuperation (`P1 + P2`).
pub struct Energies {
    /// `integral |u1 v1| + |u2 v2| dt`.
    pub thruster_work: Vec<(f64, f64)>,
    /// `integral max(P1,0) + max(P2,0) dt`.
    pub manipulator: Vec<(f64, f64)>,
    /// `integral P1 + P2 dt`.
    pub manipulator_recuperated: Vec<(f64, f64)>,
}

impl Energies {
    /// From the trajectory rows.
    pub fn of(rows: &[TrajectoryRow]) -> Self {
        Self {
            thruster_work: cumulative(rows, thruster_power),
            manipulator: cumulative(rows, |r| {
                let p = manipulator_power(r);
                p[0].max(0.0) + p[1].max(0.0)
            }),
            manipulator_recuperated: cumulative(rows, |r| {
                let p = manipulator_power(r);
                p[0] + p[1]
            }),
        }
    }

    /// Thruster work plus manipulator energy, without (`recuperate = false`) or with
    /// recuperation.
    pub fn total(&self, recuperate: bool) -> Vec<(f64, f64)> {
        let m = if recuperate {
            &self.manipulator_recuperated
        } else {
            &self.manipulator
        };
        self.thruster_work
            .iter()
            .zip(m)
            .map(|(a, b)| (a.0, a.1 + b.1))
            .collect()
    }
}

/// The last value of a series (0 if empty).
pub fn last(s: &[(f64, f64)]) -> f64 {
    s.last().map_or(0.0, |p| p.1)
}
