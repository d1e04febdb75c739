//! The run directory: everything a run leaves behind.
//!
//! ```text
//! DIR/run.toml        what was run (command, robot file, seed, duration) and how it ended
//!                     (status = running | completed | failed, with its reason | interrupted)
//! DIR/robot.toml      the robot file as loaded (mirror sections kept), loadable by yamor sim
//! DIR/scenario.toml   the resolved scenario (robot = robot.toml), what the processes load
//! DIR/world.toml      every physical parameter in force (the scenario's [world], defaults filled)
//! DIR/clocks.toml     every module's clock (rate error, ppm; start offset, s), as drawn
//! DIR/world.csv       the world changes, each at the tick it was applied (only if any)
//! DIR/telemetry.csv   one row per tick, flushed as it is written
//! DIR/poses.csv       every module part's world pose at the scenario's pose_rate (25 Hz)
//! DIR/summary.toml    mean speeds and timing, written at the end
//! ```

use protocol::Robot;
use protocol::run_files::{RecordError, RunFile};
use protocol::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::fs;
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

/// Every module's clock in force, as written to `clocks.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClocksRecord {
    /// One entry per module, in module order.
    pub module: Vec<ClockRecord>,
}

/// One module's clock in `clocks.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClockRecord {
    /// The module's id.
    pub id: String,
    /// Rate error, ppm.
    pub ppm: f64,
    /// What its clock reads at true time 0, s.
    pub offset: f64,
}

impl ClocksRecord {
    /// The clocks of `scenario`'s modules.
    pub fn of(scenario: &Scenario) -> ClocksRecord {
        ClocksRecord {
            module: scenario
                .robot
                .modules
                .iter()
                .enumerate()
                .map(|(i, m)| {
                    let clock = scenario.clocks.clock(i);
                    ClockRecord {
                        id: m.id.clone(),
                        ppm: clock.rate,
                        offset: clock.offset,
                    }
                })
                .collect(),
        }
    }
}

/// What was run, as written to `run.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunInfo {
    /// The yamor command (`sim` or `run`).
    pub command: String,
    /// The scenario file as given, if the run came from one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario_file: Option<PathBuf>,
    /// The robot file as given.
    pub robot_file: PathBuf,
    /// Seed of the oscillators' initial states.
    pub seed: u64,
    /// Simulated duration asked for, s.
    pub duration: f64,
    /// Multi-process runs: the run id every bus message carries.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run_id: Option<u64>,
    /// Multi-process runs: the run's iceoryx2 prefix (removed at the end of the run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bus_prefix: Option<String>,
    /// Multi-process runs: the run's iceoryx2 root folder (removed at the end of the run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bus_root: Option<PathBuf>,
    /// How the run ended: `running` while it goes on (and if it never got to say), then
    /// `completed`, `failed` (with `reason`) or `interrupted`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub status: Option<RunStatus>,
    /// Why the run failed, one sentence.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// How a run ended, as `run.toml` says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// Still going, or ended without saying (the supervisor was killed).
    Running,
    /// Ran to its end.
    Completed,
    /// Stopped by an error (`reason` says which).
    Failed,
    /// Stopped by Ctrl-C or a signal.
    Interrupted,
}

/// Bytes kept free for the end of the run: `RunDir::create` writes a file this large, and
/// `RunDir::finish` deletes it before writing the final `run.toml`, so that even on a full disk
/// the run directory can say how the run ended.
const RESERVE_BYTES: usize = 16 * 1024;

/// The reserve file's name.
const RESERVE: &str = ".reserve";

