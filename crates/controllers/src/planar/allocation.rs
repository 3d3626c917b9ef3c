//! On-off thruster allocation: which subset of a robot's enabled thrusters to fire for a
//! desired force and torque (docs/planar.md, "On-off allocation").
//!
//! Wrenches are compared in a scaled space `w~ = (Fx, Fy, T / l)` (N) with a torque length
//! `l` (m), so that a newton of force and a newton-metre of torque weigh alike at `l = 1 m`.
//! For the command `c` (scaled the same way) and a subset `S` with summed wrench `w~_S` the
//! cost is
//!
//! ```text
//! J(S) = |c - w~_S|^2 + sum_{k in S} ( |w~_k| (2 ft_k - |w~_k|) + lambda fm_k )
//! ```
//!
//! where `ft_k` is thruster `k`'s trigger (N) and `lambda` (N) the propellant weight. The
//! per-thruster term is the deadband that generalises the trigger: for a single thruster,
//! `J({k}) - J({}) = 2 |w~_k| (ft_k - c . w~_k / |w~_k|) + lambda fm_k`, so it fires against
//! doing nothing exactly when the command's projection on its wrench exceeds
//! `ft_k + lambda fm_k / (2 |w~_k|)`; one thruster along a line with `lambda = 0` is the
//! one-dimensional rule `c >= ft`.
//!
//! Hysteresis generalises the Schmitt trigger: leaving the current subset `S` for `S'` costs
//! `H(S xor S') = sum_{k in S xor S'} 2 h_k |w~_k|` on top (so one thruster switches on at
//! `ft + h` and off at `ft - h`). The allocation keeps `S` while the **margin**
//! `min_{S' != S} ( J(S') - J(S) + H(S xor S') )` is positive. Every gap is affine in `c`
//! (the `|c|^2` cancels), so the margin is a continuous, piecewise-affine function of the
//! command, and its zero set is the boundary of the region of the precomputed partition of
//! command space in which `S` stays chosen: the closed loop watches it as a falling guard and
//! switches to the competitor that reached zero, so switching instants are located like the
//! one-dimensional valves' (docs/model.md).
//!
//! Subsets with the same summed wrench (twins: in the default layout, for instance, one
//! thruster of face `+x` with one of face `+y` gives the same force and torque as the other two
//! of those faces) have gaps that do not depend on the command: `J(S') - J(S) + H(S xor S')`
//! with `w~_S' = w~_S` is a constant, and it is `>= 0` for a subset the allocation chose (the
//! choice took the cheaper twin, and `H` obeys the triangle inequality). A twin can therefore
//! never take over by a change of the command, and it is left out of the margin: without
//! hysteresis its gap is `0` for every command, the margin would be `<= 0` everywhere, and a
//! falling guard on it could never fire again (the subset stayed on whatever the command did).
//! Wrenches are twins when they agree to [`TWIN_TOLERANCE`] of the sum of the thrusters'
//! `|w~_k|` in every component.
//!
//! Everything per subset is precomputed at construction: `2^n` subsets for `n <= 12` enabled
//! thrusters (4096 at most).

use serde::{Deserialize, Serialize};

use crate::error::{check, ControllerError};

/// Largest number of enabled thrusters per robot the exhaustive allocation accepts.
pub const MAX_ALLOCATED: usize = 12;

/// Relative tolerance (of the sum of the thrusters' scaled wrench lengths) within which two
/// subsets' summed wrenches count as the same (twins, left out of each other's margin).
pub const TWIN_TOLERANCE: f64 = 1e-9;

/// One enabled thruster as the allocation sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AllocatedThruster {
    /// Its wrench on the robot when open `(Fx, Fy, T)` (N, N, N m, robot frame).
    pub wrench: [f64; 3],
    /// Its force `fm` (N), for the propellant weight.
    pub force: f64,
    /// Its trigger `ft` (N), >= 0: the deadband.
    pub trigger: f64,
    /// Its hysteresis half-width `h` (N), >= 0.
    pub hysteresis: f64,
}

