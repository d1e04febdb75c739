//! Errors of loading a scenario.

use crate::robot::RobotError;
use std::path::PathBuf;

/// A scenario could not be loaded: names the file and the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    #[error("{}: cannot read: {message}", file.display())]
    Read { file: PathBuf, message: String },
    #[error("{}: not a valid scenario file: {message}", file.display())]
    Syntax { file: PathBuf, message: String },
    #[error("{}: field 'robot': {source}", file.display())]
    Robot {
        file: PathBuf,
        source: Box<RobotError>,
    },
    #[error("{}: field '{field}': {problem}", file.display())]
    Field {
        file: PathBuf,
        field: &'static str,
        problem: String,
    },
    /// Printed whole, its source included: one sentence, the cause once (`launch::one_sentence`
    /// adds a source only if the text does not hold it).
    #[error("{}: {source}", file.display())]
    World {
        file: PathBuf,
        source: super::WorldSectionError,
    },
}
