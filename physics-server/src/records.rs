//! The per-tick records of a run directory, written the same way by both runners (`yamor sim`
//! and the physics-server process of `yamor run`): `telemetry.csv` (every tick, see
//! [`TelemetryWriter`]) and `poses.csv` (every part's pose at the scenario's `pose_rate`, see
//! [`PoseWriter`]).

use crate::poses::PoseWriter;
use crate::telemetry::{TelemetryRow, TelemetryWriter};
use protocol::Robot;
use protocol::message::Tick;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The telemetry file's name in a run directory.
pub const TELEMETRY_FILE: &str = "telemetry.csv";
/// The pose file's name in a run directory.
pub const POSES_FILE: &str = "poses.csv";

/// A record file could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct RecordsError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub source: std::io::Error,
}

/// `telemetry.csv` and `poses.csv` of a run directory, being written.
pub struct TickRecords {
    telemetry: TelemetryWriter<File>,
    poses: PoseWriter<File>,
    dir: PathBuf,
}

impl TickRecords {
    /// Creates both files in `dir` with their headers; poses are recorded every
    /// `pose_interval` ticks (`Scenario::pose_interval`).
    pub fn create(dir: &Path, robot: &Robot, pose_interval: Tick) -> Result<Self, RecordsError> {
        let open = |name: &str| {
            let path = dir.join(name);
            File::create(&path).map_err(|source| RecordsError { path, source })
        };
        let error = |name: &str| {
            let path = dir.join(name);
            move |source| RecordsError { path, source }
        };
        let telemetry =
            TelemetryWriter::new(open(TELEMETRY_FILE)?, robot).map_err(error(TELEMETRY_FILE))?;
        let poses =
            PoseWriter::new(open(POSES_FILE)?, robot, pose_interval).map_err(error(POSES_FILE))?;
        Ok(TickRecords {
            telemetry,
            poses,
            dir: dir.to_path_buf(),
        })
    }

    /// Records a finished tick: its telemetry row, and its poses on a pose tick.
    pub fn write(&mut self, row: &TelemetryRow) -> Result<(), RecordsError> {
        self.telemetry
            .write(row)
            .map_err(|source| self.error(TELEMETRY_FILE, source))?;
        self.poses
            .write(row)
            .map_err(|source| self.error(POSES_FILE, source))
    }

    /// Flushes both files.
    pub fn finish(self) -> Result<(), RecordsError> {
        let dir = self.dir;
        self.telemetry.finish().map_err(|source| RecordsError {
            path: dir.join(TELEMETRY_FILE),
            source,
        })?;
        self.poses.finish().map_err(|source| RecordsError {
            path: dir.join(POSES_FILE),
            source,
        })?;
        Ok(())
    }

    fn error(&self, name: &str, source: std::io::Error) -> RecordsError {
        RecordsError {
            path: self.dir.join(name),
            source,
        }
    }
}