/// The allocation's own parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllocationConfig {
    /// Torque length `l` (m), > 0: torques are divided by it before comparison. (default 1)
    #[serde(default = "one")]
    pub torque_length: f64,
    /// Propellant weight `lambda` (N), >= 0: cost per newton of open thrust. (default 0)
    #[serde(default)]
    pub propellant_weight: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for AllocationConfig {
    fn default() -> Self {
        Self {
            torque_length: 1.0,
            propellant_weight: 0.0,
        }
    }
}

/// The precomputed allocation of one robot: per subset (bit `k` of the mask = thruster `k`),
/// its scaled summed wrench and the constant part of its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Allocation {
    torque_length: f64,
    /// `w~_S` per mask (N).
    wrench: Vec<[f64; 3]>,
    /// `|w~_S|^2 + sum_k (deadband_k + lambda fm_k)` per mask (N^2).
    constant: Vec<f64>,
    /// `H(mask)` (N^2): the hysteresis cost of toggling the thrusters in `mask`.
    toggle: Vec<f64>,
    /// Raw (unscaled) summed wrench per mask (N, N, N m).
    raw: Vec<[f64; 3]>,
    /// Per mask: the smallest mask with the same scaled summed wrench (its twin class).
    class: Vec<u16>,
}

/// The allocation's decision relative to the current subset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Competitor {
    /// The subset with the smallest gap (mask).
    pub mask: u16,
    /// The margin: its gap `J(S') - J(S) + H(S xor S')` (N^2); positive keeps the current.
    pub margin: f64,
}

impl Allocation {
    /// Precomputes the allocation over `thrusters` (at most [`MAX_ALLOCATED`]).
    pub fn new(
        thrusters: &[AllocatedThruster],
        config: AllocationConfig,
    ) -> Result<Self, ControllerError> {
        check(
            thrusters.len() <= MAX_ALLOCATED,
            "enabled thrusters",
            thrusters.len() as f64,
            "at most 12 per robot",
        )?;
        check(
            config.torque_length.is_finite() && config.torque_length > 0.0,
            "torque_length",
            config.torque_length,
            "finite and > 0 m",
        )?;
        check(
            config.propellant_weight.is_finite() && config.propellant_weight >= 0.0,
            "propellant_weight",
            config.propellant_weight,
            "finite and >= 0 N",
        )?;
        for t in thrusters {
            check(
                t.force.is_finite() && t.force > 0.0,
                "force",
                t.force,
                "finite and > 0 N",
            )?;
            check(
                t.trigger.is_finite() && t.trigger >= 0.0,
                "trigger",
                t.trigger,
                "finite and >= 0 N",
            )?;
            check(
                t.hysteresis.is_finite() && t.hysteresis >= 0.0,
                "hysteresis",
                t.hysteresis,
                "finite and >= 0 N",
            )?;
        }
        let l = config.torque_length;
        let scaled: Vec<[f64; 3]> = thrusters
            .iter()
            .map(|t| [t.wrench[0], t.wrench[1], t.wrench[2] / l])
            .collect();
        let size = 1usize << thrusters.len();
        let mut out = Self {
            torque_length: l,
            wrench: vec![[0.0; 3]; size],
            constant: vec![0.0; size],
            toggle: vec![0.0; size],
            raw: vec![[0.0; 3]; size],
            class: Vec::new(),
        };
        for mask in 0..size {
            let (mut w, mut raw, mut c, mut h) = ([0.0; 3], [0.0; 3], 0.0, 0.0);
            for (k, (t, s)) in thrusters.iter().zip(&scaled).enumerate() {
                if mask & (1 << k) != 0 {
                    let len = norm3(s);
                    for j in 0..3 {
                        w[j] += s[j];
                        raw[j] += t.wrench[j];
                    }
                    c += len * (2.0 * t.trigger - len) + config.propellant_weight * t.force;
                    h += 2.0 * t.hysteresis * len;
                }
            }
            out.wrench[mask] = w;
            out.raw[mask] = raw;
            out.constant[mask] = c + dot3(&w, &w);
            out.toggle[mask] = h;
        }
        let scale: f64 = scaled.iter().map(norm3).sum();
        out.class = twin_classes(&out.wrench, TWIN_TOLERANCE * scale);
        Ok(out)
    }

