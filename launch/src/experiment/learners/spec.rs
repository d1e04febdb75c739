//! The learners file: Table II's rows on some robots for every learner, the same budget each.
//!
//! ```toml
//! seeds = 10                           # runs per robot, learner and row: seeds 1..=seeds
//! minutes = 60.0                       # simulated minutes per run at most (every learner's budget)
//! rows = ["random", "evolved", "failure"]   # Table II's rows to run
//! learners = ["powell", "cmaes", "spsa", "distributed"]   # compared (Powell first: the reference)
//! fail_at = 4.0                        # the failure row: the robot's `fail` module dies then, s
//! policy = "hold"                      # its servo holds the joint, or "limp"
//! executor = "local"                   # or "slurm" (docs/cluster.md)
//! [[robot]]                            # one or more robots
//! name = "eleven"                      # its directory name under the output
//! robot = "../robots/eleven.toml"      # relative to this file; its gait is the "evolved gait"
//! fail = "shoulder"                    # the first module of a limb
//! [cmaes]                              # optional: CMA-ES's settings ([optimizer.cmaes])
//! population = 8
//! [spsa]                               # optional: SPSA's settings ([optimizer.spsa])
//! gain = 2.0
//! [distributed]                        # optional: the modules' learners' ([optimizer.distributed])
//! step = 0.1
//! ```

use super::LearnersError;
use crate::executor::{ExecutorKind, SlurmOptions};
use crate::experiment::table2::{Row, Table2, Table2File};
use protocol::Robot;
use protocol::fault::DeadServo;
use protocol::scenario::{
    CmaesSettings, DistributedSettings, LearnerKind, LearnerSpec, SpsaSettings,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A robot of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Its name in directories and tables.
    pub name: String,
    /// The robot file, relative to the learners file.
    pub robot: PathBuf,
    /// The module that dies in the failure row.
    pub fail: String,
}

/// A learners file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnersFile {
    /// Runs per robot, learner and row: seeds 1 to `seeds`.
    #[serde(default = "default_seeds")]
    pub seeds: u64,
    /// Simulated minutes per run at most.
    #[serde(default = "default_minutes")]
    pub minutes: f64,
    /// Table II's rows to run.
    #[serde(default = "default_rows")]
    pub rows: Vec<Row>,
    /// The learners compared.
    #[serde(default = "default_learners")]
    pub learners: Vec<LearnerKind>,
    /// When the failure row's module dies, simulated s.
    #[serde(default = "default_fail_at")]
    pub fail_at: f64,
    /// What its servo does then.
    #[serde(default)]
    pub policy: DeadServo,
    /// The robots.
    #[serde(rename = "robot")]
    pub robots: Vec<RobotSpec>,
    /// CMA-ES's settings (absent: the defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cmaes: Option<CmaesSettings>,
    /// SPSA's settings (absent: the defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spsa: Option<SpsaSettings>,
    /// The distributed learner's settings (absent: the defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distributed: Option<DistributedSettings>,
    /// Where the runs are executed (`--executor` overrides it); not part of the comparison.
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

fn default_rows() -> Vec<Row> {
    Row::ALL.to_vec()
}

fn default_learners() -> Vec<LearnerKind> {
    vec![LearnerKind::Powell, LearnerKind::Cmaes, LearnerKind::Spsa]
}

fn default_fail_at() -> f64 {
    4.0
}

/// One cell of the comparison: a robot and a learner, its Table II.
#[derive(Debug, Clone)]
pub struct Cell {
    /// The robot's name.
    pub robot: String,
    /// The learner.
    pub learner: LearnerKind,
    /// Its directory name under the output: "<robot>-<learner>".
    pub name: String,
    /// Table II with this learner on this robot.
    pub table: Table2,
}

/// A validated learners file and its cells.
#[derive(Debug, Clone)]
pub struct Learners {
    /// The file, with any command-line overrides.
    pub file: LearnersFile,
    /// Where it was read from.
    pub path: PathBuf,
    /// Every cell: robot by robot, learner by learner.
    pub cells: Vec<Cell>,
}

