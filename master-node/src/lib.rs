//! The YaMoR master: the process that sets the CPG parameters of every module.
//!
//! This crate holds the master's logic as a library. Today that is the [`Master`] taking part in
//! the lockstep protocol and sending scripted [`ParameterChange`]s; Powell's method, Brent's line
//! search and the fitness estimator join it in later work.

pub mod node;
mod schedule;

pub use schedule::{Master, ParameterChange};
