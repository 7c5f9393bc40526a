//! One module per subcommand.

pub mod analyse;
pub mod check;
pub mod explain;
pub mod export;
pub mod graph;
pub mod run;
pub mod test;
pub mod trace;
pub mod traces;
pub mod verify;
