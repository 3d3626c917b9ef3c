//! The one error type of this crate: an invalid plant parameter.

/// A plant parameter out of range. Every variant carries the offending value.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// The passive body's mass `m0` is not finite and positive.
    #[error("body mass must be finite and > 0 kg, got {value} kg")]
    BodyMass {
        /// The value given (kg).
        value: f64,
    },
    /// A robot's mass (`m1` for index 0, `m2` for index 1) is not finite and positive.
    #[error("mass of robot {} must be finite and > 0 kg, got {value} kg", index + 1)]
    RobotMass {
        /// 0 for the left robot (m1), 1 for the right robot (m2).
        index: usize,
        /// The value given (kg).
        value: f64,
    },
    /// The manipulator reach `xm` is not finite and positive.
    #[error("manipulator reach must be finite and > 0 m, got {value} m")]
    Reach {
        /// The value given (m).
        value: f64,
    },
    /// The rigid assembly's mass `m` is not finite and positive.
    #[error("rigid-body mass must be finite and > 0 kg, got {value} kg")]
    Mass {
        /// The value given (kg).
        value: f64,
    },
}
