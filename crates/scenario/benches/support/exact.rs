//! An exact reference for the continuous-time backstepping closed loop, independent of the
//! assembly in `oosim_scenario::assemble` and of the integrator.
//!
//! Between two switchings (of a thruster, or of the reference's acceleration at a trapezoid
//! corner) the closed loop is linear in the state augmented with the reference's generator,
//! `z = [x0, v0, x1, v1, x2, v2, r1, r2, 1]`:
//!
//! - trapezoid piece with acceleration `a`: `r = [xd, vd, 1]`, `r1' = r2`, `r2' = a`;
//! - sine `xd = offset + A sin(w t + phase)`: `r = [sin, cos, 1]`, `r1' = w r2`, `r2' = -w r1`;
//! - hold: `r = [0, 0, 1]`.
//!
//! So each piece is `z' = M z`, with `M` built here from the paper's equations (plant eq. 5
//! corrected, controller eq. 7 and 8 in either thrust law, `u1 = fm`, `u2 = -fm` while on) and
//! propagated exactly with `nalgebra`'s `Matrix::exp`. Switching times are found by bisection
//! on the exact solution of the switching functions `c1 - ft` and `-c2 - ft` (eq. 9); the
//! integrals by Gauss–Legendre quadrature of the exact solution, split at every kink of the
//! integrands (`|v|` under a firing thruster, the signs of `u10`, `u02`, `v1 - v0`, `v2 - v0`).
#![allow(dead_code, clippy::needless_range_loop)]

use nalgebra::{SMatrix, SVector};
use oosim_scenario::config::{ControllerConfig, PlantConfig, ReferenceConfig, ThrustLaw};
use oosim_scenario::Scenario;

/// Augmented state dimension.
pub const N: usize = 9;
/// The augmented system matrix.
pub type Mat = SMatrix<f64, N, N>;
/// An augmented state.
pub type Vector = SVector<f64, N>;
/// A linear functional of the augmented state.
pub type Row = SMatrix<f64, 1, N>;

const X0: usize = 0;
const V0: usize = 1;
const X1: usize = 2;
const V1: usize = 3;
const X2: usize = 4;
const V2: usize = 5;
const R1: usize = 6;
const R2: usize = 7;
const ONE: usize = 8;

/// Scan step (s) for bracketing roots of the switching and kink functions.
const SCAN: f64 = 2e-3;
/// Bisection stops at this bracket width (s).
const ROOT_TOL: f64 = 1e-14;
/// Longest Gauss–Legendre panel (s).
const PANEL: f64 = 0.05;
/// Gauss–Legendre nodes per panel.
const GL_NODES: usize = 8;
/// Kink functionals below this magnitude on both sides of a scan interval are rounding noise.
const NOISE: f64 = 1e-11;

fn unit(i: usize) -> Row {
    let mut r = Row::zeros();
    r[i] = 1.0;
    r
}

/// The scenario's parameters, as the paper's equations need them.
#[derive(Debug, Clone, Copy)]
pub struct Params {
    /// `[m0, m1, m2]` (kg).
    pub masses: [f64; 3],
    /// Reach `xm` (m).
    pub reach: f64,
    /// `[K0, K1, K2]` (1/s).
    pub gains: [f64; 3],
    /// `true` for the consistent thrust law, `false` for eq. 8 as printed.
    pub consistent: bool,
    /// Thruster force `fm` (N).
    pub force: f64,
    /// Trigger `ft` (N).
    pub trigger: f64,
}

/// One smooth piece of the reference: from `start` on, until the next corner.
#[derive(Debug, Clone, Copy)]
struct Piece {
    start: f64,
    /// Trapezoid: acceleration of this piece (m/s^2); unused otherwise.
    accel: f64,
}

#[derive(Debug, Clone, Copy)]
enum Generator {
    Trapezoid,
    Sine {
        amplitude: f64,
        omega: f64,
        offset: f64,
    },
    Hold {
        position: f64,
    },
}

