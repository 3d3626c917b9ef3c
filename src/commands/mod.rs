//! One module per subcommand.

pub mod compare;
pub mod init;
pub mod key_docs;
pub mod load;
pub mod merge;
pub mod paper;
pub mod run;
pub mod run_planar;
pub mod sweep;
pub mod validate;