/// Reads a run directory's `run.toml`.
pub fn read_info(dir: &Path) -> Result<RunInfo, RecordError> {
    RunFile::Run.read_toml(dir)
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
        if RunFile::Telemetry.path(path).exists() {
            return Err(RunDirError::AlreadyUsed(path.to_path_buf()));
        }
        fs::create_dir_all(path).map_err(|source| RunDirError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let reserve = path.join(RESERVE);
        fs::write(&reserve, vec![0u8; RESERVE_BYTES]).map_err(|source| RunDirError::Io {
            path: reserve,
            source,
        })?;
        Ok(RunDir {
            path: path.to_path_buf(),
        })
    }

    /// Writes `run.toml` again with the run's end: `info` with `status` and, for a failure, its
    /// `reason`. Frees the space reserved at the start first, so that this works on a full disk.
    pub fn finish(
        &self,
        info: &RunInfo,
        status: RunStatus,
        reason: Option<String>,
    ) -> Result<(), RunDirError> {
        let _ = fs::remove_file(self.path.join(RESERVE));
        self.write_info(&RunInfo {
            status: Some(status),
            reason,
            ..info.clone()
        })
    }

    /// Runs `body` as the run `info` describes: `run.toml` says `running` before it starts and
    /// how it ended after (`completed`, `interrupted` if `interrupted` says so of the result, or
    /// `failed` with the error). The run's own error wins over one writing the end.
    pub fn record_run<T, E>(
        &self,
        info: &RunInfo,
        body: impl FnOnce() -> Result<T, E>,
        interrupted: impl FnOnce(&T) -> bool,
    ) -> Result<T, E>
    where
        E: From<RunDirError> + std::fmt::Display,
    {
        self.write_info(&RunInfo {
            status: Some(RunStatus::Running),
            reason: None,
            ..info.clone()
        })?;
        let result = body();
        let ended = match &result {
            Ok(done) if interrupted(done) => self.finish(info, RunStatus::Interrupted, None),
            Ok(_) => self.finish(info, RunStatus::Completed, None),
            Err(e) => self.finish(info, RunStatus::Failed, Some(e.to_string())),
        };
        match (result, ended) {
            (Err(e), _) => Err(e),
            (Ok(_), Err(e)) => Err(e.into()),
            (Ok(done), Ok(())) => Ok(done),
        }
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes `run.toml`.
    pub fn write_info(&self, info: &RunInfo) -> Result<(), RunDirError> {
        self.write_toml(RunFile::Run, info)
    }

    /// Writes the robot to `robot.toml`, as its file was loaded.
    pub fn write_robot(&self, robot: &Robot) -> Result<(), RunDirError> {
        // The genotype as loaded (with its mirror sections), not the expanded phenotype: it
        // resolves to the same modules, and the symmetric mapping stays known to every process
        // (the master of `yamor run` shares the mirrored limbs' parameters as `yamor optimize`
        // does).
        self.write_toml(RunFile::Robot, &robot.genotype)
    }

    /// Writes the resolved scenario to `scenario.toml`, its robot being `robot.toml` beside it:
    /// what every process of a multi-process run loads.
    /// The resolved scenario always has a `[firmware]` section: the parent-state policy in force.
    /// Also writes `world.toml`: every physical parameter in force, defaults included, and the
    /// changes during the run; and `clocks.toml`: every module's clock as drawn.
    pub fn write_scenario(&self, scenario: &Scenario) -> Result<(), RunDirError> {
        self.write_toml(
            RunFile::Scenario,
            &scenario.resolved_file(Path::new(RunFile::Robot.name())),
        )?;
        let world = scenario.world();
        let config = physics_server::WorldConfig::from_section(&world);
        self.write_toml(RunFile::World, &config.to_section(&world.changes))?;
        self.write_toml(RunFile::Clocks, &ClocksRecord::of(scenario))
    }

    fn write_toml<T: Serialize>(&self, file: RunFile, value: &T) -> Result<(), RunDirError> {
        let path = file.path(&self.path);
        let text = toml::to_string_pretty(value).map_err(|e| RunDirError::Encode {
            path: path.clone(),
            message: e.to_string(),
        })?;
        protocol::atomic::write_whole(&path, text.as_bytes())
            .map_err(|source| RunDirError::Io { path, source })
    }
}