/// The exact solution's figures, as the run summary defines them (docs/outputs.md).
#[derive(Debug, Clone, Default)]
pub struct Exact {
    /// Thruster switchings `(t, thruster index 0/1, on)`, in time order (the initial state's
    /// firing thrusters at `t = 0` included as turn-ons).
    pub events: Vec<(f64, usize, bool)>,
    /// `integral |u_k| dt` (N s).
    pub impulse: [f64; 2],
    /// On-time of each thruster (s).
    pub on_time: [f64; 2],
    /// `integral |u1 v1| + |u2 v2| dt` (J).
    pub thruster_work: f64,
    /// `integral max(P1, 0) + max(P2, 0) dt` (J).
    pub manipulator_energy: f64,
    /// `integral P1 + P2 dt` (J).
    pub manipulator_energy_recuperated: f64,
    /// `integral e0^2 dt` (m^2 s).
    pub e0_squared: f64,
    /// `max |e0|` (m) over the nodes and the zeros of `e0'`.
    pub max_abs_e0: f64,
    /// Smallest `[d1, d2]` (m).
    pub d_min: [f64; 2],
    /// Largest `[d1, d2]` (m).
    pub d_max: [f64; 2],
    /// The plant state at the end.
    pub final_state: [f64; 6],
}

/// The linear closed loop of one piece and thruster state.
struct Linear<'p> {
    p: &'p Params,
    /// `xd`, `vd`, `ad` as functionals.
    xd: Row,
    vd: Row,
    ad: Row,
    generator: Mat,
}

impl<'p> Linear<'p> {
    fn new(p: &'p Params, g: Generator, piece: Piece) -> Self {
        let mut generator = Mat::zeros();
        let (xd, vd, ad) = match g {
            Generator::Trapezoid => {
                generator[(R1, R2)] = 1.0;
                generator[(R2, ONE)] = piece.accel;
                (unit(R1), unit(R2), unit(ONE) * piece.accel)
            }
            Generator::Sine {
                amplitude,
                omega,
                offset,
            } => {
                generator[(R1, R2)] = omega;
                generator[(R2, R1)] = -omega;
                (
                    unit(ONE) * offset + unit(R1) * amplitude,
                    unit(R2) * (amplitude * omega),
                    unit(R1) * (-amplitude * omega * omega),
                )
            }
            Generator::Hold { position } => (unit(ONE) * position, Row::zeros(), Row::zeros()),
        };
        Self {
            p,
            xd,
            vd,
            ad,
            generator,
        }
    }

    /// `(e, e')` as functionals (eq. 6, third line corrected).
    fn errors(&self) -> ([Row; 3], [Row; 3]) {
        let half = 0.5 * self.p.reach;
        let e = [
            unit(X0) - self.xd,
            unit(X0) - unit(X1) - unit(ONE) * half,
            unit(X2) - unit(X0) - unit(ONE) * half,
        ];
        let de = [unit(V0) - self.vd, unit(V0) - unit(V1), unit(V2) - unit(V0)];
        (e, de)
    }

    /// `[u10, u02, c1, c2]` (eq. 7 and 8).
    fn control(&self) -> [Row; 4] {
        let [m0, m1, m2] = self.p.masses;
        let k = self.p.gains;
        let (e, de) = self.errors();
        let s: Vec<Row> = (0..3).map(|i| de[i] + e[i] * k[i]).collect();
        let h = 0.5 * m0;
        let u10 = s[0] * (h * k[0]) + s[1] * (m1 * k[1]) + s[2] * (m2 * k[2]) - self.ad * h;
        let u02 = s[0] * (h * k[0]) - s[1] * (m1 * k[1]) - s[2] * (m2 * k[2]) - self.ad * h;
        let (ff1, ff2) = if self.p.consistent {
            (h + m1, h + m2)
        } else {
            (h, h)
        };
        let c1 = self.ad * ff1 - s[2] * (m2 * k[2]) - s[0] * ((h + m1) * k[0]);
        let c2 = self.ad * ff2 + s[1] * (m1 * k[1]) - s[0] * ((h + m2) * k[0]);
        [u10, u02, c1, c2]
    }

    /// The switching functions `[c1 - ft, -c2 - ft]` (eq. 9): thruster k is on iff `>= 0`.
    fn switching(&self) -> [Row; 2] {
        let [_, _, c1, c2] = self.control();
        let ft = unit(ONE) * self.p.trigger;
        [c1 - ft, -c2 - ft]
    }

