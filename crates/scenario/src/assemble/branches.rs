//! The discrete side of the closed loop: controller samples, valve decisions and the
//! branches of the kink guards.

use oosim_hybrid::HybridModel;
use oosim_plants::free_flyers::{V0, V1, V2};

use super::{ClosedLoop, GuardId, Held, LoopMode, Plant};

impl ClosedLoop {
    /// The time of controller sample `k` (s).
    pub(super) fn sample_time(&self, k: u64) -> f64 {
        self.t0 + k as f64 * self.sample_period
    }

    /// The thrust commands `[c1, c2]` (N) in effect at `(t, z)`: held, or computed now.
    pub(super) fn thrust_commands(&self, t: f64, z: &[f64], mode: &LoopMode) -> [f64; 2] {
        // Held: the description's commands are the held ones (no reference or state needed).
        if let Some(h) = mode.held {
            return h.commands;
        }
        let d = self.desired(t, mode);
        let c = self.describe(mode, &self.inputs(z, mode, &d)).commands;
        [c[2], c[3]]
    }

    /// Takes a controller sample at `t`: measures (with noise), computes, holds, and lets the
    /// valves decide on the held commands.
    pub(super) fn sample(&mut self, t: f64, z: &[f64], mode: &mut LoopMode) {
        let d = self.desired(t, mode);
        let x = &self.absolute(z, &d);
        let plant = self.plant;
        let measured = self.noise.as_mut().map(|n| match plant {
            Plant::FreeFlyers(_) => n.measure([x[V0], x[V1], x[V2]]),
            Plant::Rigid(_) => n.measure([x[1], 0.0, 0.0]),
        });
        let [u10, u02, c1, c2] = self.sampled_commands(z, measured, &d);
        mode.held = Some(Held {
            manipulators: [u10, u02],
            commands: [c1, c2],
        });
        mode.samples += 1;
        self.reevaluate_valves(t, [c1, c2], mode);
    }

    pub(super) fn reevaluate_valves(&mut self, t: f64, c: [f64; 2], mode: &mut LoopMode) {
        for (valve, c) in mode.thrusters.iter_mut().zip(c) {
            valve.reevaluate(t, c);
        }
    }

    /// Sets the branch of every kink guard from the sign of its value, or of its rate along
    /// the flow where the value is exactly zero (so a kink guard that starts on its surface
    /// still integrates the right branch while it leaves it). Saturation and push first: the
    /// power depends on the delivered force.
    pub(super) fn set_branches(&self, t: f64, x: &[f64], mode: &mut LoopMode) {
        for which in [&self.kinks.saturation, &self.kinks.others] {
            if which.is_empty() {
                continue;
            }
            let mut values = [0.0; 8];
            let values = &mut values[..which.len()];
            self.guards(which, t, x, mode, values);
            for (&i, &g) in which.iter().zip(values.iter()) {
                let positive = if g != 0.0 {
                    g > 0.0
                } else {
                    self.sign_ahead(i, t, x, mode)
                };
                self.set_branch(self.guards[i], positive, t, x, mode);
            }
        }
    }

    /// The branch of kink guard `i` after it fired at `(t, x)`.
    pub(super) fn branch_after_crossing(&self, i: usize, t: f64, x: &[f64], mode: &mut LoopMode) {
        let g = self.guard(i, t, x, mode);
        let positive = if g != 0.0 {
            g > 0.0
        } else {
            self.sign_ahead(i, t, x, mode)
        };
        self.set_branch(self.guards[i], positive, t, x, mode);
    }

    /// The sign guard `i` takes just after `(t, x)` where it is exactly zero: its value after a
    /// short second-order (Heun) step of 1e-4 s along the flow, which sees a zero of any
    /// order up to two (at a start on the reference both factors of a manipulator power vanish
    /// with zero rate, and only the curvature tells the branch).
    fn sign_ahead(&self, i: usize, t: f64, x: &[f64], mode: &LoopMode) -> bool {
        let n = x.len();
        let dt = 1e-4;
        let (mut f0, mut f1, mut x1) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.flow(t, x, mode, &mut f0);
        for k in 0..n {
            x1[k] = x[k] + dt * f0[k];
        }
        self.flow(t + dt, &x1, mode, &mut f1);
        for k in 0..n {
            x1[k] = x[k] + 0.5 * dt * (f0[k] + f1[k]);
        }
        self.guard(i, t + dt, &x1, mode) > 0.0
    }

    #[inline]
    fn set_branch(&self, id: GuardId, positive: bool, t: f64, x: &[f64], mode: &mut LoopMode) {
        match id {
            GuardId::ForceSign(k) => mode.force_positive[k] = positive,
            GuardId::RelativeVelocitySign(k) => mode.relative_velocity_positive[k] = positive,
            GuardId::VelocityKink(k) => {
                mode.velocity_positive[k] = positive;
                if let Plant::Rigid(_) = self.plant {
                    mode.velocity_positive = [positive; 2];
                }
            }
            GuardId::Push(k) => mode.pressing[k] = positive,
            GuardId::Saturation(k) => {
                // The guard is the margin to the limit: positive inside.
                mode.saturation[k] = if positive {
                    0
                } else {
                    self.saturated_side(k, t, x, mode)
                };
            }
            _ => {}
        }
    }

    /// The saturated branch (+1 or -1) of manipulator `k` at `(t, x)`: the sign of its
    /// command. (Out of line: the branch setting it is called for every kink guard at every
    /// event, and this is its only large part.)
    #[inline(never)]
    fn saturated_side(&self, k: usize, t: f64, x: &[f64], mode: &LoopMode) -> i8 {
        let d = self.desired(t, mode);
        if self.describe(mode, &self.inputs(x, mode, &d)).commands[k] >= 0.0 {
            1
        } else {
            -1
        }
    }

    /// A finite-difference rate of guard `i` along `dx` (for guards whose rate only picks a
    /// branch; the thruster surfaces have exact rates).
    pub(super) fn fd_rate(&self, i: usize, t: f64, x: &[f64], mode: &LoopMode, dx: &[f64]) -> f64 {
        let delta = 1e-6 * (1.0 + t.abs());
        let xp: Vec<f64> = x.iter().zip(dx).map(|(a, b)| a + delta * b).collect();
        let xm: Vec<f64> = x.iter().zip(dx).map(|(a, b)| a - delta * b).collect();
        (self.guard(i, t + delta, &xp, mode) - self.guard(i, t - delta, &xm, mode)) / (2.0 * delta)
    }
}
