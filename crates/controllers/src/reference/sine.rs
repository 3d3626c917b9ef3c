//! `kind = "sine"`: `xd = offset + amplitude sin(omega t + phase)` (paper Section V, Fig. 7).

use super::exosystem::{Exosystem, EXO_DIM_MAX};

/// `[xd, xd', xd'', xd''']` (m, m/s, m/s^2, m/s^3) of the sinusoid at `t` (s): amplitude (m),
/// angular frequency (rad/s), phase (rad), offset (m).
#[inline]
pub(super) fn derivatives(amplitude: f64, omega: f64, phase: f64, offset: f64, t: f64) -> [f64; 4] {
    let (sin, cos) = (omega * t + phase).sin_cos();
    let w2 = omega * omega;
    [
        offset + amplitude * sin,
        amplitude * omega * cos,
        -amplitude * w2 * sin,
        -amplitude * w2 * omega * cos,
    ]
}

/// The sinusoid as a harmonic oscillator: `w = [sin(omega t + phase), cos(omega t + phase)]`
/// (dimensionless), `w1' = omega w2`, `w2' = -omega w1`. The output coefficients are formed
/// as in [`derivatives`], so both give the same products.
pub(super) fn exosystem(amplitude: f64, omega: f64, phase: f64, offset: f64, t: f64) -> Exosystem {
    let (sin, cos) = (omega * t + phase).sin_cos();
    let w2 = omega * omega;
    let one = EXO_DIM_MAX;
    let mut e = Exosystem::zero(2);
    e.state[..2].copy_from_slice(&[sin, cos]);
    e.matrix[0][1] = omega;
    e.matrix[1][0] = -omega;
    (e.outputs[0][0], e.outputs[0][one]) = (amplitude, offset);
    e.outputs[1][1] = amplitude * omega;
    e.outputs[2][0] = -amplitude * w2;
    e.outputs[3][1] = -amplitude * w2 * omega;
    e
}
