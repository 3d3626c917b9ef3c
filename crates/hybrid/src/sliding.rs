//! Filippov sliding on a switching surface.
//!
//! When a jump on guard `g` leaves the state on the surface `g = 0` with the new mode's vector
//! field pointing straight back across it, and the old mode's field pointed into it from the
//! other side, an ideal relay would switch infinitely often (chattering). Filippov's
//! convention replaces that by motion along the surface with the convex combination
//!
//! ```text
//! f = a f+ + (1 - a) f-,   a = g'- / (g'- - g'+)   (so that g' = a g'+ + (1 - a) g'- = 0)
//! ```
//!
//! where `f+` is the field of the mode on the guard's positive side, `f-` that of the negative
//! side, and `g'±` the guard's rates along them. `a` is the fraction of time the positive
//! side's mode is active in the chattering limit (for a thruster on where its guard is
//! positive: its duty cycle), so integrals of mode-dependent integrands (propellant) come out
//! as their duty-weighted averages, exactly. Sliding ends where `a` leaves `[0, 1]`: `g'+`
//! rising through zero (the flow leaves to the positive side) or `g'-` falling through zero
//! (to the negative side).

use crate::model::HybridModel;

/// An active sliding mode: the guard it slides on and the two modes beside it.
#[derive(Debug, Clone)]
pub struct SlidingState<Mode> {
    /// Index of the guard whose surface carries the motion.
    pub guard: usize,
    /// Name of that guard.
    pub name: &'static str,
    /// The mode on the guard's positive side (`g > 0`).
    pub plus: Mode,
    /// The mode on the guard's negative side.
    pub minus: Mode,
}

/// The Filippov fraction from the two guard rates: `a = g'- / (g'- - g'+)`, clamped to [0, 1].
#[inline]
pub fn filippov_fraction(rate_plus: f64, rate_minus: f64) -> f64 {
    let den = rate_minus - rate_plus;
    if den > 0.0 {
        (rate_minus / den).clamp(0.0, 1.0)
    } else if rate_plus >= 0.0 {
        1.0
    } else {
        0.0
    }
}

impl<Mode> SlidingState<Mode> {
    /// Evaluates both fields into `fp` and `fm` and returns `(a, g'+, g'-)`.
    pub fn rates<M: HybridModel<Mode = Mode> + ?Sized>(
        &self,
        model: &M,
        t: f64,
        x: &[f64],
        fp: &mut [f64],
        fm: &mut [f64],
    ) -> (f64, f64, f64) {
        model.flow(t, x, &self.plus, fp);
        model.flow(t, x, &self.minus, fm);
        let rp = model.guard_rate(self.guard, t, x, &self.plus, fp);
        let rm = model.guard_rate(self.guard, t, x, &self.minus, fm);
        (filippov_fraction(rp, rm), rp, rm)
    }

    /// The Filippov vector field at `(t, x)` into `out`, using `fp`, `fm` as scratch; returns `a`.
    pub fn field<M: HybridModel<Mode = Mode> + ?Sized>(
        &self,
        model: &M,
        t: f64,
        x: &[f64],
        fp: &mut [f64],
        fm: &mut [f64],
        out: &mut [f64],
    ) -> f64 {
        let (a, _, _) = self.rates(model, t, x, fp, fm);
        for ((o, p), m) in out.iter_mut().zip(fp.iter()).zip(fm.iter()) {
            *o = a * p + (1.0 - a) * m;
        }
        a
    }

    /// `(a, g'+, g'-)` at `(t, x)`, allocating its own scratch (for observers; the
    /// integrator's hot path uses [`SlidingState::rates`]).
    pub fn fraction<M: HybridModel<Mode = Mode> + ?Sized>(
        &self,
        model: &M,
        t: f64,
        x: &[f64],
    ) -> (f64, f64, f64) {
        let n = x.len();
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        self.rates(model, t, x, &mut fp, &mut fm)
    }
}

#[cfg(test)]
mod tests {
    use super::filippov_fraction;

    #[test]
    fn fraction_balances_the_rates() {
        // x' = 0.5 - sgn(x): f+ = -0.5, f- = 1.5 on g = x: a = 0.75.
        let a = filippov_fraction(-0.5, 1.5);
        assert!((a - 0.75).abs() < 1e-15);
        assert!((a * -0.5 + (1.0 - a) * 1.5).abs() < 1e-15);
    }

    #[test]
    fn fraction_leaves_the_unit_interval_only_by_clamping() {
        assert_eq!(filippov_fraction(0.1, 1.0), 1.0);
        assert_eq!(filippov_fraction(-1.0, -0.1), 0.0);
        assert_eq!(filippov_fraction(0.0, 0.0), 1.0);
    }
}
