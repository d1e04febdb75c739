//! The sensitivity file: Table II's rows over a grid of world parameters.
//!
//! ```toml
//! robot = "../robots/eleven.toml"  # relative to this file; its gait is the "evolved gait"
//! seeds = 2                        # runs per row and cell, seeds 1..=seeds
//! minutes = 10.0                   # simulated minutes per run at most
//! rows = ["random", "failure"]     # Table II's rows to run ("random", "evolved", "failure")
//! fail = "shoulder"                # the failure row: this module dies ...
//! fail_at = 4.0                    # ... at this simulated time, s
//! policy = "hold"                  # its servo holds the joint, or "limp"
//! executor = "local"               # or "slurm": every run a Slurm array task (docs/cluster.md)
//! [world]                          # optional: every cell's world before its axes are set
//! solver = "paper"
//! [[axis]]                         # the grid's columns (x)
//! field = "servo.stall_torque"     # a field of [world], as written there (see WorldField)
//! values = [0.73, 1.1, 1.5, 3.0]
//! [[axis]]                         # optional: the grid's rows (y)
//! field = "friction"
//! values = [0.5, 1.0, 1.5]
//! ```

use super::SensitivityError;
use crate::executor::{ExecutorKind, SlurmOptions};
use crate::experiment::table2::{Row, Table2, Table2File};
use protocol::Robot;
use protocol::fault::DeadServo;
use protocol::scenario::{MAX_DURATION, ServoSection, WorldSection};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A `[world]` field a grid axis can vary: every number of the section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WorldField {
    /// `friction`: Coulomb coefficient.
    Friction,
    /// `gravity`, m/s^2.
    Gravity,
    /// `body_mass_fraction`: the body part's share of the module's mass.
    BodyMassFraction,
    /// `contact_hz`: natural frequency of the ground contacts, Hz.
    ContactHz,
    /// `servo.stall_torque`, N m.
    StallTorque,
    /// `servo.no_load_speed`, rad/s.
    NoLoadSpeed,
    /// `servo.stiffness`, N m/rad.
    Stiffness,
    /// `servo.damping`, N m s/rad.
    Damping,
}

impl WorldField {
    /// Every field, in the order of `[world]`.
    pub const ALL: [WorldField; 8] = [
        WorldField::Friction,
        WorldField::Gravity,
        WorldField::BodyMassFraction,
        WorldField::ContactHz,
        WorldField::StallTorque,
        WorldField::NoLoadSpeed,
        WorldField::Stiffness,
        WorldField::Damping,
    ];

