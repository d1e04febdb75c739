//! The `yamor` command's library: everything the binary does, testable without it.
//!
//! - [`simulation`]: the in-process runner, the lockstep tick protocol of DESIGN.md driving the
//!   module firmware ([`module_node::CpgNetwork`]), the master and the physics world in one process.
//! - [`run_dir`]: the run directory every run writes, and its summary.
//! - [`evolve`]: `yamor evolve`, the genetic algorithm with in-process evaluations;
//!   [`plot`]: PNG and SVG line plots.
//! - [`bench`]: the speed measurements behind `yamor bench`.
//! - [`experiment`]: `yamor experiment link-sweep`, the CPG under emulated latency and loss, and
//!   `yamor experiment table2`, the paper's Table II and Fig. 4-6.
//! - [`executor`]: where an experiment's runs execute: local threads or Slurm job arrays, and
//!   `yamor task`, one run in its own process.
//! - [`cli`]: the command line.
//! - [`supervisor`]: the process supervisor of a multi-process run (`yamor run`, `yamor ps`).

pub mod bench;
pub mod cli;
pub mod evolve;
pub mod executor;
pub mod experiment;
pub mod fault_report;
pub mod inject;
pub mod input;
pub mod plot;
pub mod run;
pub mod run_dir;
pub mod sim;
pub mod simulation;
pub mod supervisor;

pub use simulation::{SimConfig, Simulation};
