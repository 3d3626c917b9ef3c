//! One module per subcommand.

pub mod load;
pub mod merge;
pub mod run;
pub mod sweep;
pub mod validate;
