//! The table2 file: the robot, how many seeds, how long, and which module fails.
//!
//! ```toml
//! robot = "../robots/eleven.toml"  # relative to this file; its gait is the "evolved gait"
//! seeds = 10                       # runs per row, seeds 1..=seeds (the paper: 10)
//! minutes = 60.0                   # simulated minutes per run at most; a run ends when Powell stops
//! fail = "shoulder"                # the failure row: this module dies ...
//! fail_at = 4.0                    # ... at this simulated time, s
//! policy = "hold"                  # its servo holds the joint (the paper's "set rigid") or "limp"
//! trajectory_window = 40.0         # Fig. 4 shows the CPG over the first this many s
//! keep_telemetry = false           # keep telemetry.csv and poses.csv of every run, not the first's
//! [world]                          # optional: the world of every run, as in a scenario
//! friction = 0.8
//! [firmware]                       # optional: the firmware of every run (absent: hold, the paper's)
//! parent_state = "extrapolate-synced"
//! executor = "local"               # or "slurm": every run a Slurm array task (docs/cluster.md)
//! [slurm]                          # optional: partition, account, time_limit, cpus_per_task, ...
//! partition = "main"
//! ```

use super::Table2Error;
use crate::executor::{ExecutorKind, SlurmOptions};
use protocol::Robot;
use protocol::fault::{DeadServo, FaultsSpec, KillSpec};
use protocol::scenario::{MAX_DURATION, OptimizerSpec, OptimizerStart, Scenario};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The three rows of the paper's Table II.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Row {
    /// Online optimisation from randomly initialised CPGs.
    Random,
    /// From the robot file's gait (the paper's gait evolved by the GA).
    Evolved,
    /// From the robot file's gait, the first module of a limb failed.
    Failure,
}

impl Row {
    /// The rows in the paper's order.
    pub const ALL: [Row; 3] = [Row::Random, Row::Evolved, Row::Failure];

    /// Its name in files and directories.
    pub fn name(self) -> &'static str {
        match self {
            Row::Random => "random",
            Row::Evolved => "evolved",
            Row::Failure => "failure",
        }
    }

    /// Its title in the paper's Table II.
    pub fn title(self) -> &'static str {
        match self {
            Row::Random => "Random",
            Row::Evolved => "Evolved gait",
            Row::Failure => "Evolved gait w/ failure",
        }
    }
}

/// A table2 file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table2File {
    /// The robot file, relative to the table2 file.
    pub robot: PathBuf,
    /// Runs per row: seeds 1 to `seeds`.
    #[serde(default = "default_seeds")]
    pub seeds: u64,
    /// Simulated minutes per run at most.
    #[serde(default = "default_minutes")]
    pub minutes: f64,
    /// The module that dies in the failure row.
    pub fail: String,
    /// When it dies, simulated s.
    #[serde(default = "default_fail_at")]
    pub fail_at: f64,
    /// What its servo does then.
    #[serde(default)]
    pub policy: DeadServo,
    /// Fig. 4 shows the CPG over the first this many simulated s of a run.
    #[serde(default = "default_window")]
    pub trajectory_window: f64,
    /// Keep every run's `telemetry.csv` and `poses.csv` (about 80 kB per simulated second);
    /// otherwise only the first seed of each row keeps them.
    #[serde(default)]
    pub keep_telemetry: bool,
    /// The physical world of every run, as a scenario's `[world]` section (absent: the
    /// defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<protocol::scenario::WorldSection>,
    /// The firmware of every run, as a scenario's `[firmware]` section (absent: `hold`, the
    /// paper's; `extrapolate-synced` gives the table as measured before the policies existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub firmware: Option<protocol::scenario::FirmwareSection>,
    /// The online learner of every run and its settings (absent: Powell's method, the paper's;
    /// `yamor experiment learners` sets it per cell).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learner: Option<protocol::scenario::LearnerSpec>,
    /// Where the runs are executed (`--executor` overrides it); not part of the table as run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub executor: Option<ExecutorKind>,
    /// The Slurm executor's options (docs/cluster.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm: Option<SlurmOptions>,
}

fn default_seeds() -> u64 {
    10
}

fn default_minutes() -> f64 {
    60.0
}

fn default_fail_at() -> f64 {
    4.0
}

fn default_window() -> f64 {
    40.0
}

/// Most runs per row.
pub const MAX_SEEDS: u64 = 1000;

/// A validated table2 file and its robot.
#[derive(Debug, Clone)]
pub struct Table2 {
    /// The file, with any command-line overrides.
    pub file: Table2File,
    /// Where it was read from.
    pub path: PathBuf,
    /// Where the robot was loaded from.
    pub robot_path: PathBuf,
    /// The robot as loaded (mirrors kept, so the master optimises the shared parameters).
    pub robot: Robot,
}

impl Table2 {
    /// Reads and validates a table2 file and its robot.
    pub fn load(path: &Path) -> Result<Table2, Table2Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Table2Error::Read {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let file: Table2File = toml::from_str(&text).map_err(|e| Table2Error::Syntax {
            file: path.to_path_buf(),
            message: protocol::quote::toml_error(&e, &text),
        })?;
        let folder = path.parent().unwrap_or(Path::new("."));
        let robot_path = folder.join(&file.robot);
        let robot = Robot::load(&robot_path)?;
        Table2::new(file, path, robot_path, robot)
    }