    /// Its path under `[world]`, as an axis names it.
    pub fn path(self) -> &'static str {
        match self {
            WorldField::Friction => "friction",
            WorldField::Gravity => "gravity",
            WorldField::BodyMassFraction => "body_mass_fraction",
            WorldField::ContactHz => "contact_hz",
            WorldField::StallTorque => "servo.stall_torque",
            WorldField::NoLoadSpeed => "servo.no_load_speed",
            WorldField::Stiffness => "servo.stiffness",
            WorldField::Damping => "servo.damping",
        }
    }

    /// Its short name, in directory names and CSV headers.
    pub fn short(self) -> &'static str {
        let path = self.path();
        path.rsplit('.').next().unwrap_or(path)
    }

    /// Its unit ("" for a pure number).
    pub fn unit(self) -> &'static str {
        match self {
            WorldField::Friction | WorldField::BodyMassFraction => "",
            WorldField::Gravity => "m/s²",
            WorldField::ContactHz => "Hz",
            WorldField::StallTorque => "N m",
            WorldField::NoLoadSpeed => "rad/s",
            WorldField::Stiffness => "N m/rad",
            WorldField::Damping => "N m s/rad",
        }
    }

    /// Its axis label: "stall_torque (N m)".
    pub fn label(self) -> String {
        match self.unit() {
            "" => self.short().to_string(),
            unit => format!("{} ({unit})", self.short()),
        }
    }

    /// The field named `path`, if an axis may vary it.
    pub fn parse(path: &str) -> Option<WorldField> {
        let path = path.strip_prefix("world.").unwrap_or(path);
        WorldField::ALL.into_iter().find(|f| f.path() == path)
    }

    /// Its value in `world`, if set.
    pub fn get(self, world: &WorldSection) -> Option<f64> {
        let servo = world.servo.unwrap_or_default();
        match self {
            WorldField::Friction => world.friction,
            WorldField::Gravity => world.gravity,
            WorldField::BodyMassFraction => world.body_mass_fraction,
            WorldField::ContactHz => world.contact_hz,
            WorldField::StallTorque => servo.stall_torque,
            WorldField::NoLoadSpeed => servo.no_load_speed,
            WorldField::Stiffness => servo.stiffness,
            WorldField::Damping => servo.damping,
        }
    }

    /// Sets it to `value` in `world`.
    pub fn set(self, world: &mut WorldSection, value: f64) {
        let servo = world.servo.get_or_insert_with(ServoSection::default);
        match self {
            WorldField::Friction => world.friction = Some(value),
            WorldField::Gravity => world.gravity = Some(value),
            WorldField::BodyMassFraction => world.body_mass_fraction = Some(value),
            WorldField::ContactHz => world.contact_hz = Some(value),
            WorldField::StallTorque => servo.stall_torque = Some(value),
            WorldField::NoLoadSpeed => servo.no_load_speed = Some(value),
            WorldField::Stiffness => servo.stiffness = Some(value),
            WorldField::Damping => servo.damping = Some(value),
        }
        if world.servo == Some(ServoSection::default()) {
            world.servo = None;
        }
    }
}

/// One axis of the grid as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// The `[world]` field it varies, as written there ("friction", "servo.stall_torque").
    pub field: String,
    /// Its values, in the order of the grid.
    pub values: Vec<f64>,
}

/// A sensitivity file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivityFile {
    /// The robot file, relative to the sensitivity file.
    pub robot: PathBuf,
    /// Runs per row and cell: seeds 1 to `seeds`.
    #[serde(default = "default_seeds")]
    pub seeds: u64,
    /// Simulated minutes per run at most.
    #[serde(default = "default_minutes")]
    pub minutes: f64,
    /// The rows of Table II to run in every cell.
    #[serde(default = "default_rows")]
    pub rows: Vec<Row>,
    /// The module that dies in the failure row.
    pub fail: String,
    /// When it dies, simulated s.
    #[serde(default = "default_fail_at")]
    pub fail_at: f64,
    /// What its servo does then.
    #[serde(default)]
    pub policy: DeadServo,
    /// Every cell's world before the axes set their fields (absent: the defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<WorldSection>,
    /// The axes: the first is the grid's columns, the second (optional) its rows.
    #[serde(rename = "axis")]
    pub axes: Vec<AxisSpec>,
    /// Where the runs are executed (`--executor` overrides it); not part of the grid as run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub executor: Option<ExecutorKind>,
    /// The Slurm executor's options (docs/cluster.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm: Option<SlurmOptions>,
}

fn default_seeds() -> u64 {
    2
}

fn default_minutes() -> f64 {
    10.0
}

fn default_rows() -> Vec<Row> {
    vec![Row::Random, Row::Failure]
}

fn default_fail_at() -> f64 {
    4.0
}

/// Most values on one axis.
pub const MAX_VALUES: usize = 32;

/// One axis, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The field it varies.
    pub field: WorldField,
    /// Its values.
    pub values: Vec<f64>,
}

/// One cell of the grid: its value on every axis, its world, and its Table II.
#[derive(Debug, Clone)]
pub struct Cell {
    /// The value on each axis, in the order of the axes.
    pub values: Vec<f64>,
    /// Its index on each axis.
    pub at: Vec<usize>,
    /// Its directory name under the output: "stall_torque-0.73_friction-0.5".
    pub name: String,
    /// Table II under the cell's world (its robot, seeds, minutes and failure the file's).
    pub table: Table2,
}

