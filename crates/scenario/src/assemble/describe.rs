//! The closed loop's one description of its physics, affine within a mode.
//!
//! Within a mode (valves, saturation branches, reference piece fixed) every quantity the flow
//! of the plant and the guards read is affine in the plant state (in the reference's frame),
//! the reference's derivatives, the held commands and a constant 1. This module writes each
//! of them once, generically over [`Lin`]: evaluated on numbers it is the flow and the guards
//! the DP5 integrator calls; evaluated on [`super::lin::Row`]s it is the matrix `M` and the
//! guard rows the exact engine propagates ([`super::affine`]).
//!
//! The controller's coefficients come from the controllers crate itself: eq. 7 and 8
//! ([`Backstepping::output`]) and eq. 3 and 4 ([`oosim_controllers::OnOffPd::switching`]) are linear in the
//! errors and `ad`, so [`ControlRows::new`] reads their coefficients off unit inputs once at
//! assembly; likewise the plant's accelerations (eq. 5, 2), linear in the forces.

use oosim_controllers::Backstepping;
use oosim_plants::free_flyers::{V0, V1, V2, X0, X1, X2};
use oosim_plants::{ErrorState, Forces};

use super::lin::Lin;
use super::{ClosedLoop, GuardId, Law, LoopMode, Plant};

/// Length of a controller row: the plant slots (6), `ad`, the constant 1.
const INPUTS: usize = 8;

/// The controller's commands `[u10, u02, c1, c2]` (N) as rows over
/// `y = [plant state in the reference's frame (m, m/s; 6 slots, the rigid body uses 2),
/// ad (m/s^2), 1]`, and the plant's accelerations per unit force. Built once at assembly.
#[derive(Debug, Clone)]
pub(super) struct ControlRows {
    commands: [[f64; INPUTS]; 4],
    /// `d a_i / d f` (1/kg) for `a = [a0, a1, a2]` (rigid body: `[a, 0, 0]`) and
    /// `f = [u1, u2, u10, u02]`.
    accelerations: [[f64; 4]; 3],
}

impl ControlRows {
    pub(super) fn new(plant: &Plant, law: &Law) -> Self {
        let mut commands = [[0.0; INPUTS]; 4];
        let mut accelerations = [[0.0; 4]; 3];
        match (plant, law) {
            (
                Plant::FreeFlyers(p),
                Law::Backstepping {
                    controller,
                    estimates,
                    ..
                },
            ) => {
                // The errors of eq. 6 (third line corrected) over y: e0 = x0 - xd,
                // e1 = x0 - x1 - xm/2, e2 = x2 - x0 - xm/2 and their rates, then ad.
                let half = 0.5 * p.reach;
                let mut errors = [[0.0; INPUTS]; 7];
                let one = INPUTS - 1;
                errors[0][X0] = 1.0;
                (errors[1][X0], errors[1][X1], errors[1][one]) = (1.0, -1.0, -half);
                (errors[2][X2], errors[2][X0], errors[2][one]) = (1.0, -1.0, -half);
                errors[3][V0] = 1.0;
                (errors[4][V0], errors[4][V1]) = (1.0, -1.0);
                (errors[5][V2], errors[5][V0]) = (1.0, -1.0);
                errors[6][6] = 1.0;
                for (k, row) in errors.iter().enumerate() {
                    let g = unit_output(controller, estimates, k);
                    for (j, gj) in g.into_iter().enumerate() {
                        for (c, r) in commands[j].iter_mut().zip(row) {
                            *c += gj * r;
                        }
                    }
                }
                let unit = |f: usize| {
                    let mut u = [0.0; 4];
                    u[f] = 1.0;
                    p.accelerations(&Forces {
                        u1: u[0],
                        u2: u[1],
                        u10: u[2],
                        u02: u[3],
                    })
                };
                for f in 0..4 {
                    for (row, a) in accelerations.iter_mut().zip(unit(f)) {
                        row[f] = a;
                    }
                }
            }
            (Plant::Rigid(r), Law::Pd(pd)) => {
                // s = kp e + kd e' with e = xd - x = -x_rel, e' = -v_rel (eq. 3, 4).
                let (kp, kd) = (pd.switching(1.0, 0.0), pd.switching(0.0, 1.0));
                let s = [-kp, -kd, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
                (commands[2], commands[3]) = (s, s);
                accelerations[0][0] = r.acceleration(1.0, 0.0);
                accelerations[0][1] = r.acceleration(0.0, 1.0);
            }
            _ => unreachable!(
                "the builder pairs backstepping with free flyers and PD with the rigid body"
            ),
        }
        Self {
            commands,
            accelerations,
        }
    }
}

impl ControlRows {
    /// Verification only: the thrust commands `c1`, `c2` become the constants `c` (N), so a
    /// modulator or valve sees a constant input whatever the plant does.
    pub(super) fn fix_thrust_commands(&mut self, c: [f64; 2]) {
        for (row, c) in self.commands[2..].iter_mut().zip(c) {
            *row = [0.0; INPUTS];
            row[INPUTS - 1] = c;
        }
    }

