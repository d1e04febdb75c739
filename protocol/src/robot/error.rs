//! Errors of loading a robot file.

use crate::quote::name as q;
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
    #[error("field 'name': {}: {problem}", q(name))]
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
    #[error("module {}: field '{field}': {problem}", q(module))]
    Field {
        module: String,
        field: &'static str,
        problem: String,
    },
    #[error("module {} is defined twice", q(module))]
    DuplicateId { module: String },
    #[error("no root: every module names a parent, so the parents form a cycle")]
    NoRoot,
    #[error(
        "modules {} and {} both have no parent; a robot has one root",
        q(first),
        q(second)
    )]
    TwoRoots { first: String, second: String },
    #[error(
        "module {}: field 'parent': no module is called {} (orphan)",
        q(module),
        q(parent)
    )]
    Orphan { module: String, parent: String },
    #[error(
        "module {}: field 'parent': the chain of parents loops back to {}",
        q(module),
        q(module)
    )]
    Cycle { module: String },
    #[error(
        "module {}: field 'face': face {face} of {} is already taken by {}",
        q(module),
        q(parent),
        q(other)
    )]
    FaceTaken {
        module: String,
        parent: String,
        face: String,
        other: String,
    },
}
