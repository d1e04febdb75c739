//! The in-process runner: the robot's modules, the master and the physics server in one
//! process, driven tick by tick through the same state machines the processes drive
//! (docs/architecture.md, "One tick").
//!
//! - [`Simulation`] advances a robot one lockstep tick at a time: [`module_node::CpgNetwork`]
//!   (every module's [`module_node::ModuleSession`] behind an in-memory bus),
//!   [`master_node::session::MasterSession`] and [`physics_server::ServerCore`].
//! - [`run_sim`] and [`run_with_master`] run a scenario and write its run directory
//!   ([`RunDir`]), the files `yamor run`'s processes write, byte for byte.
//!
//! Tests, experiments (Table II, the link sweep, the sensitivity grid), the GA's evaluations and
//! `yamor sim` all call this crate. It opens no bus and starts no process: where the processes
//! exchange messages over iceoryx2, [`module_node::CpgNetwork`]'s in-memory queues carry them,
//! and the lockstep barrier has nobody to wait for.

mod lockstep;
mod run;
pub mod run_dir;

pub use lockstep::{SimConfig, Simulation};
pub use run::{SimError, run_sim, run_with_master};
pub use run_dir::{RunDir, RunDirError, RunInfo, RunStatus};