    /// The system matrix with thrusters `on`.
    fn matrix(&self, on: [bool; 2]) -> Mat {
        let [m0, m1, m2] = self.p.masses;
        let [u10, u02, _, _] = self.control();
        let u1 = unit(ONE) * if on[0] { self.p.force } else { 0.0 };
        let u2 = unit(ONE) * if on[1] { -self.p.force } else { 0.0 };
        let mut a = self.generator;
        a[(X0, V0)] = 1.0;
        a[(X1, V1)] = 1.0;
        a[(X2, V2)] = 1.0;
        a.set_row(V0, &((-u10 - u02) / m0));
        a.set_row(V1, &((u1 + u10) / m1));
        a.set_row(V2, &((u2 + u02) / m2));
        a
    }
}

/// The scenario's parameters; panics unless it is a continuous-time backstepping scenario
/// with an ideal valve, exact masses and ideal manipulators (what the linear model covers).
pub fn params(s: &Scenario) -> Params {
    let PlantConfig::FreeFlyers(plant) = &s.plant else {
        panic!("the exact reference covers free flyers only")
    };
    let ControllerConfig::Backstepping(c) = &s.controller else {
        panic!("the exact reference covers backstepping only")
    };
    assert!(c.sample_period == 0.0, "continuous-time control only");
    assert!(c.mass_errors == [0.0; 3] && c.manipulator_efficiency == [1.0; 2]);
    assert!(c.manipulator_force_limit.is_none());
    let t = &s.thrusters;
    assert!(t.hysteresis == 0.0 && t.min_on_time == 0.0 && t.lag == [0.0; 2]);
    Params {
        masses: [
            plant.body_mass,
            plant.robot_masses[0],
            plant.robot_masses[1],
        ],
        reach: plant.reach,
        gains: c.gains,
        consistent: matches!(c.thrust_law, ThrustLaw::Consistent),
        force: t.force.uniform().expect("one force for both thrusters"),
        trigger: t.trigger.uniform().expect("one trigger for both thrusters"),
    }
}

fn pieces(s: &Scenario) -> (Generator, Vec<Piece>, [f64; 3]) {
    match &s.reference {
        ReferenceConfig::Trapezoid(r) => {
            let t1 = r.start;
            let t2 = t1 + r.ramp_time;
            let t3 = t2 + r.cruise_time;
            let t4 = t3 + r.ramp_time;
            let mut v = vec![Piece {
                start: f64::NEG_INFINITY,
                accel: 0.0,
            }];
            for (start, accel) in [(t1, r.accel), (t2, 0.0), (t3, -r.accel), (t4, 0.0)] {
                if v.last().is_some_and(|p: &Piece| p.start == start) {
                    v.pop();
                }
                v.push(Piece { start, accel });
            }
            (Generator::Trapezoid, v, [0.0, 0.0, 1.0])
        }
        ReferenceConfig::Sine(r) => (
            Generator::Sine {
                amplitude: r.amplitude,
                omega: r.omega,
                offset: r.offset,
            },
            vec![Piece {
                start: f64::NEG_INFINITY,
                accel: 0.0,
            }],
            [r.phase.sin(), r.phase.cos(), 1.0],
        ),
        ReferenceConfig::Hold(r) => (
            Generator::Hold {
                position: r.position,
            },
            vec![Piece {
                start: f64::NEG_INFINITY,
                accel: 0.0,
            }],
            [0.0, 0.0, 1.0],
        ),
        ReferenceConfig::Waypoints(_) => {
            unimplemented!("this independent engine covers the trapezoid, sine and hold references")
        }
    }
}

/// Gauss–Legendre nodes and weights on [0, 1].
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 1..=n {
        let mut x = (std::f64::consts::PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push((0.5 * (1.0 - x), 0.5 * w));
    }
    out
}