    /// Whether the subsets `a` and `b` have the same summed wrench (to [`TWIN_TOLERANCE`]).
    pub fn twins(&self, a: u16, b: u16) -> bool {
        self.class[a as usize] == self.class[b as usize]
    }

    /// Number of thrusters allocated over.
    pub fn thruster_count(&self) -> usize {
        self.wrench.len().trailing_zeros() as usize
    }

    /// The summed wrench `(Fx, Fy, T)` (N, N, N m, robot frame) of the subset `mask`.
    pub fn wrench(&self, mask: u16) -> [f64; 3] {
        self.raw[mask as usize]
    }

    fn scale(&self, command: [f64; 3]) -> [f64; 3] {
        [command[0], command[1], command[2] / self.torque_length]
    }

    /// `J(S) - |c|^2` (N^2): the part of the cost that differs between subsets.
    #[inline]
    fn reduced(&self, mask: usize, c: &[f64; 3]) -> f64 {
        self.constant[mask] - 2.0 * dot3(c, &self.wrench[mask])
    }

    /// The full cost `J(S)` (N^2) of firing `mask` for the command `(Fx, Fy, T)` (N, N, N m).
    pub fn cost(&self, mask: u16, command: [f64; 3]) -> f64 {
        let c = self.scale(command);
        self.reduced(mask as usize, &c) + dot3(&c, &c)
    }

    /// The subset to fire for `command` starting from `current`: the minimiser of
    /// `J(S') + H(current xor S')`, keeping `current` on a tie, else the smallest mask.
    pub fn choose(&self, current: u16, command: [f64; 3]) -> u16 {
        let c = self.scale(command);
        let cur = current as usize;
        let mut best = cur;
        let mut best_cost = self.reduced(cur, &c);
        for m in 0..self.wrench.len() {
            let v = self.reduced(m, &c) + self.toggle[m ^ cur];
            if v < best_cost {
                best = m;
                best_cost = v;
            }
        }
        best as u16
    }

    /// The nearest competitor of `current` and the margin (N^2) over the subsets that are not
    /// its twins (same summed wrench, see the module docs); `None` with no such subset.
    pub fn competitor(&self, current: u16, command: [f64; 3]) -> Option<Competitor> {
        let c = self.scale(command);
        let cur = current as usize;
        let base = self.reduced(cur, &c);
        let class = self.class[cur];
        let mut best: Option<Competitor> = None;
        for m in (0..self.wrench.len()).filter(|&m| self.class[m] != class) {
            let gap = self.reduced(m, &c) + self.toggle[m ^ cur] - base;
            if best.is_none_or(|b| gap < b.margin) {
                best = Some(Competitor {
                    mask: m as u16,
                    margin: gap,
                });
            }
        }
        best
    }

    /// The margin of `current` (N^2; `+inf` without a competitor): the guard value.
    pub fn margin(&self, current: u16, command: [f64; 3]) -> f64 {
        self.competitor(current, command)
            .map_or(f64::INFINITY, |c| c.margin)
    }

    /// The rate of the gap between `current` and `other` (N^2/s) for a command rate
    /// `(Fx', Fy', T')` (N/s, N/s, N m/s): `-2 c~' . (w~_other - w~_current)`. Along the
    /// nearest competitor it is the margin's rate.
    pub fn gap_rate(&self, current: u16, other: u16, command_rate: [f64; 3]) -> f64 {
        let r = self.scale(command_rate);
        let (a, b) = (&self.wrench[current as usize], &self.wrench[other as usize]);
        -2.0 * (r[0] * (b[0] - a[0]) + r[1] * (b[1] - a[1]) + r[2] * (b[2] - a[2]))
    }
}

