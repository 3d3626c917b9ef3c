//! Exit statuses.

/// A run that started but failed part-way (outputs say so).
pub const RUN_FAILED: u8 = 1;
/// Bad input: an invalid scenario, an unusable output directory, bad arguments.
pub const USAGE: u8 = 2;
