//! What the master does each tick: scripted changes, or online optimisation.

use crate::online_master::{EvaluationRecord, OptimizingMaster, OptimizingMasterError};
use crate::schedule::Master;
use protocol::fault::FailedSet;
use protocol::message::{ParameterMessage, Tick};

/// The master's behaviour in the lockstep protocol.
#[derive(Debug, Clone)]
pub enum MasterLogic {
    /// Sends the scenario's scripted changes.
    Scripted(Master),
    /// Runs Powell's method on the walking robot.
    Optimizing(Box<OptimizingMaster>),
}

impl MasterLogic {
    /// Handles tick `tick`, the root at `root` (x, y in m) at its start: appends the messages to
    /// send to `out` and returns the evaluation that ended at this tick, if any.
    pub fn on_tick(
        &mut self,
        tick: Tick,
        root: [f64; 2],
        out: &mut Vec<ParameterMessage>,
    ) -> Result<Option<EvaluationRecord>, OptimizingMasterError> {
        match self {
            MasterLogic::Scripted(master) => {
                master.on_tick(tick, out);
                Ok(None)
            }
            MasterLogic::Optimizing(master) => master.on_tick(tick, root, out),
        }
    }

    /// The failed modules changed to `failed` at tick `tick` (the master sends the new topology
    /// itself): an optimising master starts again on the damaged body.
    pub fn on_failures(
        &mut self,
        tick: Tick,
        failed: FailedSet,
    ) -> Result<(), OptimizingMasterError> {
        match self {
            MasterLogic::Scripted(_) => Ok(()),
            MasterLogic::Optimizing(master) => master.adapt(tick, failed),
        }
    }

    /// Whether the run should end after the tick just handled (an optimisation that is over).
    pub fn wants_stop(&self) -> bool {
        self.optimizer().is_some_and(OptimizingMaster::wants_stop)
    }

    /// The optimising master, if this is one.
    pub fn optimizer(&self) -> Option<&OptimizingMaster> {
        match self {
            MasterLogic::Optimizing(master) => Some(master),
            MasterLogic::Scripted(_) => None,
        }
    }
}
