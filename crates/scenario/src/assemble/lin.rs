//! The arithmetic the closed loop's affine description is written in: the same code
//! evaluates a quantity (`f64`, for the flow and guards the DP5 integrator calls) or builds
//! its coefficient row over the augmented state ([`Row`], for the exact engine's flow matrix
//! and guard rows), so the two cannot drift apart.

/// Slots of a [`Row`]: the plant state in the reference's frame (up to 6 components, m and
/// m/s), the reference's exosystem state (up to [`EXO_DIM_MAX`] = 5; a reference uses
/// [`oosim_controllers::Reference::exo_dim`] of them), the held commands of a sampled
/// controller (4, N), the PWPF modulator's filter states (2, N; `modulator = "pwpf"` only)
/// and the constant 1. A closed loop maps the slots it uses onto its augmented state.
pub(super) mod slot {
    use oosim_controllers::EXO_DIM_MAX;
    /// First plant component.
    pub const PLANT: usize = 0;
    /// First exosystem component.
    pub const EXO: usize = 6;
    /// First held command: `[u10, u02, c1, c2]` (N).
    pub const HELD: usize = EXO + EXO_DIM_MAX;
    /// First PWPF filter state `[f1, f2]` (N).
    pub const FILTER: usize = HELD + 4;
    /// The constant 1.
    pub const ONE: usize = FILTER + 2;
    /// Number of slots.
    pub const COUNT: usize = ONE + 1;
}

use oosim_controllers::{EXO_COLUMNS, EXO_DIM_MAX};

/// A quantity of the closed loop that is affine in the augmented state: a number, or the row
/// of its coefficients.
pub(super) trait Lin: Copy {
    /// The constant `c` (times the augmented state's constant 1).
    fn constant(c: f64) -> Self;
    /// `self + other`.
    fn add(self, other: Self) -> Self;
    /// `self - other`.
    fn sub(self, other: Self) -> Self;
    /// `k self`.
    fn scale(self, k: f64) -> Self;
}

impl Lin for f64 {
    #[inline]
    fn constant(c: f64) -> Self {
        c
    }
    #[inline]
    fn add(self, other: Self) -> Self {
        self + other
    }
    #[inline]
    fn sub(self, other: Self) -> Self {
        self - other
    }
    #[inline]
    fn scale(self, k: f64) -> Self {
        self * k
    }
}

/// The coefficients of an affine quantity over the [`slot`]s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Row(pub [f64; slot::COUNT]);

impl Row {
    /// The row of slot `i` itself.
    pub fn unit(i: usize) -> Self {
        let mut r = [0.0; slot::COUNT];
        r[i] = 1.0;
        Row(r)
    }

    /// The row `c[0] w1 + ... + c[4] w5 + c[5]` over the exosystem's slots and the constant
    /// (a row of [`oosim_controllers::Exosystem`]).
    pub fn exo(c: [f64; EXO_COLUMNS]) -> Self {
        let mut r = [0.0; slot::COUNT];
        r[slot::EXO..slot::EXO + EXO_DIM_MAX].copy_from_slice(&c[..EXO_DIM_MAX]);
        r[slot::ONE] = c[EXO_DIM_MAX];
        Row(r)
    }
}

impl Lin for Row {
    #[inline]
    fn constant(c: f64) -> Self {
        let mut r = [0.0; slot::COUNT];
        r[slot::ONE] = c;
        Row(r)
    }
    #[inline]
    fn add(mut self, other: Self) -> Self {
        for (a, b) in self.0.iter_mut().zip(other.0) {
            *a += b;
        }
        self
    }
    #[inline]
    fn sub(mut self, other: Self) -> Self {
        for (a, b) in self.0.iter_mut().zip(other.0) {
            *a -= b;
        }
        self
    }
    #[inline]
    fn scale(mut self, k: f64) -> Self {
        for a in &mut self.0 {
            *a *= k;
        }
        self
    }
}
