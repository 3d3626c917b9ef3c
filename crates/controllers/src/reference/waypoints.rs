//! A reference from data: waypoints `(t_i, x_i)` (and optionally `v_i`) joined by a piecewise
//! quintic that is continuous in position, velocity and acceleration (C2), so the
//! backstepping's feed-forward `ad = xd''` exists everywhere and is continuous.
//!
//! At each waypoint the interpolant takes the data position `x_i`, a velocity `v_i` and an
//! acceleration `a_i`:
//!
//! - `v_i` is given, or is the derivative at `t_i` of the polynomial of degree <= 7 through
//!   the eight waypoints nearest `t_i` (all of them when there are fewer than eight);
//! - `a_i` is the second derivative at `t_i` of that same polynomial, or, when velocities are
//!   given, the derivative at `t_i` of the polynomial of degree <= 6 through the seven nearest
//!   given velocities.
//!
//! These local fits are exact for polynomials of degree <= 7, so the estimates' error on
//! smooth data (`O(h^7)` in velocity, `O(h^6)` in acceleration for a spacing `h`) is below the
//! quintic's own (`O(h^4)` in acceleration): the paper's sine sampled once a second comes back
//! to 4e-10 m/s^2 in acceleration. On noisy data such fits amplify the noise in the
//! derivatives: smooth such data before giving it as waypoints.
//!
//! Each piece `[t_i, t_{i+1}]` is then the quintic Hermite polynomial matching
//! `(x, v, a)` at both of its ends. Since neighbouring pieces share `(x_i, v_i, a_i)`, the
//! curve is C2; its jerk jumps at the waypoints, which are therefore the reference's
//! breakpoints. Waypoints sampled from any polynomial of degree <= 5 (at least six of them;
//! velocities, if given, its derivative) reproduce it exactly, up to rounding. Before the first
//! waypoint and after the last the reference holds the end position with zero velocity.

use serde::{Deserialize, Serialize};

use super::exosystem::{Exosystem, EXO_DIM_MAX};
use crate::error::{check, ControllerError};

/// The waypoints as given (the serialized form of [`Waypoints`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointData {
    /// Waypoint times (s), strictly increasing, at least 2.
    pub times: Vec<f64>,
    /// Desired body positions at `times` (m).
    pub positions: Vec<f64>,
    /// Desired body velocities at `times` (m/s); estimated from the positions if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocities: Option<Vec<f64>>,
}

/// A validated set of waypoints with its piecewise quintic (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "WaypointData", into = "WaypointData")]
pub struct Waypoints {
    data: WaypointData,
    /// Per piece `i` (between waypoints `i` and `i + 1`): the coefficients `c_0..c_5` of
    /// `xd(t) = sum_j c_j (t - t_i)^j` (m/s^j).
    pieces: Vec<[f64; 6]>,
}

impl TryFrom<WaypointData> for Waypoints {
    type Error = ControllerError;
    fn try_from(d: WaypointData) -> Result<Self, ControllerError> {
        Waypoints::new(d.times, d.positions, d.velocities)
    }
}

impl From<Waypoints> for WaypointData {
    fn from(w: Waypoints) -> Self {
        w.data
    }
}

/// Checks the data: equal lengths, at least 2 waypoints, finite values, times strictly
/// increasing.
fn validate(t: &[f64], x: &[f64], v: Option<&[f64]>) -> Result<(), ControllerError> {
    check(
        t.len() >= 2,
        "times",
        t.len() as f64,
        "at least 2 waypoints",
    )?;
    check(
        x.len() == t.len(),
        "positions",
        x.len() as f64,
        "as many positions as times",
    )?;
    if let Some(v) = v {
        check(
            v.len() == t.len(),
            "velocities",
            v.len() as f64,
            "as many velocities as times",
        )?;
        for &vi in v {
            check(vi.is_finite(), "velocities", vi, "finite (m/s)")?;
        }
    }
    for &xi in x {
        check(xi.is_finite(), "positions", xi, "finite (m)")?;
    }
    for &ti in t {
        check(ti.is_finite(), "times", ti, "finite (s)")?;
    }
    for w in t.windows(2) {
        check(w[1] > w[0], "times", w[1], "strictly increasing (s)")?;
    }
    Ok(())
}

/// Value, first and second derivative at `at` of the polynomial interpolating `(ts, ys)`
/// (Newton's divided differences on the nodes shifted by `at`).
fn poly_derivatives(ts: &[f64], ys: &[f64], at: f64) -> [f64; 3] {
    let s: Vec<f64> = ts.iter().map(|t| t - at).collect();
    let mut d = ys.to_vec();
    for j in 1..d.len() {
        for i in (j..d.len()).rev() {
            d[i] = (d[i] - d[i - 1]) / (s[i] - s[i - j]);
        }
    }
    // Horner on the Newton form at s = 0, carrying the first two derivatives.
    let n = d.len() - 1;
    let (mut p, mut p1, mut p2) = (d[n], 0.0, 0.0);
    for j in (0..n).rev() {
        let f = -s[j];
        p2 = p2 * f + 2.0 * p1;
        p1 = p1 * f + p;
        p = p * f + d[j];
    }
    [p, p1, p2]
}

/// The `m` consecutive indices nearest `i` (of `n`), as `start..start + m`.
fn window(i: usize, n: usize, m: usize) -> std::ops::Range<usize> {
    let m = m.min(n);
    let start = i.saturating_sub((m - 1) / 2).min(n - m);
    start..start + m
}

