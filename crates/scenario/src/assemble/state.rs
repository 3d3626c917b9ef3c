//! The closed loop's frames and signals: the reference on the mode's piece, the absolute
//! plant state from the integrated one, and what a trajectory row shows.

use oosim_plants::free_flyers::{V0, V1, V2, X0, X1, X2};

use super::describe::Inputs;
use super::{ClosedLoop, LoopMode, Plant};

/// The signals a trajectory row shows at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Signals {
    /// Desired body position `xd` (m).
    pub x_des: f64,
    /// Body error `e0 = x0 - xd` (m).
    pub e0: f64,
    /// Robot-body distances `[d1, d2]` (m); NaN for the rigid body.
    pub distances: [f64; 2],
    /// Delivered thruster forces `[u1, u2]` (N); during sliding, the Filippov average.
    pub thrust: [f64; 2],
    /// Delivered manipulator forces `[u10, u02]` (N); zero for the rigid body.
    pub manipulators: [f64; 2],
    /// The thruster commands `[c1, c2]` (N) the relays act on: eq. 8's `u1c`, `u2c`
    /// (backstepping) or the PD's `s` for both (held between samples by a sampled
    /// controller).
    pub commands: [f64; 2],
    /// Contact state of each arm (in stroke without stops).
    pub contact: [super::ContactState; 2],
    /// Constraint forces `[lambda_1, lambda_2]` (N) of locked arms, in the arms' sign
    /// convention (`+lambda` on the robot, `-lambda` on the body); zero otherwise.
    pub constraints: [f64; 2],
}

impl ClosedLoop {
    /// The instant at which the mode's reference piece is evaluated for `t` (s): `t`, or just
    /// before the piece's end corner once `t` reaches it (its left limit, so a step ending on
    /// a corner integrates one smooth piece).
    #[inline]
    pub(super) fn piece_time(&self, t: f64, mode: &LoopMode) -> f64 {
        if t >= mode.segment_end {
            mode.segment_end.next_down()
        } else {
            t
        }
    }

    /// `[xd, xd', xd'', xd''']` for the reference piece the mode is on (see
    /// [`ClosedLoop::piece_time`]).
    #[inline]
    pub(super) fn desired(&self, t: f64, mode: &LoopMode) -> [f64; 4] {
        self.reference.derivatives(self.piece_time(t, mode))
    }

    /// The absolute plant state (m, m/s) from the integrated one. The integrator carries
    /// positions and velocities relative to the reference, `z = x - xd`, `w = v - vd`: they
    /// stay of the order of the reach while the positions travel tens of metres, so the
    /// error control (relative to each component's size) holds the differences the controller
    /// acts on to the tolerance. Rigid body: the first two entries.
    #[inline]
    pub(super) fn absolute(&self, z: &[f64], d: &[f64; 4]) -> [f64; 6] {
        match self.plant {
            Plant::FreeFlyers(_) => [
                z[X0] + d[0],
                z[V0] + d[1],
                z[X1] + d[0],
                z[V1] + d[1],
                z[X2] + d[0],
                z[V2] + d[1],
            ],
            Plant::Rigid(_) => [z[0] + d[0], z[1] + d[1], 0.0, 0.0, 0.0, 0.0],
        }
    }

    /// What the valves switch on at `(t, z)` (N): the PWPF filter states `[f1, f2]` with
    /// `modulator = "pwpf"`, else the thrust commands `[c1, c2]`.
    pub(super) fn valve_inputs(&self, t: f64, z: &[f64], mode: &LoopMode) -> [f64; 2] {
        match self.pwpf {
            Some(_) => {
                let n = self.plant_dim();
                [z[n], z[n + 1]]
            }
            None => self.thrust_commands(t, z, mode),
        }
    }

