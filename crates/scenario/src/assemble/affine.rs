//! The closed loop as an [`AffineModel`]: the description of [`super::describe`] evaluated on
//! coefficient rows.
//!
//! Augmented state (`N` components):
//!
//! ```text
//! z = [plant state in the reference's frame (6 or 2: m, m/s);
//!      PWPF filter states [f1, f2] (2, N; modulator = "pwpf" only);
//!      the reference's exosystem state w (2, or 5 for waypoints: see
//!      oosim_controllers::Exosystem);
//!      held commands [u10, u02, c1, c2] (4, N; sampled control only);
//!      1]
//! ```
//!
//! Within a mode `z' = M z`: the plant rows are eq. 5 (or 2) under the mode's forces, the
//! exosystem rows the reference piece's generator, the filter rows
//! `tau f_k' = km (c_k - u_k) - f_k`, the held commands have zero derivative
//! (so `M` is the same for every sample interval of a mode), and the constant stays 1. Every
//! guard is one affine factor, or two for the reach guards `d (xm - d)` and the saturation
//! margins `(limit - f)(limit + f) / (2 limit)`. The quadratures' integrands (`|u|`, the
//! valves' on-time, `|u| |v|` on the mode's `|v|` branch, `e0^2`, `P_k = u (v_k - v0)` and
//! its positive branch) are sums of products of two affine forms within a mode, except with
//! proportional thrusters (`|u|` of an affine command), which keep the adaptive quadrature.

use oosim_hybrid::{AffineModel, GuardRows, QuadratureTerm};
use oosim_plants::free_flyers::{V0, V1, V2, X0};

use super::contact::ContactState;
use super::describe::Inputs;
use super::lin::{slot, Lin, Row};
use super::model::VELOCITY_NOISE;
use super::{ClosedLoop, GuardId, Law, LoopMode, Plant};

/// Why a closed loop is not affine within its modes, if it is not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotAffine(pub &'static str);

impl ClosedLoop {
    /// Whether the loop is affine within each mode on its augmented state (so the exact
    /// engine can propagate it), decided from what was assembled: the plant, the law and the
    /// reference kind. Every plant, law and reference the builder assembles today is affine;
    /// the match has no catch-all, so a new (nonlinear) kind must say which it is.
    pub fn affine(&self) -> Result<(), NotAffine> {
        let plant = match self.plant {
            Plant::FreeFlyers(_) | Plant::Rigid(_) => Ok(()),
        };
        let law = match self.law {
            Law::Backstepping { .. } | Law::Pd(_) => Ok(()),
        };
        let reference = match self.reference {
            oosim_controllers::Reference::Trapezoid { .. }
            | oosim_controllers::Reference::Sine { .. }
            | oosim_controllers::Reference::Hold { .. }
            | oosim_controllers::Reference::Waypoints(_) => Ok(()),
        };
        plant.and(law).and(reference)
    }

    /// The slot of each augmented component, in order.
    fn layout(&self) -> ([usize; slot::COUNT], usize) {
        let mut map = [0; slot::COUNT];
        let mut n = 0;
        let mut push = |s: usize| {
            map[n] = s;
            n += 1;
        };
        for i in 0..self.plant_dim() {
            push(slot::PLANT + i);
        }
        for k in 0..self.filter_dim() {
            push(slot::FILTER + k);
        }
        for k in 0..self.reference.exo_dim() {
            push(slot::EXO + k);
        }
        if self.sample_period > 0.0 {
            for k in 0..4 {
                push(slot::HELD + k);
            }
        }
        push(slot::ONE);
        (map, n)
    }

    /// The quadratures' integrands of `mode` as terms `(component, a, b)` over the slots,
    /// the same as [`oosim_hybrid::HybridModel::flow`]'s `dx[q..]`; `None` with proportional
    /// thrusters.
    fn integrand_rows(&self, t: f64, mode: &LoopMode) -> Option<Vec<(usize, Row, Row)>> {
        if self.proportional_thrusters {
            return None;
        }
        let inputs = self.row_inputs(t, mode);
        let a = self.describe(mode, &inputs);
        let one = Row::constant(1.0);
        let [u1, u2, u10, u02] = a.forces;
        // The thrusters' forces are the mode's constants.
        let (a1, a2) = (u1.0[slot::ONE].abs(), u2.0[slot::ONE].abs());
        let on = mode
            .thrusters
            .each_ref()
            .map(|v| f64::from(u8::from(v.is_firing())));
        let signed = |r: Row, positive: bool| if positive { r } else { r.scale(-1.0) };
        let plant = |i: usize| Row::unit(slot::PLANT + i);
        let mut terms = vec![
            (0, Row::constant(a1), one),
            (1, Row::constant(a2), one),
            (2, Row::constant(on[0]), one),
            (3, Row::constant(on[1]), one),
        ];
        match self.plant {
            Plant::FreeFlyers(_) => {
                let v1 = signed(plant(V1).add(inputs.vd), mode.velocity_positive[0]);
                let v2 = signed(plant(V2).add(inputs.vd), mode.velocity_positive[1]);
                terms.push((4, v1.scale(a1), one));
                terms.push((4, v2.scale(a2), one));
                terms.push((5, plant(X0), plant(X0)));
                let p1 = (u10, plant(V1).sub(plant(V0)));
                let p2 = (u02, plant(V2).sub(plant(V0)));
                for (k, p) in [p1, p2].into_iter().enumerate() {
                    if mode.power_positive(k) {
                        terms.push((6, p.0, p.1));
                    }
                    terms.push((7, p.0, p.1));
                }
            }
            Plant::Rigid(_) => {
                let v = signed(plant(1).add(inputs.vd), mode.velocity_positive[0]);
                terms.push((4, v.scale(a1 + a2), one));
                terms.push((5, plant(0), plant(0)));
            }
        }
        Some(terms)
    }

