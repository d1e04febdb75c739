//! Errors of loading a robot file.

use std::path::{Path, PathBuf};

/// A robot file could not be loaded: names the file and what is wrong in it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{kind}", file.as_ref().map(|f| format!("{}: ", f.display())).unwrap_or_default())]
pub struct RobotError {
    /// The file, when the robot came from one.
    pub file: Option<PathBuf>,
    /// What is wrong.
    pub kind: RobotErrorKind,
}

impl RobotError {
    pub(crate) fn new(file: Option<&Path>, kind: RobotErrorKind) -> Self {
        RobotError {
            file: file.map(Path::to_path_buf),
            kind,
        }
    }
}

/// What is wrong with a robot file. Field errors name the module and the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotErrorKind {
    #[error("cannot read: {0}")]
    Read(String),
    #[error("not a valid robot file: {0}")]
    Syntax(String),
    #[error("field 'name': {name:?}: {problem}")]
    BadName { name: String, problem: String },
    #[error("field 'provenance.{field}': {problem}")]
    Provenance {
        field: &'static str,
        problem: String,
    },
    #[error("no [[module]] entries")]
    NoModules,
    #[error("{count} modules (after mirroring) is more than the limit of {limit}")]
    TooManyModules { count: usize, limit: usize },
    #[error("module '{module}': field '{field}': {problem}")]
    Field {
        module: String,
        field: &'static str,
        problem: String,
    },
    #[error("module '{module}' is defined twice")]
    DuplicateId { module: String },
    #[error("no root: every module names a parent, so the parents form a cycle")]
    NoRoot,
    #[error("modules '{first}' and '{second}' both have no parent; a robot has one root")]
    TwoRoots { first: String, second: String },
    #[error("module '{module}': field 'parent': no module is called '{parent}' (orphan)")]
    Orphan { module: String, parent: String },
    #[error("module '{module}': field 'parent': the chain of parents loops back to '{module}'")]
    Cycle { module: String },
    #[error(
        "module '{module}': field 'face': face {face} of '{parent}' is already taken by '{other}'"
    )]
    FaceTaken {
        module: String,
        parent: String,
        face: String,
        other: String,
    },
}
