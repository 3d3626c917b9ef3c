//! One module per subcommand.

pub mod load;
pub mod run;
pub mod validate;
