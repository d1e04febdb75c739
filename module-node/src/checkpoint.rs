//! A module's learner checkpoint (`learner = "distributed"`): its [`ModuleLearner`], saved in the
//! run directory's `checkpoints/module-<n>.checkpoint` whenever it changed in a tick (before the
//! module answers that tick), so that a module process the scenario kills and a new process of it
//! resumes the learner where it was. A short text line names the format, then the postcard
//! encoding; it is written whole (a temporary file renamed over the old one).
//!
//! The in-process runner keeps the same state in memory: its restarted module takes the dead
//! module's learner, which is what the file holds (the learner changes only in ticks the module
//! lived through, and each such change was saved before the tick ended).

use crate::learner::ModuleLearner;
use protocol::ModuleIndex;
use protocol::names::ProcessName;
use protocol::run_files::RunFile;
use std::path::{Path, PathBuf};

/// The first line of every module checkpoint.
const MAGIC: &[u8] = b"yamor module learner checkpoint v1\n";

/// Saving or loading a module checkpoint failed; names the file.
#[derive(Debug, thiserror::Error)]
pub enum ModuleCheckpointError {
    #[error("cannot write the module checkpoint {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot read the module checkpoint {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{} is not a module learner checkpoint of this version", path.display())]
    Format { path: PathBuf },
    #[error("the module checkpoint {} is corrupt: {message}", path.display())]
    Corrupt { path: PathBuf, message: String },
}

/// Module `me`'s checkpoint in the run directory `dir`.
pub fn path(dir: &Path, me: ModuleIndex) -> PathBuf {
    RunFile::ModuleCheckpoints
        .path(dir)
        .join(format!("{}.checkpoint", ProcessName::Module(me)))
}

/// Saves module `me`'s learner in `dir`.
pub fn save(
    dir: &Path,
    me: ModuleIndex,
    learner: &ModuleLearner,
) -> Result<(), ModuleCheckpointError> {
    let path = path(dir, me);
    let bytes = postcard::to_extend(learner, MAGIC.to_vec()).map_err(|e| {
        ModuleCheckpointError::Corrupt {
            path: path.clone(),
            message: format!("cannot encode: {e}"),
        }
    })?;
    let write = |source| ModuleCheckpointError::Write {
        path: path.clone(),
        source,
    };
    std::fs::create_dir_all(RunFile::ModuleCheckpoints.path(dir)).map_err(write)?;
    protocol::atomic::write_whole(&path, &bytes).map_err(write)
}

/// Loads module `me`'s learner from `dir`, if it saved one.
pub fn load(dir: &Path, me: ModuleIndex) -> Result<Option<ModuleLearner>, ModuleCheckpointError> {
    let path = path(dir, me);
    let bytes = match std::fs::read(&path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(ModuleCheckpointError::Read { path, source }),
    };
    let Some(body) = bytes.strip_prefix(MAGIC) else {
        return Err(ModuleCheckpointError::Format { path });
    };
    postcard::from_bytes(body)
        .map(Some)
        .map_err(|e| ModuleCheckpointError::Corrupt {
            path,
            message: e.to_string(),
        })
}
