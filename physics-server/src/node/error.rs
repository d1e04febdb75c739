//! How the server process fails.

use crate::error::BuildError;
use crate::records::RecordsError;
use protocol::bus::BusError;
use protocol::robot::MAX_MODULES;
use protocol::scenario::ScenarioError;
use std::path::PathBuf;
use std::time::Duration;

/// The server process failed.
#[derive(Debug, thiserror::Error)]
pub enum ServerError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("cannot build the world: {0}")]
    Build(#[from] BuildError),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("robot has {0} modules; the bus carries at most {MAX_MODULES}")]
    TooLarge(usize),
    #[error("cannot write {path}: {message}")]
    Record { path: PathBuf, message: String },
    #[error("participants never said hello within {timeout:?}: {missing:?}")]
    Startup {
        timeout: Duration,
        missing: Vec<String>,
    },
    #[error("stopped before the run started")]
    Interrupted,
    #[error(transparent)]
    File(#[from] protocol::run_files::RecordError),
    #[error(transparent)]
    Ringer(#[from] protocol::bus::RingerError),
}

impl From<RecordsError> for ServerError {
    fn from(e: RecordsError) -> ServerError {
        ServerError::Record {
            path: e.path,
            message: e.source.to_string(),
        }
    }
}

pub(super) fn record_error(path: &std::path::Path) -> impl Fn(std::io::Error) -> ServerError + '_ {
    move |e| ServerError::Record {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}