    /// The description's inputs as rows, on the mode's reference piece at `t`.
    fn row_inputs(&self, t: f64, mode: &LoopMode) -> Inputs<Row> {
        let exo = self.reference.exosystem(self.piece_time(t, mode));
        Inputs {
            plant: std::array::from_fn(|i| Row::unit(slot::PLANT + i)),
            filters: self
                .pwpf
                .map(|_| [Row::unit(slot::FILTER), Row::unit(slot::FILTER + 1)]),
            ad: Row::exo(exo.outputs[2]),
            vd: Row::exo(exo.outputs[1]),
            held: (self.sample_period > 0.0)
                .then(|| std::array::from_fn(|k| Row::unit(slot::HELD + k))),
        }
    }
}

impl AffineModel for ClosedLoop {
    fn augmented_dim(&self) -> usize {
        self.layout().1
    }

    fn lift(&self, t: f64, x: &[f64], mode: &LoopMode, z: &mut [f64]) {
        // In the order of `layout`: the plant state and the PWPF filter states (the first
        // components of `x` too), the exosystem state, the held commands, the constant.
        let n = self.plant_dim() + self.filter_dim();
        z[..n].copy_from_slice(&x[..n]);
        let e = self.reference.exo_dim();
        let exo = self.reference.exosystem(self.piece_time(t, mode));
        z[n..n + e].copy_from_slice(&exo.state[..e]);
        let mut k = n + e;
        if self.sample_period > 0.0 {
            z[k..k + 4].copy_from_slice(&mode.held.map_or([0.0; 4], |h| {
                [
                    h.manipulators[0],
                    h.manipulators[1],
                    h.commands[0],
                    h.commands[1],
                ]
            }));
            k += 4;
        }
        z[k] = 1.0;
    }

    fn flow_matrix(&self, t: f64, mode: &LoopMode, m: &mut [f64]) {
        let (map, n) = self.layout();
        let inputs = self.row_inputs(t, mode);
        let a = self.describe(mode, &inputs);
        let exo = self.reference.exosystem(self.piece_time(t, mode));
        let mut rows = [Row([0.0; slot::COUNT]); slot::COUNT];
        // Plant: position' = velocity (in the reference's frame), velocity' = a - ad.
        for k in 0..self.plant_dim() / 2 {
            rows[slot::PLANT + 2 * k] = Row::unit(slot::PLANT + 2 * k + 1);
            rows[slot::PLANT + 2 * k + 1] = a.accelerations[k];
        }
        for (k, row) in exo.matrix.iter().enumerate() {
            rows[slot::EXO + k] = Row::exo(*row);
        }
        let f = self.filter_dim();
        rows[slot::FILTER..slot::FILTER + f].copy_from_slice(&a.filter_rates[..f]);
        // Held commands and the constant: zero rows.
        for (r, &sr) in map[..n].iter().enumerate() {
            for (c, &sc) in map[..n].iter().enumerate() {
                m[r * n + c] = rows[sr].0[sc];
            }
        }
    }

    fn guard_rows(&self, i: usize, t: f64, mode: &LoopMode, out: &mut GuardRows) {
        let (map, n) = self.layout();
        let inputs = self.row_inputs(t, mode);
        let a = self.describe(mode, &inputs);
        let (f1, f2) = self.guard_factors(i, mode, &inputs, &a);
        out.factors = 1 + usize::from(f2.is_some());
        for (k, f) in [Some(f1), f2].into_iter().enumerate() {
            if let Some(f) = f {
                out.rows[k].resize(n, 0.0);
                for (c, &sc) in map[..n].iter().enumerate() {
                    out.rows[k][c] = f.0[sc];
                }
            }
        }
    }

    /// The end of a minimum on-time (its turn-on instant and the on-time), unless a sample
    /// or a reference corner is due with it.
    fn time_event_origin(&self, t: f64, mode: &LoopMode) -> Option<(f64, f64)> {
        // A minimum on-time's end, unless a sample or a reference corner is due with it.
        let other = mode.segment_end == t
            || (self.sample_period > 0.0 && self.sample_time(mode.samples) == t);
        let mut due = mode
            .thrusters
            .iter()
            .filter_map(|v| v.deferred_off().filter(|&(on, tau)| on + tau == t));
        match (due.next(), due.next()) {
            (Some(o), None) if !other => Some(o),
            _ => None,
        }
    }

