//! The per-tick records of a run directory, written the same way by both runners (`yamor sim`
//! and the physics-server process of `yamor run`): `telemetry.csv` (every tick, see
//! [`TelemetryWriter`]) and `poses.csv` (every part's pose at the scenario's `pose_rate`, see
//! [`PoseWriter`]).

use crate::poses::PoseWriter;
use crate::telemetry::{TelemetryRow, TelemetryWriter};
use protocol::Robot;
use protocol::message::Tick;
use protocol::run_files::RunFile;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The telemetry file's name in a run directory.
pub const TELEMETRY_FILE: &str = RunFile::Telemetry.name();
/// The pose file's name in a run directory.
pub const POSES_FILE: &str = RunFile::Poses.name();
/// The world changes' file in a run directory: `tick,t,field,value`, one row per field a
/// `[[world.change]]` set (`friction`, `gravity`, `terrain.slope`, `terrain.slope_direction`),
/// written when the change is applied (absent when none was).
pub const WORLD_FILE: &str = RunFile::WorldChanges.name();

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
    /// `world.csv`, opened at the first world change.
    world: Option<File>,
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
            world: None,
            dir: dir.to_path_buf(),
        })
    }

    /// Records a finished tick: its telemetry row, its poses on a pose tick, and the world
    /// changes applied at its start.
    pub fn write(&mut self, row: &TelemetryRow) -> Result<(), RecordsError> {
        if !row.world_changes.is_empty() {
            self.write_world_changes(row)
                .map_err(|source| self.error(WORLD_FILE, source))?;
        }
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

    /// Appends a tick's world changes to `world.csv` (created with its header at the first), each
    /// row written whole and at once.
    fn write_world_changes(&mut self, row: &TelemetryRow) -> std::io::Result<()> {
        use std::io::Write;
        if self.world.is_none() {
            let mut file = File::create(self.dir.join(WORLD_FILE))?;
            file.write_all(b"tick,t,field,value\n")?;
            self.world = Some(file);
        }
        let Some(file) = self.world.as_mut() else {
            return Ok(());
        };
        let mut text = String::new();
        for change in &row.world_changes {
            let fields = [
                ("friction", change.friction),
                ("gravity", change.gravity),
                ("terrain.slope", change.slope),
                ("terrain.slope_direction", change.slope_direction),
            ];
            for (field, value) in fields {
                if let Some(value) = value {
                    text.push_str(&format!("{},{},{field},{value}\n", row.tick, row.time));
                }
            }
        }
        file.write_all(text.as_bytes())
    }

    fn error(&self, name: &str, source: std::io::Error) -> RecordsError {
        RecordsError {
            path: self.dir.join(name),
            source,
        }
    }
}
