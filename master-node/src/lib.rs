//! The YaMoR master: the process that sets the CPG parameters of every module.
//!
//! This crate holds the master's logic as a library:
//! - [`Master`] takes part in the lockstep protocol and sends scripted [`ParameterChange`]s;
//! - [`optimize`] is the online optimiser's numerical core: Brent's line search, Powell's
//!   direction-set method with re-evaluation, the parameter space of a robot and the fitness
//!   estimator, all as serialisable ask/tell state machines;
//! - [`OptimizingMaster`] drives them tick by tick: sets a gait, measures the root's speed, tells
//!   Powell, sets the next gait;
//! - [`setup`] builds the master a scenario asks for; [`records`] writes what it does into the run
//!   directory, and [`checkpoint`] saves its state after every evaluation so it can resume;
//! - [`session`] is one master's life in a run without IO (resume, scheduled death, failure
//!   watch, logic, broadcast), driven by both runners;
//! - [`broadcast`] sends the parameter vectors with sequence numbers and resends a vector until
//!   every live module has acknowledged it;
//! - [`node`] is the master process on the bus.

pub mod broadcast;
pub mod checkpoint;
pub mod deaths;
mod logic;
pub mod node;
mod online_master;
pub mod optimize;
pub mod progress;
pub mod records;
mod schedule;
pub mod session;
pub mod setup;
pub mod topology;

pub use logic::MasterLogic;
pub use online_master::{
    EvaluationRecord, IterationRecord, OptimizingMaster, OptimizingMasterError,
};
pub use schedule::{Master, ParameterChange};
