//! What the processes say to each other, tick by tick.
//!
//! These payloads are plain `Copy` data with a C layout so that the multi-process run can send them
//! as iceoryx2 payloads unchanged; the in-process runner passes the same values through an
//! in-memory bus. A message sent during tick k is delivered at tick k + 1 at the earliest.

use crate::robot::ModuleIndex;
#[cfg(feature = "bus")]
use iceoryx2::prelude::ZeroCopySend;

/// Tick number: tick k starts at simulated time k * 10 ms.
pub type Tick = u64;

/// The state (x, v) of one oscillator, sent to the children of its module every tick and relayed
/// unchanged by rigid modules.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
#[cfg_attr(
    feature = "bus",
    derive(ZeroCopySend),
    type_name("yamor::StateMessage")
)]
pub struct StateMessage {
    /// The module whose oscillator this is (not the relaying module).
    pub origin: u32,
    /// The tick at whose start this state holds.
    pub stamp: Tick,
    /// Oscillator output x, rad.
    pub x: f64,
    /// Oscillator velocity state v, rad (dx/dt = v / tau).
    pub v: f64,
}

/// A module's servo command for one tick, with what the module knows of its own oscillator.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
#[cfg_attr(
    feature = "bus",
    derive(ZeroCopySend),
    type_name("yamor::SetpointMessage")
)]
pub struct SetpointMessage {
    /// Target joint angle at the start of the tick, rad.
    pub target: f64,
    /// Rate of the target, rad/s: the servo follows `target + rate * (t - t_k)` during the tick.
    pub rate: f64,
    /// The module's oscillator x at the start of the tick, rad (0 for a rigid relay).
    pub x: f64,
    /// The module's oscillator v at the start of the tick, rad (0 for a rigid relay).
    pub v: f64,
    /// Age of the parent state the module used, ticks (u32::MAX: none received yet or no parent).
    pub parent_age: u32,
    /// Sequence number of the newest master message the module has applied (0: none yet): its
    /// acknowledgement, which the physics server relays to the master in the next tick message.
    pub master_seq: u64,
}

impl SetpointMessage {
    /// An answer that carries no setpoint (a hello, the master's ack, a dead module's silence):
    /// nothing the physics server applies.
    pub const IDLE: SetpointMessage = SetpointMessage {
        target: 0.0,
        rate: 0.0,
        x: 0.0,
        v: 0.0,
        parent_age: u32::MAX,
        master_seq: 0,
    };
}

/// New CPG parameters for one module, from the master. They take effect without a reset.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(
    feature = "bus",
    derive(ZeroCopySend),
    type_name("yamor::ParameterMessage")
)]
pub struct ParameterMessage {
    /// The module addressed.
    pub module: u32,
    /// E, rad^2, in [1e-3, pi/4] (`units::check_energy`; the firmware refuses others).
    pub energy: f64,
    /// phi, rad: phase difference to the parent oscillator.
    pub phase: f64,
}

impl ParameterMessage {
    /// The addressed module as an index.
    pub fn module_index(&self) -> ModuleIndex {
        self.module as ModuleIndex
    }
}

pub use crate::pose::Pose;

/// The fitness of one evaluation, broadcast by the master to every module's own learner
/// (`learner = "distributed"`, docs/learners.md): the only thing a module learns of the others.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FitnessMessage {
    /// The evaluation measured, from 0 over the run (the master's `evaluations.csv` index).
    pub evaluation: u64,
    /// The first evaluation of the optimisation it belongs to: 0, or the first after the latest
    /// change of the failed modules (the learners start again on the damaged body).
    pub segment: u64,
    /// The speed measured, m/s (the fitness estimator's, paper Section V.C).
    pub fitness: f64,
}

/// Why a fitness message is refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FitnessRejected {
    #[error("fitness {0} is not a finite speed of at most {MAX_FITNESS} m/s")]
    Fitness(f64),
    #[error("evaluation {evaluation} comes before its optimisation's first, {segment}")]
    Segment { evaluation: u64, segment: u64 },
}

/// Largest speed a fitness message may carry, m/s (a module walks at most a few cm/s).
pub const MAX_FITNESS: f64 = 100.0;

impl FitnessMessage {
    /// Checks that the message is one a master sends.
    pub fn check(&self) -> Result<(), FitnessRejected> {
        if !(self.fitness.is_finite() && self.fitness.abs() <= MAX_FITNESS) {
            return Err(FitnessRejected::Fitness(self.fitness));
        }
        if self.evaluation < self.segment {
            return Err(FitnessRejected::Segment {
                evaluation: self.evaluation,
                segment: self.segment,
            });
        }
        Ok(())
    }
}

/// One message of the master's broadcast (`yamor/parameters`): the whole parameter vector with
/// its sequence number, and the latest fitness when the modules learn (every kind of master
/// message shares the sequence numbers, so one acknowledgement covers both).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MasterBroadcast {
    /// Sequence number, > 0 (see `master_node::Broadcast`).
    pub seq: u64,
    /// Every module's parameters.
    pub parameters: Vec<ParameterMessage>,
    /// The fitness of the latest evaluation (`learner = "distributed"` only).
    pub fitness: Option<FitnessMessage>,
}
