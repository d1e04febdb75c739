//! The optimising master's checkpoint: its whole state, saved in the run directory after every
//! evaluation, so that a master started again on the same run directory resumes where it was.
//!
//! The file is `master.checkpoint`: a short text line naming the format, then the postcard
//! encoding of the state. It is written to a temporary file and renamed over the old one, so a
//! master killed while saving leaves the previous checkpoint whole.

use crate::OptimizingMaster;
use protocol::Robot;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The checkpoint's file name in the run directory.
pub const CHECKPOINT_FILE: &str = protocol::run_files::RunFile::MasterCheckpoint.name();

/// The first line of every checkpoint: names the format and its version.
const MAGIC: &[u8] = b"yamor master checkpoint v2\n";

/// Saving or loading a checkpoint failed.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("cannot read the checkpoint {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write the checkpoint {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a master checkpoint of this version (its first line is not '{}')",
        String::from_utf8_lossy(MAGIC).trim_end())]
    Format { path: PathBuf },
    #[error("the checkpoint {path} is corrupt: {message}")]
    Corrupt { path: PathBuf, message: String },
    #[error(
        "the checkpoint {path} belongs to robot '{found}' with {found_modules} modules, not to \
         '{expected}' with {expected_modules}"
    )]
    OtherRobot {
        path: PathBuf,
        found: String,
        found_modules: usize,
        expected: String,
        expected_modules: usize,
    },
}

#[derive(Serialize, Deserialize)]
struct Saved {
    robot: String,
    modules: usize,
    master: OptimizingMaster,
}

#[derive(Serialize)]
struct SavedRef<'a> {
    robot: &'a str,
    modules: usize,
    master: &'a OptimizingMaster,
}

/// Saves `master`, which optimises `robot`, in `dir`.
pub fn save(dir: &Path, robot: &Robot, master: &OptimizingMaster) -> Result<(), CheckpointError> {
    let path = dir.join(CHECKPOINT_FILE);
    let saved = SavedRef {
        robot: &robot.name,
        modules: robot.len(),
        master,
    };
    let mut bytes = MAGIC.to_vec();
    bytes = postcard::to_extend(&saved, bytes).map_err(|e| CheckpointError::Corrupt {
        path: path.clone(),
        message: format!("cannot encode: {e}"),
    })?;
    let temporary = dir.join(format!("{CHECKPOINT_FILE}.tmp"));
    let write = |source| CheckpointError::Write {
        path: path.clone(),
        source,
    };
    std::fs::write(&temporary, &bytes).map_err(write)?;
    std::fs::rename(&temporary, &path).map_err(write)
}

/// Loads the checkpoint in `dir`, if there is one, checking that it is `robot`'s.
pub fn load(dir: &Path, robot: &Robot) -> Result<Option<OptimizingMaster>, CheckpointError> {
    let path = dir.join(CHECKPOINT_FILE);
    let bytes = match std::fs::read(&path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(CheckpointError::Read { path, source }),
    };
    let Some(body) = bytes.strip_prefix(MAGIC) else {
        return Err(CheckpointError::Format { path });
    };
    let saved: Saved = postcard::from_bytes(body).map_err(|e| CheckpointError::Corrupt {
        path: path.clone(),
        message: e.to_string(),
    })?;
    if saved.robot != robot.name || saved.modules != robot.len() {
        return Err(CheckpointError::OtherRobot {
            path,
            found: saved.robot,
            found_modules: saved.modules,
            expected: robot.name.clone(),
            expected_modules: robot.len(),
        });
    }
    Ok(Some(saved.master))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MasterLogic;
    use protocol::scenario::Scenario;

    fn scenario() -> Scenario {
        let robot =
            Robot::from_toml(include_str!("../../robots/snake.toml"), None).expect("library robot");
        let mut scenario =
            Scenario::for_robot(robot, "snake.toml".into(), 60.0, 3).expect("valid scenario");
        scenario.file.optimizer = Some(protocol::scenario::OptimizerSpec {
            start: protocol::scenario::OptimizerStart::Random,
            symmetric: true,
            stop_when_converged: true,
            ..Default::default()
        });
        scenario
    }

    fn master(scenario: &Scenario) -> OptimizingMaster {
        match crate::setup::optimizing_master(scenario).expect("optimising master") {
            MasterLogic::Optimizing(m) => *m,
            MasterLogic::Scripted(_) => unreachable!("an [optimizer] section gives an optimiser"),
        }
    }

    #[test]
    fn a_saved_checkpoint_loads_back_equal() {
        let dir = tempfile::tempdir().expect("temporary directory");
        let s = scenario();
        let m = master(&s);
        assert!(
            load(dir.path(), &s.robot)
                .expect("no checkpoint yet")
                .is_none()
        );
        save(dir.path(), &s.robot, &m).expect("saves");
        let back = load(dir.path(), &s.robot)
            .expect("loads")
            .expect("is there");
        assert_eq!(
            postcard::to_allocvec(&back).expect("encodes"),
            postcard::to_allocvec(&m).expect("encodes")
        );
        assert!(!dir.path().join(format!("{CHECKPOINT_FILE}.tmp")).exists());
    }

    #[test]
    fn a_corrupt_or_foreign_checkpoint_is_refused_with_its_path() {
        let dir = tempfile::tempdir().expect("temporary directory");
        let s = scenario();
        let path = dir.path().join(CHECKPOINT_FILE);
        std::fs::write(&path, b"not a checkpoint").expect("writes");
        let e = load(dir.path(), &s.robot).expect_err("refused");
        assert!(matches!(e, CheckpointError::Format { .. }), "{e}");
        assert!(e.to_string().contains(CHECKPOINT_FILE), "{e}");
        let mut truncated = MAGIC.to_vec();
        truncated.extend_from_slice(&[7, 1, 2]);
        std::fs::write(&path, truncated).expect("writes");
        let e = load(dir.path(), &s.robot).expect_err("refused");
        assert!(matches!(e, CheckpointError::Corrupt { .. }), "{e}");
        save(dir.path(), &s.robot, &master(&s)).expect("saves");
        let mut other = s.robot.clone();
        other.name = "other".into();
        let e = load(dir.path(), &other).expect_err("refused");
        assert!(matches!(e, CheckpointError::OtherRobot { .. }), "{e}");
    }
}
