//! The planar family's controllers: on-off thruster allocation and the control laws carried
//! to the plane (docs/planar.md).

pub mod allocation;
pub mod backstepping;
pub mod pd;

pub use allocation::{AllocatedThruster, Allocation, AllocationConfig, Competitor, MAX_ALLOCATED};
pub use backstepping::{PlanarBackstepping, RobotCommand, MOMENT_LENGTH};
pub use pd::{PlanarPd, WrenchShare};