impl Learners {
    /// Reads and validates a learners file and its robots.
    pub fn load(path: &Path) -> Result<Learners, LearnersError> {
        let text = std::fs::read_to_string(path).map_err(|e| LearnersError::Read {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let file: LearnersFile = toml::from_str(&text).map_err(|e| LearnersError::Syntax {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Learners::new(file, path)
    }

    /// Validates `file`, read from `path` (its robots are relative to it).
    pub fn new(file: LearnersFile, path: &Path) -> Result<Learners, LearnersError> {
        let field = |field: &str, problem: String| LearnersError::Field {
            file: path.to_path_buf(),
            field: field.to_string(),
            problem,
        };
        once_each("rows", &file.rows, |r| r.name()).map_err(|p| field("rows", p))?;
        once_each("learners", &file.learners, |l| l.name()).map_err(|p| field("learners", p))?;
        let names: Vec<&str> = file.robots.iter().map(|r| r.name.as_str()).collect();
        once_each("robot", &names, |n| n).map_err(|p| field("robot.name", p))?;
        if let Some(r) = file.robots.iter().find(|r| {
            r.name.is_empty()
                || !r
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        }) {
            return Err(field(
                "robot.name",
                format!(
                    "'{}' is not a directory name (letters, digits, - and _)",
                    r.name
                ),
            ));
        }
        if let Some(slurm) = &file.slurm {
            slurm.validate().map_err(|source| LearnersError::Executor {
                file: path.to_path_buf(),
                source,
            })?;
        }
        let folder = path.parent().unwrap_or(Path::new("."));
        let mut cells = Vec::new();
        for spec in &file.robots {
            let robot_path = folder.join(&spec.robot);
            let robot =
                Robot::load(&robot_path).map_err(|e| field("robot.robot", e.to_string()))?;
            for &learner in &file.learners {
                let learner_spec = LearnerSpec {
                    learner,
                    cmaes: (learner == LearnerKind::Cmaes)
                        .then_some(file.cmaes)
                        .flatten(),
                    spsa: (learner == LearnerKind::Spsa)
                        .then_some(file.spsa)
                        .flatten(),
                    distributed: (learner == LearnerKind::Distributed)
                        .then_some(file.distributed)
                        .flatten(),
                };
                learner_spec
                    .validate()
                    .map_err(|(name, problem)| field(&settings_field(name), problem))?;
                let table = Table2File {
                    robot: robot_path.clone(),
                    seeds: file.seeds,
                    minutes: file.minutes,
                    fail: spec.fail.clone(),
                    fail_at: file.fail_at,
                    policy: file.policy,
                    trajectory_window: 40.0,
                    keep_telemetry: false,
                    world: None,
                    firmware: None,
                    learner: Some(learner_spec),
                    executor: None,
                    slurm: None,
                };
                let table = Table2::new(table, path, robot_path.clone(), robot.clone())
                    .map_err(LearnersError::Table2)?;
                cells.push(Cell {
                    robot: spec.name.clone(),
                    learner,
                    name: format!("{}-{}", spec.name, learner.name()),
                    table,
                });
            }
        }
        Ok(Learners {
            file,
            path: path.to_path_buf(),
            cells,
        })
    }

    /// The comparison with `seeds` and `minutes` replaced where given, validated again.
    pub fn with(self, seeds: Option<u64>, minutes: Option<f64>) -> Result<Learners, LearnersError> {
        let file = LearnersFile {
            seeds: seeds.unwrap_or(self.file.seeds),
            minutes: minutes.unwrap_or(self.file.minutes),
            ..self.file
        };
        Learners::new(file, &self.path)
    }
}

/// The learners file's name of a scenario's learner setting: `optimizer.cmaes.sigma` is
/// `cmaes.sigma` here, `optimizer.learner` is `learners`.
fn settings_field(scenario_field: &str) -> String {
    match scenario_field {
        "optimizer.learner" => "learners".into(),
        other => other.trim_start_matches("optimizer.").to_string(),
    }
}

/// Refuses an empty list and a value given twice.
fn once_each<T: PartialEq>(what: &str, values: &[T], name: fn(&T) -> &str) -> Result<(), String> {
    if values.is_empty() {
        return Err(format!("needs at least one {what}"));
    }
    match (1..values.len()).find(|&i| values[..i].contains(&values[i])) {
        Some(i) => Err(format!("'{}' is given twice", name(&values[i]))),
        None => Ok(()),
    }
}