    /// The absolute plant state (`x0, v0, x1, v1, x2, v2` or `x, v`; m, m/s) at time `t` from
    /// the integrated state `z` (what the integrator and observers see).
    pub fn plant_state(&self, t: f64, z: &[f64], mode: &LoopMode) -> Vec<f64> {
        let x = self.absolute(z, &self.desired(t, mode));
        x[..self.plant_dim()].to_vec()
    }

    /// The integrated state (relative to the reference, see [`ClosedLoop::plant_state`]) of the
    /// absolute plant state `x` at time `t`; quadrature components are copied.
    pub fn integrated_state(&self, t: f64, x: &[f64], mode: &LoopMode) -> Vec<f64> {
        let d = self.desired(t, mode);
        let mut z = x.to_vec();
        let n = self.plant_dim();
        for k in (0..n).step_by(2) {
            z[k] -= d[0];
            z[k + 1] -= d[1];
        }
        z
    }

    /// The rates `[u10', u02']` (N/s) of the delivered manipulator forces at time `t`, given
    /// the integrated state's rate `dz` (the flow; while sliding, its Filippov combination):
    /// eq. 7's rows applied to `(dz, xd''', 0)`, times the efficiency. Zero on a saturated
    /// branch, on an open or non-pressing push contact, under a sampled controller (the
    /// forces are held) and for the rigid body.
    pub fn manipulator_force_rates(&self, t: f64, dz: &[f64], mode: &LoopMode) -> [f64; 2] {
        let super::Law::Backstepping { manipulators, .. } = &self.law else {
            return [0.0; 2];
        };
        if mode.held.is_some() {
            return [0.0; 2];
        }
        let d = self.desired(t, mode);
        let mut rates = [0.0; 6];
        let n = self.plant_dim();
        rates[..n].copy_from_slice(&dz[..n]);
        let c = self.law_commands(&rates, d[3], 0.0);
        // An open or non-pressing push arm delivers zero: its rate is zero too.
        std::array::from_fn(|k| {
            if mode.saturation[k] == 0 {
                self.contact_force(k, mode, c[k] * manipulators[k].efficiency)
            } else {
                0.0
            }
        })
    }

    /// The constraint forces `[lambda_1, lambda_2]` (N) at `(t, z)` in `mode`.
    pub fn constraint_signals(&self, t: f64, z: &[f64], mode: &LoopMode) -> [f64; 2] {
        let d = self.desired(t, mode);
        self.describe(mode, &self.inputs(z, mode, &d)).constraints
    }

    /// The signals at `(t, x)`: reference, body error, distances, delivered forces. `sliding`
    /// gives the Filippov fraction and the two side modes while the run slides.
    pub fn signals(
        &self,
        t: f64,
        z: &[f64],
        mode: &LoopMode,
        sliding: Option<(f64, &LoopMode, &LoopMode)>,
    ) -> Signals {
        let d = self.desired(t, mode);
        let x = &self.absolute(z, &d);
        let inputs: Inputs<f64> = self.inputs(z, mode, &d);
        let affine = self.describe(mode, &inputs);
        let [u1, u2, u10, u02] = affine.forces;
        let commands = [affine.commands[2], affine.commands[3]];
        let thrust = match sliding {
            Some((a, plus, minus)) => {
                let (p, m) = (plus.thrust(), minus.thrust());
                [a * p[0] + (1.0 - a) * m[0], a * p[1] + (1.0 - a) * m[1]]
            }
            None => [u1, u2],
        };
        match self.plant {
            Plant::FreeFlyers(p) => Signals {
                x_des: d[0],
                e0: z[X0],
                distances: p.distances(x),
                thrust,
                manipulators: [u10, u02],
                commands,
                contact: mode.contact,
                constraints: affine.constraints,
            },
            Plant::Rigid(_) => Signals {
                x_des: d[0],
                e0: z[0],
                distances: [f64::NAN; 2],
                thrust,
                manipulators: [0.0; 2],
                commands,
                contact: mode.contact,
                constraints: [0.0; 2],
            },
        }
    }
}
