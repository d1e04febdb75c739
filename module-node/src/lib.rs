//! The firmware of one YaMoR module.
//!
//! - [`Oscillator`]: the nonlinear oscillator of paper Eq. 2, one node of the CPG.
//! - [`Coupling`]: the parent-to-child coupling term of paper Eq. 3.
//! - [`Rkf45`]: the adaptive embedded Runge-Kutta-Fehlberg 4(5) integrator the paper uses.
//! - [`ParentView`]: the last parent state received, extrapolated along its limit cycle.
//! - [`Firmware`]: the per-tick state machine. It sees only "tick k and the messages delivered to
//!   me" and returns "the messages I send and my servo setpoint", so the in-process runner and the
//!   module process drive exactly the same code.
//! - [`ModuleInbox`]: what reaches a module through its emulated Bluetooth links, released at
//!   its delivery tick; both runners feed the firmware through it.
//! - [`BusHistory`]: what the bus keeps for a restarted module, handed to its fresh inbox the
//!   same way by both runners.
//! - [`ModuleLearner`]: a module's own learner (`learner = "distributed"`), fed the fitness the
//!   master broadcasts; [`checkpoint`] saves it for a restarted module.
//! - [`ModuleSession`]: one module process's life in a run without IO (its death, its silent
//!   wait as a restarted process, its history); `node.rs` only moves messages to and from it.

pub mod checkpoint;
mod coupling;
mod firmware;
mod history;
mod inbox;
mod initial;
mod integrator;
pub mod learner;
mod network;
pub mod node;
mod oscillator;
mod parent;
mod session;

pub use coupling::Coupling;
pub use firmware::{Firmware, FirmwareConfig, Inbound, Outbound, ParameterRejected};
pub use history::BusHistory;
pub use inbox::{LinkCounts, LinkedQueue, MasterMessage, ModuleInbox};
pub use initial::random_initial_state;
pub use integrator::{Rkf45, StepStats};
pub use learner::{DistributedSetup, ModuleLearner, SharedReward};
pub use network::CpgNetwork;
pub use oscillator::{Oscillator, OscillatorState};
pub use parent::ParentView;
pub use session::{Begin, Heard, ModuleSession};
