//! The supervisor's errors, one enum per fallible operation.

use super::registry::RegistryError;
use super::spec::PlanError;
use std::path::PathBuf;

/// One process could not be started.
#[derive(Debug, thiserror::Error)]
pub enum SpawnError {
    #[error("cannot start {name}: {program}: {source}")]
    Spawn {
        name: String,
        program: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot start {name}: {program} is not an executable file (nor in PATH)")]
    NotFound { name: String, program: PathBuf },
    #[error("cannot open the log of {name}, {path}: {source}")]
    Log {
        name: String,
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{name} ({program}) started but has no pid: it exited at once")]
    NoPid { name: String, program: PathBuf },
}

impl SpawnError {
    /// The name of the process that failed.
    pub fn name(&self) -> &str {
        match self {
            SpawnError::Spawn { name, .. }
            | SpawnError::NotFound { name, .. }
            | SpawnError::Log { name, .. }
            | SpawnError::NoPid { name, .. } => name,
        }
    }
}

/// [`super::supervise`] failed. Whatever had been started was stopped and the run's bus
/// resources and registry entry were removed before this was returned.
#[derive(Debug, thiserror::Error)]
pub enum SuperviseError {
    #[error("invalid run plan: {0}")]
    Plan(#[from] PlanError),
    #[error("cannot start the supervisor's runtime: {0}")]
    Runtime(std::io::Error),
    #[error("cannot listen for signals: {0}")]
    Signals(std::io::Error),
    #[error("cannot create the log folder {path}: {source}")]
    LogDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot create the run's private bus folder {path}: {source}")]
    BusRoot {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Spawn(#[from] SpawnError),
    #[error(transparent)]
    Registry(#[from] RegistryError),
}
