//! The planar family's controllers: on-off thruster allocation, the control laws carried to
//! the plane and the reaction wheels' share of the robots' torque (docs/planar.md).

pub mod allocation;
pub mod backstepping;
pub mod pd;
pub mod wheel;

pub use allocation::{AllocatedThruster, Allocation, AllocationConfig, Competitor, MAX_ALLOCATED};
pub use backstepping::{PlanarBackstepping, RobotCommand, MOMENT_LENGTH, WHEEL_MOMENT_LENGTH};
pub use pd::{PlanarPd, WrenchShare};
pub use wheel::WheelLaw;