    /// The matrix key and the integrands' branches: everything `M`, the guard rows and the
    /// integrand terms read from the mode (the held values themselves are states of `z`).
    fn phase_key(&self, _t: f64, mode: &LoopMode) -> Option<u128> {
        Some(self.matrix_bits(mode) | integrand_bits(mode))
    }

    /// What `M` and the guard rows read from the mode: the valves' firing states, their
    /// commanded states where valve guards exist (continuous control: the threshold), the
    /// saturation branches, the arms' contact states and push branches, whether commands are
    /// held, and the reference piece (by its end corner). Not the integrands' branches: they
    /// choose what the quadratures integrate, not how the state moves.
    fn matrix_key(&self, _t: f64, mode: &LoopMode) -> Option<u128> {
        Some(self.matrix_bits(mode))
    }

    /// Both keys from one reading of the matrix side.
    fn phase_keys(&self, _t: f64, mode: &LoopMode) -> Option<(u128, Option<u128>)> {
        let matrix = self.matrix_bits(mode);
        Some((matrix | integrand_bits(mode), Some(matrix)))
    }

    fn quadrature_terms(&self, t: f64, mode: &LoopMode, out: &mut Vec<QuadratureTerm>) -> bool {
        let Some(terms) = self.integrand_rows(t, mode) else {
            return false;
        };
        let (map, n) = self.layout();
        // Into the storage of the terms of the last call (no allocation once it is as long).
        let lift = |r: &Row, into: &mut Vec<f64>| {
            into.clear();
            into.extend(map[..n].iter().map(|&sc| r.0[sc]));
        };
        out.truncate(terms.len());
        for (k, (component, a, b)) in terms.iter().enumerate() {
            if k == out.len() {
                out.push(QuadratureTerm {
                    component: *component,
                    factors: [Vec::with_capacity(n), Vec::with_capacity(n)],
                });
            }
            let term = &mut out[k];
            term.component = *component;
            let [fa, fb] = &mut term.factors;
            lift(a, fa);
            lift(b, fb);
        }
        true
    }

    fn guard_band(&self, i: usize) -> f64 {
        match self.guards[i] {
            GuardId::VelocityKink(_) | GuardId::BodyErrorExtremum => VELOCITY_NOISE,
            _ => 0.0,
        }
    }
}

impl ClosedLoop {
    /// The key of [`AffineModel::matrix_key`] (bits 0..4 the valves, 16.. the saturation
    /// branches, 20.. the contacts, 64.. the reference piece's end corner).
    #[inline]
    fn matrix_bits(&self, mode: &LoopMode) -> u128 {
        // A valve's commanded state sets only its guard's threshold: sampled control has no
        // valve guards, so there it is left out.
        let guarded = self.sample_period == 0.0;
        let flags = [
            mode.thrusters[0].is_firing(),
            mode.thrusters[1].is_firing(),
            guarded && mode.thrusters[0].is_commanded_on(),
            guarded && mode.thrusters[1].is_commanded_on(),
            mode.held.is_some(),
        ];
        let mut bits = flags
            .iter()
            .enumerate()
            .fold(0u64, |b, (i, &f)| b | (u64::from(f) << i));
        for (k, &s) in mode.saturation.iter().enumerate() {
            bits |= u64::from((s + 1) as u8 & 3) << (16 + 2 * k);
        }
        // Contacts change the arms' forces and the locked robots' accelerations, so `M`.
        for (k, (&c, &pressing)) in mode.contact.iter().zip(&mode.pressing).enumerate() {
            let state: u64 = match c {
                ContactState::Stroke => 0,
                ContactState::LockedZero => 1,
                ContactState::LockedReach => 2,
                ContactState::Open => 3,
            };
            bits |= (state | u64::from(pressing) << 2) << (20 + 3 * k);
        }
        (u128::from(mode.segment_end.to_bits()) << 64) | u128::from(bits)
    }
}

/// The integrands' branches as bits 8..12 of [`AffineModel::phase_key`]: the `|v|` branch
/// under each thruster and whether each manipulator's power is counted in `max(P, 0)`. The
/// terms read the force and relative-velocity signs only through the latter (both factors of
/// `P_k` of one sign), so phases that differ only in both signs have the same terms.
#[inline]
fn integrand_bits(mode: &LoopMode) -> u128 {
    let flags = [
        mode.velocity_positive[0],
        mode.velocity_positive[1],
        mode.power_positive(0),
        mode.power_positive(1),
    ];
    flags
        .iter()
        .enumerate()
        .fold(0u128, |b, (i, &f)| b | (u128::from(f) << (8 + i)))
}
