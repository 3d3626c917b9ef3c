//! One smooth piece of a reference as a linear exosystem.

/// The largest exosystem state (components): the five of a quintic piece.
pub const EXO_DIM_MAX: usize = 5;

/// Columns of the exosystem's rows: the state components, then the constant 1.
pub const EXO_COLUMNS: usize = EXO_DIM_MAX + 1;

/// One smooth piece of a reference as a linear exosystem: a state `w` of `dim` components
/// (at most [`EXO_DIM_MAX`], the unused ones zero) whose flow and outputs are affine in
/// `[w1, ..., w5, 1]`,
///
/// ```text
/// w' = matrix [w; 1],    [xd, xd', xd'', xd''']^T = outputs [w; 1]
/// ```
///
/// so that a closed loop that is affine in `xd` and its derivatives is linear in a state
/// augmented with `w` and a constant 1. Trapezoid and hold: `w = [xd, xd']` (m, m/s),
/// polynomial pieces with the piece's constant acceleration in the matrix. Sine:
/// `w = [sin(omega t + phase), cos(omega t + phase)]` (dimensionless), a harmonic oscillator
/// at `omega` (rad/s). Waypoints: `w = [xd, xd', xd'', xd''', xd'''']` (m, m/s, m/s^2, m/s^3,
/// m/s^4), a nilpotent chain driven by the quintic piece's constant fifth derivative. The
/// piece is valid until [`super::Reference::next_breakpoint`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exosystem {
    /// Number of state components the reference uses ([`super::Reference::exo_dim`]).
    pub dim: usize,
    /// `w` at the instant the piece was taken for (units of the components, see above).
    pub state: [f64; EXO_DIM_MAX],
    /// Rows of `w1', ..., w5'` over `[w1, ..., w5, 1]` (units of `w` per second).
    pub matrix: [[f64; EXO_COLUMNS]; EXO_DIM_MAX],
    /// Rows of `xd` (m), `xd'` (m/s), `xd''` (m/s^2) and `xd'''` (m/s^3) over
    /// `[w1, ..., w5, 1]`.
    pub outputs: [[f64; EXO_COLUMNS]; 4],
}

impl Exosystem {
    /// `[xd, xd', xd'', xd''']` (m, m/s, m/s^2, m/s^3) at the exosystem's state.
    pub fn derivatives(&self) -> [f64; 4] {
        self.outputs.map(|r| self.apply(&r))
    }

    /// `w'` at the exosystem's state (units of `w` per second).
    pub fn rates(&self) -> [f64; EXO_DIM_MAX] {
        self.matrix.map(|r| self.apply(&r))
    }

    fn apply(&self, row: &[f64; EXO_COLUMNS]) -> f64 {
        let mut s = row[EXO_DIM_MAX];
        for (c, w) in row.iter().zip(&self.state) {
            s += c * w;
        }
        s
    }

    /// A piece of constant acceleration `a` (m/s^2) at position `x` (m) and velocity `v`
    /// (m/s): `w = [xd, xd']`, `w1' = w2`, `w2' = a`.
    pub(super) fn constant_acceleration(x: f64, v: f64, a: f64) -> Self {
        let mut e = Self::zero(2);
        e.state[..2].copy_from_slice(&[x, v]);
        e.matrix[0][1] = 1.0;
        e.matrix[1][EXO_DIM_MAX] = a;
        e.outputs[0][0] = 1.0;
        e.outputs[1][1] = 1.0;
        e.outputs[2][EXO_DIM_MAX] = a;
        e
    }

    /// A polynomial piece of degree 5 at most: `w = [xd, xd', xd'', xd''', xd'''']` (the
    /// first five derivatives at the instant, m to m/s^4) and the constant fifth derivative
    /// `snap_rate` (m/s^5): `w_k' = w_{k+1}`, `w5' = snap_rate`.
    pub(super) fn chain(state: [f64; EXO_DIM_MAX], snap_rate: f64) -> Self {
        let mut e = Self::zero(EXO_DIM_MAX);
        e.state = state;
        for k in 0..EXO_DIM_MAX - 1 {
            e.matrix[k][k + 1] = 1.0;
        }
        e.matrix[EXO_DIM_MAX - 1][EXO_DIM_MAX] = snap_rate;
        for k in 0..4 {
            e.outputs[k][k] = 1.0;
        }
        e
    }

    pub(super) fn zero(dim: usize) -> Self {
        Self {
            dim,
            state: [0.0; EXO_DIM_MAX],
            matrix: [[0.0; EXO_COLUMNS]; EXO_DIM_MAX],
            outputs: [[0.0; EXO_COLUMNS]; 4],
        }
    }
}