/// Bisection for a sign change of `f` on `[a, b]` (`f(a)` and `f(b)` of opposite "sides" as
/// told by `side`); returns the right end of the final bracket, or `None` if the exact ends
/// show no change (a scan that saw one on the propagated solution at rounding level).
fn bisect(mut a: f64, mut b: f64, side: impl Fn(f64) -> bool) -> Option<f64> {
    let left = side(a);
    if left == side(b) {
        return None;
    }
    while b - a > ROOT_TOL * b.abs().max(1.0) {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if side(m) == left {
            a = m;
        } else {
            b = m;
        }
    }
    Some(b)
}

/// Zeros of the functionals `rows` of `z(t) = exp(M (t - t0)) z0` in `(t0, t1)`, sorted.
fn zeros(m: &Mat, t0: f64, z0: &Vector, t1: f64, rows: &[Row]) -> Vec<f64> {
    let mut out = Vec::new();
    if t1 <= t0 || rows.is_empty() {
        return out;
    }
    let n = ((t1 - t0) / SCAN).ceil().max(1.0) as usize;
    let h = (t1 - t0) / n as f64;
    let step = (m * h).exp();
    let at = |t: f64| (m * (t - t0)).exp() * z0;
    let mut z = *z0;
    let mut prev: Vec<f64> = rows.iter().map(|r| (r * z)[0]).collect();
    let mut ta = t0;
    for k in 1..=n {
        let tb = if k == n { t1 } else { t0 + k as f64 * h };
        z = if k == n { at(t1) } else { step * z };
        for (j, r) in rows.iter().enumerate() {
            let g = (r * z)[0];
            // A sign change where both values are at rounding level (an identically zero
            // functional, such as e0' on a run that starts on its reference) is no kink.
            let genuine = prev[j].abs().max(g.abs()) > NOISE;
            if (prev[j] < 0.0) != (g < 0.0) && genuine {
                out.extend(bisect(ta, tb, |t| (r * at(t))[0] < 0.0));
            }
            prev[j] = g;
        }
        ta = tb;
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

/// Integrates the figures of one smooth segment `[ta, tb]` of `z' = M z` from `za`.
#[allow(clippy::too_many_arguments)]
fn integrate_segment(
    lin: &Linear<'_>,
    m: &Mat,
    on: [bool; 2],
    ta: f64,
    za: &Vector,
    tb: f64,
    gl: &[(f64, f64)],
    out: &mut Exact,
) {
    let [u10, u02, _, _] = lin.control();
    let (e, _) = lin.errors();
    let rel1 = unit(V1) - unit(V0);
    let rel2 = unit(V2) - unit(V0);
    let mut kinks = vec![u10, u02, rel1, rel2];
    if on[0] {
        kinks.push(unit(V1));
    }
    if on[1] {
        kinks.push(unit(V2));
    }
    let mut cuts = vec![ta];
    cuts.extend(zeros(m, ta, za, tb, &kinks));
    cuts.push(tb);
    let fm = lin.p.force;
    let at = |t: f64| (m * (t - ta)).exp() * za;
    // Extrema of d1, d2: the zeros of d1', d2' are among the cuts (|e0| is sampled at the
    // quadrature nodes as well).
    for &t in &cuts {
        let z = at(t);
        out.max_abs_e0 = out.max_abs_e0.max((e[0] * z)[0].abs());
        let d = [z[X0] - z[X1], z[X2] - z[X0]];
        for k in 0..2 {
            out.d_min[k] = out.d_min[k].min(d[k]);
            out.d_max[k] = out.d_max[k].max(d[k]);
        }
    }
    for k in 0..2 {
        if on[k] {
            out.on_time[k] += tb - ta;
            out.impulse[k] += fm * (tb - ta);
        }
    }
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let panels = ((b - a) / PANEL).ceil().max(1.0) as usize;
        let h = (b - a) / panels as f64;
        let step = (m * h).exp();
        let nodes: Vec<(Mat, f64)> = gl
            .iter()
            .map(|&(c, w)| ((m * (c * h)).exp(), w * h))
            .collect();
        let mut z = at(a);
        for _ in 0..panels {
            for (phi, w) in &nodes {
                let y = phi * z;
                let e0 = (e[0] * y)[0];
                let p1 = (u10 * y)[0] * (y[V1] - y[V0]);
                let p2 = (u02 * y)[0] * (y[V2] - y[V0]);
                let mut work = 0.0;
                if on[0] {
                    work += fm * y[V1].abs();
                }
                if on[1] {
                    work += fm * y[V2].abs();
                }
                out.thruster_work += w * work;
                out.e0_squared += w * e0 * e0;
                out.manipulator_energy += w * (p1.max(0.0) + p2.max(0.0));
                out.manipulator_energy_recuperated += w * (p1 + p2);
                out.max_abs_e0 = out.max_abs_e0.max(e0.abs());
            }
            z = step * z;
        }
    }
}

/// Solves the scenario's closed loop exactly over `[0, duration]`.
pub fn solve(s: &Scenario) -> Exact {
    let p = params(s);
    let (generator, pieces, r0) = pieces(s);
    let init = s.initial_state();
    let mut z = Vector::from_column_slice(&[
        init.x0, init.v0, init.x1, init.v1, init.x2, init.v2, r0[0], r0[1], r0[2],
    ]);
    let gl = gauss_legendre(GL_NODES);
    let mut out = Exact {
        d_min: [f64::INFINITY; 2],
        d_max: [f64::NEG_INFINITY; 2],
        ..Exact::default()
    };
    let end = s.duration;
    let mut t = 0.0;
    // The piece containing t = 0 (a corner at 0 belongs to the piece starting there).
    let mut ip = pieces
        .iter()
        .rposition(|q| q.start <= t)
        .expect("a first piece");
    let mut lin = Linear::new(&p, generator, pieces[ip]);
    let decide = |lin: &Linear<'_>, z: &Vector| lin.switching().map(|g| (g * z)[0] >= 0.0);
    let mut on = decide(&lin, &z);
    for (k, &o) in on.iter().enumerate() {
        if o {
            out.events.push((0.0, k, true));
        }
    }
    while t < end {
        let corner = pieces.get(ip + 1).map_or(f64::INFINITY, |q| q.start);
        let t_stop = corner.min(end);
        let m = lin.matrix(on);
        let g = lin.switching();
        let at = |tt: f64| (m * (tt - t)).exp() * z;
        // Scan for the first switching in (t, t_stop].
        let n = ((t_stop - t) / SCAN).ceil().max(1.0) as usize;
        let h = (t_stop - t) / n as f64;
        let step = (m * h).exp();
        let mut zs = z;
        let mut ta = t;
        let mut hit: Option<(f64, usize)> = None;
        for kstep in 1..=n {
            let tb = if kstep == n {
                t_stop
            } else {
                t + kstep as f64 * h
            };
            zs = if kstep == n { at(t_stop) } else { step * zs };
            for k in 0..2 {
                let value = (g[k] * zs)[0];
                let fires = if on[k] { value < 0.0 } else { value >= 0.0 };
                if fires {
                    let found = bisect(ta, tb, |tt| {
                        let v = (g[k] * at(tt))[0];
                        if on[k] {
                            v < 0.0
                        } else {
                            v >= 0.0
                        }
                    });
                    // The switching functions are far from rounding level: a scan that saw a
                    // crossing on the propagated solution sees it on the exact one.
                    let root = found.expect("a switching bracket");
                    if hit.is_none_or(|(r, _)| root < r) {
                        hit = Some((root, k));
                    }
                }
            }
            if hit.is_some() {
                break;
            }
            ta = tb;
        }
        let t_next = hit.map_or(t_stop, |(r, _)| r);
        integrate_segment(&lin, &m, on, t, &z, t_next, &gl, &mut out);
        z = at(t_next);
        t = t_next;
        if let Some((_, k)) = hit {
            on[k] = !on[k];
            out.events.push((t, k, on[k]));
        } else if t == corner && t < end {
            ip += 1;
            lin = Linear::new(&p, generator, pieces[ip]);
            let now = decide(&lin, &z);
            for k in 0..2 {
                if now[k] != on[k] {
                    out.events.push((t, k, now[k]));
                }
            }
            on = now;
        }
    }
    out.final_state = [z[X0], z[V0], z[X1], z[V1], z[X2], z[V2]];
    out
}