    /// Adds the internal squeeze `preload` (N) to both arm commands in compression,
    /// `u10 -= P`, `u02 += P` (net zero on the body), and, for the consistent thrust law, its
    /// feed-forward `c1 += P`, `c2 -= P`: the robots carry the squeeze's reaction
    /// (docs/contacts.md, "Preload").
    pub(super) fn add_preload(&mut self, preload: f64, law: &Law) {
        let one = INPUTS - 1;
        self.commands[0][one] -= preload;
        self.commands[1][one] += preload;
        if let Law::Backstepping { controller, .. } = law {
            if controller.law == oosim_controllers::ThrustLaw::Consistent {
                self.commands[2][one] += preload;
                self.commands[3][one] -= preload;
            }
        }
    }
}

/// The outputs `[u10, u02, c1, c2]` of eq. 7 and 8 for a unit value of error input `k`
/// (`e0, e1, e2, e0', e1', e2', ad`): the coefficients of that input.
fn unit_output(c: &Backstepping, masses: &[f64; 3], k: usize) -> [f64; 4] {
    let mut v = [0.0; 7];
    v[k] = 1.0;
    let errors = ErrorState {
        e: [v[0], v[1], v[2]],
        de: [v[3], v[4], v[5]],
    };
    let o = c.output(masses, &errors, v[6]);
    [o.u10, o.u02, o.c1, o.c2]
}

/// What the description reads: the plant state in the reference's frame (`[x0, v0, x1, v1,
/// x2, v2]` or `[x, v]` padded, m and m/s), `ad` (m/s^2) and `vd` (m/s) of the reference, and
/// the held commands `[u10, u02, c1, c2]` (N) of a sampled controller.
#[derive(Debug, Clone, Copy)]
pub(super) struct Inputs<T> {
    pub plant: [T; 6],
    /// The PWPF filter states `[f1, f2]` (N), with `modulator = "pwpf"`.
    pub filters: Option<[T; 2]>,
    pub ad: T,
    pub vd: T,
    pub held: Option<[T; 4]>,
}

/// The affine quantities of one mode: commands `[u10, u02, c1, c2]` (N), delivered forces
/// `[u1, u2, u10, u02]` (N), the constraint forces `[lambda_1, lambda_2]` of locked arms (N,
/// zero otherwise; [`super::contact`]) and the plant's accelerations in the reference's frame,
/// `a_i - ad` (m/s^2; rigid body: the first).
#[derive(Debug, Clone, Copy)]
pub(super) struct Affine<T> {
    pub commands: [T; 4],
    pub forces: [T; 4],
    pub constraints: [T; 2],
    pub accelerations: [T; 3],
    /// The PWPF filters' rates `f_k' = (km (c_k - u_k) - f_k) / tau` (N/s); zero without
    /// the modulator.
    pub filter_rates: [T; 2],
}

impl ClosedLoop {
    /// The controller's commands `[u10, u02, c1, c2]` (N, eq. 7 and 8, or eq. 3 and 4 with
    /// both thrust commands `s`) from the plant state, `ad` and the constant `one` (pass the
    /// rates and 0 for the commands' rates).
    #[inline]
    pub(super) fn law_commands<T: Lin>(&self, plant: &[T; 6], ad: T, one: T) -> [T; 4] {
        let n = self.plant_dim();
        self.rows.commands.map(|r| {
            let mut c = plant[0].scale(r[0]);
            for i in 1..n {
                c = c.add(plant[i].scale(r[i]));
            }
            c.add(ad.scale(r[6])).add(one.scale(r[7]))
        })
    }