/// Per mask, the smallest mask whose wrench agrees with its own to `tol` in every component.
/// The masks are sorted by their projection on a generic direction; twins differ by at most
/// `2 tol` there, so they fall in one run of neighbours less than `3 tol` apart, and only
/// masks of one run are compared component by component.
fn twin_classes(wrench: &[[f64; 3]], tol: f64) -> Vec<u16> {
    const DIRECTION: [f64; 3] = [1.0, 0.618_033_988_749_895, 0.381_966_011_250_105];
    let key = |m: usize| dot3(&wrench[m], &DIRECTION);
    let mut order: Vec<usize> = (0..wrench.len()).collect();
    order.sort_by(|&a, &b| key(a).total_cmp(&key(b)));
    let mut class = vec![0u16; wrench.len()];
    let same = |a: usize, b: usize| (0..3).all(|j| (wrench[a][j] - wrench[b][j]).abs() <= tol);
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && key(order[end]) - key(order[end - 1]) <= 3.0 * tol {
            end += 1;
        }
        let run = &order[start..end];
        for &a in run {
            class[a] = run
                .iter()
                .copied()
                .filter(|&b| same(a, b))
                .min()
                .unwrap_or(a) as u16;
        }
        start = end;
    }
    class
}

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm3(a: &[f64; 3]) -> f64 {
    dot3(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two faces of the default layout (half-side `a`, offsets `+-a/2`): face `+x` pushing
    /// `-x` and face `+y` pushing `-y`, 20 N each, trigger 15 N, no hysteresis.
    fn two_faces() -> Allocation {
        let (a, b) = (
            0.4 / std::f64::consts::SQRT_2,
            0.2 / std::f64::consts::SQRT_2,
        );
        let mounts = [
            ([a, b], [-1.0, 0.0]),
            ([a, -b], [-1.0, 0.0]),
            ([b, a], [0.0, -1.0]),
            ([-b, a], [0.0, -1.0]),
        ];
        let thrusters: Vec<AllocatedThruster> = mounts
            .iter()
            .map(|&(p, d): &([f64; 2], [f64; 2])| {
                let f = [20.0 * d[0], 20.0 * d[1]];
                AllocatedThruster {
                    wrench: [f[0], f[1], p[0] * f[1] - p[1] * f[0]],
                    force: 20.0,
                    trigger: 15.0,
                    hysteresis: 0.0,
                }
            })
            .collect();
        Allocation::new(&thrusters, AllocationConfig::default()).unwrap()
    }

    /// One thruster of each face gives `(-20, -20, 0)` two ways (masks `0b0101` and `0b1010`):
    /// twins. Deep in their cell the chosen one keeps a positive margin (its twin, whose gap
    /// is 0 whatever the command, is not a competitor), which falls through zero where doing
    /// nothing becomes cheaper, as for a subset without a twin.
    #[test]
    fn a_twin_subset_is_not_its_twins_competitor() {
        let alloc = two_faces();
        assert!(alloc.twins(0b0101, 0b1010));
        assert!(!alloc.twins(0b0101, 0b0001));
        let deep = [-20.0, -20.0, 0.0];
        let chosen = alloc.choose(0, deep);
        assert_eq!(chosen, 0b0101);
        // Brute force over the subsets with another summed wrench: the least gap.
        let c = deep;
        let base = alloc.cost(chosen, c);
        let want = (0..16u16)
            .filter(|&m| alloc.wrench(m) != alloc.wrench(chosen))
            .map(|m| alloc.cost(m, c) - base)
            .fold(f64::INFINITY, f64::min);
        let got = alloc.margin(chosen, c);
        assert!(got > 10.0 && (got - want).abs() < 1e-9, "{got} {want}");
        assert!(alloc.cost(0b1010, c) - base == 0.0);
        // Towards zero command the margin falls through zero: {} takes over.
        assert!(alloc.margin(chosen, [-1.0, -1.0, 0.0]) < 0.0);
        let c = alloc.competitor(chosen, [-1.0, -1.0, 0.0]).unwrap();
        assert_eq!(c.mask, 0);
    }
}
