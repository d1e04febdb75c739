//! The vocabulary every YaMoR process shares.
//!
//! - [`robot`]: robot descriptions (TOML), their validation and the symmetric
//!   genotype-to-phenotype mapping, resolved into a [`robot::Robot`].
//! - [`geometry`]: the YaMoR module's dimensions and docking faces.
//! - [`message`]: what modules, the master and the physics server say to each other.
//! - [`names`]: who sent a message ([`names::Sender`]) and what a process is called
//!   ([`names::ProcessName`]), built and read in one place.
//! - [`units`]: the CPG's fixed constants (paper Table I).
//! - [`clock`]: module clocks and the firmware's parent-state policy.
//! - [`quote`]: how errors quote ids, values and TOML syntax errors, short and on one line.
//! - [`scenario`]: what a run is; [`bus`]: the iceoryx2 bus; [`link`]: the Bluetooth link model.

pub mod atomic;
#[cfg(feature = "bus")]
pub mod bus;
pub mod clock;
pub mod fault;
pub mod geometry;
pub mod link;
pub mod message;
pub mod names;
pub mod pose;
#[cfg(feature = "bus")]
pub mod process;
pub mod quote;
pub mod rejections;
pub mod robot;
pub mod run_files;
pub mod scenario;
pub mod signals;
pub mod units;

pub use geometry::{Face, QuarterTurn};
pub use names::{ProcessName, Sender};
pub use robot::{Module, ModuleIndex, Robot, RobotError, Role};
