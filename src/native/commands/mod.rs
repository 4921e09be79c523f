//! One file per subcommand: its flags (clap `Args`) and what it does.

pub mod check;
pub mod fate;
pub mod fate_typed;
pub mod precision;
pub mod screenshot;
pub mod simulate;
pub mod sweep;