/// The quintic Hermite piece on `[0, h]` matching `(x, v, a)` at both ends: its coefficients
/// `c_0..c_5` (m/s^j).
fn hermite(h: f64, [x0, v0, a0]: [f64; 3], [x1, v1, a1]: [f64; 3]) -> [f64; 6] {
    let dx = x1 - x0;
    let (h2, h3) = (h * h, h * h * h);
    [
        x0,
        v0,
        0.5 * a0,
        (20.0 * dx - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h2) / (2.0 * h3),
        (-30.0 * dx + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h2) / (2.0 * h3 * h),
        (12.0 * dx - 6.0 * (v1 + v0) * h - (a0 - a1) * h2) / (2.0 * h3 * h2),
    ]
}

impl Waypoints {
    /// Validated waypoints: `times` (s) strictly increasing, at least 2, `positions` (m) and
    /// `velocities` (m/s, optional) as many, every value finite.
    pub fn new(
        times: Vec<f64>,
        positions: Vec<f64>,
        velocities: Option<Vec<f64>>,
    ) -> Result<Self, ControllerError> {
        validate(&times, &positions, velocities.as_deref())?;
        let n = times.len();
        let ends: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let (v, a) = match &velocities {
                    None => {
                        let w = window(i, n, 8);
                        let [_, v, a] =
                            poly_derivatives(&times[w.clone()], &positions[w], times[i]);
                        (v, a)
                    }
                    Some(v) => {
                        let w = window(i, n, 7);
                        (
                            v[i],
                            poly_derivatives(&times[w.clone()], &v[w], times[i])[1],
                        )
                    }
                };
                [positions[i], v, a]
            })
            .collect();
        let pieces = (0..n - 1)
            .map(|i| hermite(times[i + 1] - times[i], ends[i], ends[i + 1]))
            .collect();
        Ok(Self {
            data: WaypointData {
                times,
                positions,
                velocities,
            },
            pieces,
        })
    }

    /// The waypoint times (s).
    pub fn times(&self) -> &[f64] {
        &self.data.times
    }

    /// The waypoint positions (m).
    pub fn positions(&self) -> &[f64] {
        &self.data.positions
    }

    /// The given waypoint velocities (m/s), if any.
    pub fn velocities(&self) -> Option<&[f64]> {
        self.data.velocities.as_deref()
    }

    /// The piece index for `t` (s): `i` with `t_i <= t < t_{i+1}`, or `None` outside
    /// `[t_0, t_last)`. At a waypoint, the piece starting there.
    fn piece(&self, t: f64) -> Option<usize> {
        let i = self.data.times.partition_point(|&c| c <= t);
        (i >= 1 && i < self.data.times.len()).then(|| i - 1)
    }

    /// `[xd, xd', ..., xd^(5)]` (m to m/s^5) at `t` (s); the held end outside the waypoints.
    pub(super) fn all_derivatives(&self, t: f64) -> [f64; 6] {
        let Some(i) = self.piece(t) else {
            let x = if t < self.data.times[0] {
                self.data.positions[0]
            } else {
                self.data.positions[self.data.positions.len() - 1]
            };
            return [x, 0.0, 0.0, 0.0, 0.0, 0.0];
        };
        let c = &self.pieces[i];
        let s = t - self.data.times[i];
        let mut out = [0.0; 6];
        // d^k/ds^k of sum_j c_j s^j, by Horner with the falling factorials.
        for (k, o) in out.iter_mut().enumerate() {
            let mut acc = 0.0;
            for j in (k..6).rev() {
                let falling: f64 = ((j - k + 1)..=j).map(|m| m as f64).product();
                acc = acc * s + c[j] * falling;
            }
            *o = acc;
        }
        out
    }

    /// `[xd, xd', xd'', xd''']` (m, m/s, m/s^2, m/s^3) at `t` (s).
    pub(super) fn derivatives(&self, t: f64) -> [f64; 4] {
        let d = self.all_derivatives(t);
        [d[0], d[1], d[2], d[3]]
    }

    /// The piece at `t` as a nilpotent chain of five states (see [`Exosystem::chain`]).
    pub(super) fn exosystem(&self, t: f64) -> Exosystem {
        let d = self.all_derivatives(t);
        let mut state = [0.0; EXO_DIM_MAX];
        state.copy_from_slice(&d[..EXO_DIM_MAX]);
        Exosystem::chain(state, d[5])
    }

    /// The first waypoint strictly after `t` (s), or `None`.
    pub(super) fn next_breakpoint(&self, t: f64) -> Option<f64> {
        let i = self.data.times.partition_point(|&c| c <= t);
        self.data.times.get(i).copied()
    }

    /// The largest `|xd^(k)|` (k = 0..3) over the waypoints' span, sampled at 64 equal
    /// intervals of every piece (m/s^k): an estimate for the loader's warnings.
    pub fn peak(&self, k: usize) -> f64 {
        let t = &self.data.times;
        let mut best: f64 = 0.0;
        for i in 0..t.len() - 1 {
            for j in 0..=64 {
                let at = t[i] + (t[i + 1] - t[i]) * j as f64 / 64.0;
                let at = if j == 64 { t[i + 1].next_down() } else { at };
                best = best.max(self.all_derivatives(at)[k].abs());
            }
        }
        best
    }
}
