//! The `yamor` command's library: everything the binary does, testable without it.
//!
//! - [`simulation`]: the in-process runner, the lockstep tick protocol of DESIGN.md driving the
//!   module firmware ([`module_node::CpgNetwork`]), the master and the physics world in one process.
//! - [`telemetry`]: the per-tick record and its CSV file.
//! - [`run_dir`]: the run directory every run writes, and its summary.
//! - [`bench`]: the speed measurements behind `yamor bench`.
//! - [`cli`]: the command line.

pub mod bench;
pub mod cli;
pub mod run_dir;
pub mod sim;
pub mod simulation;
pub mod telemetry;

pub use simulation::{SimConfig, Simulation};
