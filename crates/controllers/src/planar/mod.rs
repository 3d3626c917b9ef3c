//! The planar family's controllers: on-off thruster allocation and the control laws carried
//! to the plane (docs/model.md, "Planar family").

pub mod allocation;

pub use allocation::{AllocatedThruster, Allocation, AllocationConfig, Competitor, MAX_ALLOCATED};