    /// The affine quantities of `mode` at `inputs`.
    #[inline(always)]
    pub(super) fn describe<T: Lin>(&self, mode: &LoopMode, inputs: &Inputs<T>) -> Affine<T> {
        let commands = match inputs.held {
            Some(h) => h,
            None => self.law_commands(&inputs.plant, inputs.ad, T::constant(1.0)),
        };
        let zero = T::constant(0.0);
        let [mut u1, mut u2] = mode.thrust().map(T::constant);
        let (u10, u02) = match &self.law {
            Law::Backstepping { manipulators, .. } => {
                if self.proportional_thrusters {
                    (u1, u2) = (commands[2], commands[3]);
                }
                let delivered = |k: usize| {
                    let m = &manipulators[k];
                    match (mode.saturation[k], m.force_limit) {
                        (1, Some(limit)) => T::constant(limit),
                        (-1, Some(limit)) => T::constant(-limit),
                        // The linear branch, continued past the limit until the kink guard fires.
                        _ => commands[k].scale(m.efficiency),
                    }
                };
                let delivered = |k: usize| self.contact_force(k, mode, delivered(k));
                (delivered(0), delivered(1))
            }
            Law::Pd(_) => {
                if self.proportional_thrusters {
                    (u1, u2) = (commands[2], zero);
                }
                (zero, zero)
            }
        };
        let forces = [u1, u2, u10, u02];
        let mut constraints = [zero; 2];
        let mut total = forces;
        if self.contacts.is_some() {
            constraints = self.constraint_forces(mode, &forces);
            total[2] = u10.add(constraints[0]);
            total[3] = u02.add(constraints[1]);
        }
        let mut accelerations = self.rows.accelerations.map(|r| {
            let mut a = total[0].scale(r[0]);
            for f in 1..4 {
                a = a.add(total[f].scale(r[f]));
            }
            a.sub(inputs.ad)
        });
        let filter_rates = match (&self.pwpf, inputs.filters) {
            (Some(p), Some(f)) => std::array::from_fn(|k| {
                commands[2 + k]
                    .sub(forces[k])
                    .scale(p.km)
                    .sub(f[k])
                    .scale(1.0 / p.tau)
            }),
            _ => [zero, zero],
        };
        // A locked robot moves with the body: the same acceleration, exactly.
        for k in 0..2 {
            if mode.contact[k].is_locked() {
                accelerations[k + 1] = accelerations[0];
            }
        }
        Affine {
            commands,
            forces,
            constraints,
            accelerations,
            filter_rates,
        }
    }

    /// Guard `i`'s affine factors: `g = f1` or `g = f1 f2` (before the velocity kinks' noise
    /// band).
    #[inline]
    pub(super) fn guard_factors<T: Lin>(
        &self,
        i: usize,
        mode: &LoopMode,
        inputs: &Inputs<T>,
        a: &Affine<T>,
    ) -> (T, Option<T>) {
        let x = &inputs.plant;
        match self.guards[i] {
            // The valve's signed margin (eq. 9 with a Schmitt trigger), as `Thruster::guard`.
            GuardId::Thruster(k) => {
                let valve = &mode.thrusters[k];
                // With the PWPF modulator the valve switches on the filter state.
                let input = inputs.filters.map_or(a.commands[2 + k], |f| f[k]);
                let c = input.scale(valve.side().sign());
                (c.sub(T::constant(valve.threshold())), None)
            }
            GuardId::ForceSign(k) => (a.forces[2 + k], None),
            GuardId::RelativeVelocitySign(0) => (x[V1].sub(x[V0]), None),
            GuardId::RelativeVelocitySign(_) => (x[V2].sub(x[V0]), None),
            // The absolute velocity under the thruster (rigid body: slot 1 is v).
            GuardId::VelocityKink(k) => {
                let v = match self.plant {
                    Plant::FreeFlyers(_) => x[if k == 0 { V1 } else { V2 }],
                    Plant::Rigid(_) => x[1],
                };
                (v.add(inputs.vd), None)
            }
            // limit - |f| has the sign of (limit - f)(limit + f) / (2 limit), whose second
            // factor is 1 at the kink f = limit (and the first at f = -limit).
            GuardId::Saturation(k) => match &self.law {
                Law::Backstepping { manipulators, .. } => match manipulators[k].force_limit {
                    Some(limit) => {
                        let f = a.commands[k].scale(manipulators[k].efficiency);
                        let lim = T::constant(limit);
                        (lim.sub(f), Some(lim.add(f).scale(0.5 / limit)))
                    }
                    None => (T::constant(1.0), None),
                },
                Law::Pd(_) => (T::constant(1.0), None),
            },
            // e0' = v0 - vd, the relative velocity (slot 1 for both plants).
            GuardId::BodyErrorExtremum => (x[V0], None),
            GuardId::Stop(k) => self.stop_factors(k, mode, inputs, a),
            GuardId::Push(k) => (self.push_factor(k, a), None),
            GuardId::Reach(k) => {
                let dist = if k == 0 {
                    x[X0].sub(x[X1])
                } else {
                    x[X2].sub(x[X0])
                };
                let reach = T::constant(self.reach().unwrap_or(f64::INFINITY));
                (dist, Some(reach.sub(dist)))
            }
        }
    }