/// A validated sensitivity file and its grid.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    /// The file, with any command-line overrides.
    pub file: SensitivityFile,
    /// Where it was read from.
    pub path: PathBuf,
    /// Where the robot was loaded from.
    pub robot_path: PathBuf,
    /// The axes.
    pub axes: Vec<Axis>,
    /// Every cell: the first axis slowest.
    pub cells: Vec<Cell>,
}

impl Sensitivity {
    /// Reads and validates a sensitivity file and its robot.
    pub fn load(path: &Path) -> Result<Sensitivity, SensitivityError> {
        let text = std::fs::read_to_string(path).map_err(|e| SensitivityError::Read {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let file: SensitivityFile =
            toml::from_str(&text).map_err(|e| SensitivityError::Syntax {
                file: path.to_path_buf(),
                message: protocol::quote::toml_error(&e, &text),
            })?;
        Sensitivity::new(file, path)
    }

    /// Validates `file`, read from `path` (its robot is relative to it).
    pub fn new(file: SensitivityFile, path: &Path) -> Result<Sensitivity, SensitivityError> {
        let field = |field: &str, problem: String| SensitivityError::Field {
            file: path.to_path_buf(),
            field: field.to_string(),
            problem,
        };
        let robot_path = path.parent().unwrap_or(Path::new(".")).join(&file.robot);
        let robot = Robot::load(&robot_path).map_err(|e| field("robot", e.to_string()))?;
        if file.rows.is_empty() {
            return Err(field(
                "rows",
                "needs at least one of Table II's rows".into(),
            ));
        }
        if let Some(i) = (1..file.rows.len()).find(|&i| file.rows[..i].contains(&file.rows[i])) {
            let name = file.rows[i].name();
            return Err(field("rows", format!("'{name}' is given twice")));
        }
        if !(1..=2).contains(&file.axes.len()) {
            return Err(field(
                "axis",
                format!("{} axes given: a grid has one or two", file.axes.len()),
            ));
        }
        let base = file.world.clone().unwrap_or_default();
        let mut axes: Vec<Axis> = Vec::new();
        for spec in &file.axes {
            let Some(f) = WorldField::parse(&spec.field) else {
                let allowed: Vec<&str> = WorldField::ALL.iter().map(|f| f.path()).collect();
                return Err(field(
                    "axis.field",
                    format!(
                        "'{}' is not a [world] field an axis can vary; one of: {}",
                        spec.field,
                        allowed.join(", ")
                    ),
                ));
            };
            if axes.iter().any(|a| a.field == f) {
                return Err(field(
                    "axis.field",
                    format!("'{}' is given twice", f.path()),
                ));
            }
            if f.get(&base).is_some() {
                return Err(field(
                    "axis.field",
                    format!(
                        "'{}' is set in [world] too; the axis sets it, leave it out there",
                        f.path()
                    ),
                ));
            }
            if spec.values.is_empty() || spec.values.len() > MAX_VALUES {
                return Err(field(
                    "axis.values",
                    format!(
                        "{}: {} values given, an axis has 1 to {MAX_VALUES}",
                        f.path(),
                        spec.values.len()
                    ),
                ));
            }
            if let Some(i) =
                (1..spec.values.len()).find(|&i| spec.values[..i].contains(&spec.values[i]))
            {
                return Err(field(
                    "axis.values",
                    format!("{}: {} is given twice", f.path(), spec.values[i]),
                ));
            }
            axes.push(Axis {
                field: f,
                values: spec.values.clone(),
            });
        }
        let seconds = file.minutes * 60.0;
        if !(seconds.is_finite() && seconds > 0.0 && seconds <= MAX_DURATION) {
            return Err(field(
                "minutes",
                format!("{} is not in (0, {}]", file.minutes, MAX_DURATION / 60.0),
            ));
        }
        base.validate(seconds)
            .map_err(|e| field(&e.field, e.problem))?;
        if let Some(slurm) = &file.slurm {
            slurm
                .validate()
                .map_err(|source| SensitivityError::Executor {
                    file: path.to_path_buf(),
                    source,
                })?;
        }
        let mut cells = Vec::new();
        for at in grid(&axes) {
            let mut world = base.clone();
            let mut values = Vec::new();
            let mut name = Vec::new();
            for (axis, &i) in axes.iter().zip(&at) {
                let v = axis.values[i];
                axis.field.set(&mut world, v);
                values.push(v);
                name.push(format!("{}-{v}", axis.field.short()));
            }
            world.validate(seconds).map_err(|e| {
                field(
                    "axis.values",
                    format!("{}: {}", e.field.trim_start_matches("world."), e.problem),
                )
            })?;
            let table = Table2File {
                robot: robot_path.clone(),
                seeds: file.seeds,
                minutes: file.minutes,
                fail: file.fail.clone(),
                fail_at: file.fail_at,
                policy: file.policy,
                trajectory_window: 40.0,
                keep_telemetry: false,
                world: Some(world),
                firmware: None,
                learner: None,
                executor: None,
                slurm: None,
            };
            let table = Table2::new(table, path, robot_path.clone(), robot.clone())
                .map_err(SensitivityError::Table2)?;
            cells.push(Cell {
                values,
                at,
                name: name.join("_"),
                table,
            });
        }
        Ok(Sensitivity {
            file,
            path: path.to_path_buf(),
            robot_path,
            axes,
            cells,
        })
    }

    /// The grid with `seeds` and `minutes` replaced where given, validated again.
    pub fn with(
        self,
        seeds: Option<u64>,
        minutes: Option<f64>,
    ) -> Result<Sensitivity, SensitivityError> {
        let file = SensitivityFile {
            seeds: seeds.unwrap_or(self.file.seeds),
            minutes: minutes.unwrap_or(self.file.minutes),
            ..self.file
        };
        Sensitivity::new(file, &self.path)
    }

    /// The grid under `engine` (`--engine`) where given, over its `[world] engine`.
    pub fn with_engine(
        self,
        engine: Option<physics_server::EngineKind>,
    ) -> Result<Sensitivity, SensitivityError> {
        let Some(engine) = engine else {
            return Ok(self);
        };
        let mut file = self.file;
        file.world.get_or_insert_default().engine = Some(engine);
        Sensitivity::new(file, &self.path)
    }

    /// The cell at `at` (an index per axis), if any.
    pub fn cell_at(&self, at: &[usize]) -> Option<&Cell> {
        self.cells.iter().find(|c| c.at == at)
    }
}

/// Every combination of indices on `axes`, the first axis slowest.
fn grid(axes: &[Axis]) -> Vec<Vec<usize>> {
    axes.iter().fold(vec![Vec::new()], |cells, axis| {
        cells
            .iter()
            .flat_map(|c| {
                (0..axis.values.len()).map(move |i| {
                    let mut c = c.clone();
                    c.push(i);
                    c
                })
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_world_field_is_named_as_in_the_world_section_and_sets_what_it_names() {
        for f in WorldField::ALL {
            assert_eq!(WorldField::parse(f.path()), Some(f));
            assert_eq!(WorldField::parse(&format!("world.{}", f.path())), Some(f));
            let mut world = WorldSection::default();
            f.set(&mut world, 0.5);
            assert_eq!(f.get(&world), Some(0.5), "{}", f.path());
            let others = WorldField::ALL.iter().filter(|&&g| g != f);
            assert!(others.into_iter().all(|g| g.get(&world).is_none()));
        }
        assert_eq!(WorldField::parse("stall_torque"), None);
        assert_eq!(WorldField::StallTorque.label(), "stall_torque (N m)");
    }

    #[test]
    fn the_grid_runs_the_first_axis_slowest() {
        let axis = |n: usize| Axis {
            field: WorldField::Friction,
            values: (0..n).map(|i| i as f64).collect(),
        };
        assert_eq!(
            grid(&[axis(2), axis(3)]),
            vec![
                vec![0, 0],
                vec![0, 1],
                vec![0, 2],
                vec![1, 0],
                vec![1, 1],
                vec![1, 2]
            ]
        );
        assert_eq!(grid(&[axis(2)]), vec![vec![0], vec![1]]);
    }
}
