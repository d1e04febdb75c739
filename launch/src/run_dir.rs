//! The run directory: everything a run leaves behind.
//!
//! ```text
//! DIR/run.toml        what was run (command, robot file, seed, duration)
//! DIR/robot.toml      the resolved robot (the phenotype, mirrors expanded), loadable by yamor sim
//! DIR/telemetry.csv   one row per tick, flushed as it is written
//! DIR/summary.toml    mean speeds and timing, written at the end
//! ```

use protocol::Robot;
use serde::{Deserialize, Serialize};
use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// A run directory could not be made or written.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    #[error("run directory {0} already holds a run (telemetry.csv); choose another --out")]
    AlreadyUsed(PathBuf),
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot encode {path}: {message}")]
    Encode { path: PathBuf, message: String },
}

/// What was run, as written to `run.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunInfo {
    /// The yamor command (`sim`).
    pub command: String,
    /// The robot file as given.
    pub robot_file: PathBuf,
    /// Seed of the oscillators' initial states.
    pub seed: u64,
    /// Simulated duration asked for, s.
    pub duration: f64,
}

/// What a run measured, as written to `summary.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// The robot's name.
    pub robot: String,
    /// Seed of the oscillators' initial states.
    pub seed: u64,
    /// Ticks run.
    pub ticks: u64,
    /// Simulated time, s.
    pub duration: f64,
    /// Root displacement along the world x axis (the robot's initial heading) over the run,
    /// divided by its duration, m/s.
    pub mean_forward_speed: f64,
    /// The same over the second half of the run, after the CPG has locked, m/s.
    pub settled_forward_speed: f64,
    /// Distance between the root's start and end points in the ground plane over the duration,
    /// m/s (the paper's fitness measure, over the whole run).
    pub ground_speed: f64,
    /// Root position in the ground plane at the start, m.
    pub start: [f64; 2],
    /// Root position in the ground plane at the end, m.
    pub end: [f64; 2],
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// Simulated seconds per wall-clock second.
    pub speed_up: f64,
}

/// A run directory being written.
#[derive(Debug, Clone)]
pub struct RunDir {
    path: PathBuf,
}

impl RunDir {
    /// Creates the directory (and parents). Refuses one that already holds a run, so nothing
    /// recorded is overwritten.
    pub fn create(path: &Path) -> Result<RunDir, RunDirError> {
        if path.join("telemetry.csv").exists() {
            return Err(RunDirError::AlreadyUsed(path.to_path_buf()));
        }
        fs::create_dir_all(path).map_err(|source| RunDirError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(RunDir {
            path: path.to_path_buf(),
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes `run.toml`.
    pub fn write_info(&self, info: &RunInfo) -> Result<(), RunDirError> {
        self.write_toml("run.toml", info)
    }

    /// Writes the resolved robot to `robot.toml`.
    pub fn write_robot(&self, robot: &Robot) -> Result<(), RunDirError> {
        self.write_toml("robot.toml", &robot.to_explicit_file())
    }

    /// Writes `summary.toml`.
    pub fn write_summary(&self, summary: &Summary) -> Result<(), RunDirError> {
        self.write_toml("summary.toml", summary)
    }

    /// Opens `telemetry.csv` for writing.
    pub fn telemetry_file(&self) -> Result<BufWriter<File>, RunDirError> {
        let path = self.path.join("telemetry.csv");
        let file = File::create(&path).map_err(|source| RunDirError::Io { path, source })?;
        Ok(BufWriter::new(file))
    }

    fn write_toml<T: Serialize>(&self, name: &str, value: &T) -> Result<(), RunDirError> {
        let path = self.path.join(name);
        let text = toml::to_string_pretty(value).map_err(|e| RunDirError::Encode {
            path: path.clone(),
            message: e.to_string(),
        })?;
        fs::write(&path, text).map_err(|source| RunDirError::Io { path, source })
    }
}

/// Reads a run's `summary.toml`.
pub fn read_summary(dir: &Path) -> Result<Summary, String> {
    let path = dir.join("summary.toml");
    let text = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}