    /// The numeric inputs at `(t, z)` in `mode` (the integrated state `z`, the reference's
    /// derivatives `d` on the mode's piece).
    #[inline]
    pub(super) fn inputs(&self, z: &[f64], mode: &LoopMode, d: &[f64; 4]) -> Inputs<f64> {
        let mut plant = [0.0; 6];
        let n = self.plant_dim();
        plant[..n].copy_from_slice(&z[..n]);
        Inputs {
            plant,
            filters: self.pwpf.map(|_| [z[n], z[n + 1]]),
            ad: d[2],
            vd: d[1],
            held: mode.held.map(|h| {
                [
                    h.manipulators[0],
                    h.manipulators[1],
                    h.commands[0],
                    h.commands[1],
                ]
            }),
        }
    }

    /// The commands computed now from the state with the velocities replaced by `measured`
    /// (absolute, m/s) if given: what a controller sample holds.
    pub(super) fn sampled_commands(
        &self,
        z: &[f64],
        measured: Option<[f64; 3]>,
        d: &[f64; 4],
    ) -> [f64; 4] {
        let mut plant = [0.0; 6];
        let n = self.plant_dim();
        plant[..n].copy_from_slice(&z[..n]);
        if let Some(v) = measured {
            // The measured velocities in the reference's frame.
            match self.plant {
                Plant::FreeFlyers(_) => {
                    (plant[V0], plant[V1], plant[V2]) = (v[0] - d[1], v[1] - d[1], v[2] - d[1]);
                }
                Plant::Rigid(_) => plant[1] = v[0] - d[1],
            }
        }
        self.law_commands(&plant, d[2], 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oosim_controllers::{OnOffPd, ThrustLaw};
    use oosim_plants::{Desired, FreeFlyers};

    fn desired_of(d: &[f64; 4]) -> Desired {
        Desired {
            position: d[0],
            velocity: d[1],
            acceleration: d[2],
        }
    }

    /// The rows read off the controller reproduce eq. 7 and 8 evaluated directly on the
    /// absolute state (both thrust laws, estimated masses).
    #[test]
    fn control_rows_reproduce_the_controller() {
        let p = FreeFlyers::new(380.0, [85.0, 97.0], 2.6).unwrap();
        for law in [ThrustLaw::Paper, ThrustLaw::Consistent] {
            let controller = Backstepping::new([1.5, 0.8, 0.6], law).unwrap();
            let estimates = [400.0, 90.0, 95.0];
            let l = Law::Backstepping {
                controller,
                estimates,
                manipulators: [oosim_controllers::Manipulator::default(); 2],
            };
            let rows = ControlRows::new(&Plant::FreeFlyers(p), &l);
            let d = [3.1, 0.4, -0.02, 0.0];
            let x = [3.3, 0.37, 1.9, 0.41, 4.6, 0.33];
            let rel = [
                x[0] - d[0],
                x[1] - d[1],
                x[2] - d[0],
                x[3] - d[1],
                x[4] - d[0],
                x[5] - d[1],
            ];
            let o = controller.output(&estimates, &p.errors(&x, &desired_of(&d)), d[2]);
            let want = [o.u10, o.u02, o.c1, o.c2];
            for (j, (r, w)) in rows.commands.iter().zip(want).enumerate() {
                let got: f64 =
                    r.iter().zip(&rel).map(|(c, v)| c * v).sum::<f64>() + r[6] * d[2] + r[7];
                assert!((got - w).abs() < 1e-11 * (1.0 + w.abs()), "{law:?} {j}");
            }
        }
    }

    #[test]
    fn pd_rows_reproduce_the_switching_function() {
        let pd = OnOffPd::new(120.0, 300.0).unwrap();
        let body = oosim_plants::RigidBody::new(580.0).unwrap();
        let rows = ControlRows::new(&Plant::Rigid(body), &Law::Pd(pd));
        let d = [2.0, 0.1, 0.0, 0.0];
        let x = [1.7, 0.3];
        let [e, de] = OnOffPd::errors(&x, &desired_of(&d));
        let want = pd.switching(e, de);
        let r = rows.commands[2];
        let got = r[0] * (x[0] - d[0]) + r[1] * (x[1] - d[1]);
        assert!((got - want).abs() < 1e-12 * want.abs());
        assert_eq!(rows.accelerations[0][0], body.acceleration(1.0, 0.0));
    }
}