    /// Validates `file` for an already loaded robot.
    pub fn new(
        file: Table2File,
        path: &Path,
        robot_path: PathBuf,
        robot: Robot,
    ) -> Result<Table2, Table2Error> {
        let field = |field: &'static str, problem: String| Table2Error::Field {
            file: path.to_path_buf(),
            field,
            problem,
        };
        if !(1..=MAX_SEEDS).contains(&file.seeds) {
            return Err(field(
                "seeds",
                format!("{} is not in [1, {MAX_SEEDS}]", file.seeds),
            ));
        }
        let seconds = file.minutes * 60.0;
        if !(seconds.is_finite() && seconds > 0.0 && seconds <= MAX_DURATION) {
            return Err(field(
                "minutes",
                format!("{} is not in (0, {}]", file.minutes, MAX_DURATION / 60.0),
            ));
        }
        let Some(failed) = robot.index_of(&file.fail) else {
            return Err(field(
                "fail",
                format!(
                    "robot '{}' has no module {}",
                    robot.name,
                    protocol::quote::name(&file.fail)
                ),
            ));
        };
        let module = &robot.modules[failed];
        if module.parent().is_none() || !module.has_oscillator() {
            return Err(field(
                "fail",
                format!(
                    "'{}' must be an oscillating module with a parent (the first of a limb)",
                    file.fail
                ),
            ));
        }
        if !(file.fail_at.is_finite() && file.fail_at > 0.0 && file.fail_at < seconds) {
            return Err(field(
                "fail_at",
                format!("{} s is not within the run (0, {seconds})", file.fail_at),
            ));
        }
        if !(file.trajectory_window.is_finite() && file.trajectory_window > 0.0) {
            return Err(field(
                "trajectory_window",
                format!("{} s is not positive", file.trajectory_window),
            ));
        }
        if let Some(slurm) = &file.slurm {
            slurm.validate().map_err(|source| Table2Error::Executor {
                file: path.to_path_buf(),
                source,
            })?;
        }
        let table = Table2 {
            file,
            path: path.to_path_buf(),
            robot_path,
            robot,
        };
        // Every row's scenario must be valid before any run starts.
        for row in Row::ALL {
            table.scenario(row, 1)?;
        }
        Ok(table)
    }

    /// The table with `seeds` and `minutes` replaced where given, validated again.
    pub fn with(self, seeds: Option<u64>, minutes: Option<f64>) -> Result<Table2, Table2Error> {
        let file = Table2File {
            seeds: seeds.unwrap_or(self.file.seeds),
            minutes: minutes.unwrap_or(self.file.minutes),
            ..self.file
        };
        Table2::new(file, &self.path, self.robot_path, self.robot)
    }

    /// The table under `engine` (`--engine`) where given, over its `[world] engine`.
    pub fn with_engine(
        self,
        engine: Option<physics_server::EngineKind>,
    ) -> Result<Table2, Table2Error> {
        let Some(engine) = engine else {
            return Ok(self);
        };
        let mut file = self.file;
        file.world.get_or_insert_default().engine = Some(engine);
        Table2::new(file, &self.path, self.robot_path, self.robot)
    }

    /// The seeds of every row.
    pub fn seeds(&self) -> impl Iterator<Item = u64> {
        1..=self.file.seeds
    }

    /// The scenario of `row` with `seed`: online optimisation until Powell stops or the time
    /// is up, on the symmetric parameter vector; the failure row kills `fail` at `fail_at`.
    pub fn scenario(&self, row: Row, seed: u64) -> Result<Scenario, Table2Error> {
        let seconds = self.file.minutes * 60.0;
        let base = Scenario::for_robot(self.robot.clone(), self.robot_path.clone(), seconds, seed)
            .map_err(Table2Error::Scenario)?;
        let mut file = base.file;
        file.world = self.file.world.clone();
        file.firmware = self.file.firmware;
        file.optimizer = Some(OptimizerSpec {
            start: match row {
                Row::Random => OptimizerStart::Random,
                Row::Evolved | Row::Failure => OptimizerStart::Robot,
            },
            symmetric: true,
            stop_when_converged: true,
            learner: self.file.learner.unwrap_or_default().learner,
            cmaes: self.file.learner.and_then(|l| l.cmaes),
            spsa: self.file.learner.and_then(|l| l.spsa),
            distributed: self.file.learner.and_then(|l| l.distributed),
        });
        if row == Row::Failure {
            file.faults = Some(FaultsSpec {
                policy: self.file.policy,
                kills: vec![KillSpec {
                    time: self.file.fail_at,
                    module: self.file.fail.clone(),
                    restart: None,
                }],
                ..FaultsSpec::default()
            });
        }
        Scenario::new(
            file,
            self.robot_path.clone(),
            self.robot.clone(),
            &self.path,
        )
        .map_err(Table2Error::Scenario)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::clock::ParentState;

    fn table(extra: &str) -> (tempfile::TempDir, Table2) {
        let dir = tempfile::tempdir().expect("temp dir");
        let robot = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/eleven.toml");
        let path = dir.path().join("t.toml");
        let text = format!(
            "robot = {:?}\nseeds = 1\nminutes = 1.0\nfail = \"shoulder\"\n{extra}",
            robot.display().to_string()
        );
        std::fs::write(&path, text).expect("write");
        let table = Table2::load(&path).expect("valid");
        (dir, table)
    }

    #[test]
    fn every_row_runs_under_the_firmware_section_s_policy_and_hold_without_one() {
        let (_a, synced) = table("[firmware]\nparent_state = \"extrapolate-synced\"\n");
        let (_b, plain) = table("");
        for row in Row::ALL {
            let s = synced.scenario(row, 1).expect("scenario");
            assert_eq!(s.timing().parent_state, ParentState::ExtrapolateSynced);
            let p = plain.scenario(row, 1).expect("scenario");
            assert_eq!(p.timing().parent_state, ParentState::Hold);
        }
    }
}
