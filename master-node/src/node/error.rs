//! How the master process fails.

use crate::OptimizingMasterError;
use crate::records::RecordError;
use crate::setup::OptimizerSetupError;
use protocol::bus::{BusError, TickError};
use protocol::scenario::ScenarioError;

/// The master process failed.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(transparent)]
    Tick(#[from] TickError),
    #[error("cannot set up the optimiser: {0}")]
    Setup(#[from] OptimizerSetupError),
    #[error("the optimiser failed: {0}")]
    Optimizer(#[from] OptimizingMasterError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    File(#[from] protocol::run_files::RecordError),
}
