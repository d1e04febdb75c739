//! Scenarios: what a run is (a robot, a duration, a seed, a clock mode, scripted parameter
//! changes), its optimiser, its Bluetooth link emulation (`[link]`, see [`LinkSection`]), its
//! firmware's parent-state policy (`[firmware]`) and the modules' clocks (`[clocks]`, see
//! [`FirmwareSection`] and [`ClocksSection`]).
//!
//! ```toml
//! robot = "../robots/eleven.toml"   # relative to this file
//! duration = 30.0                   # simulated seconds
//! seed = 1
//! clock = "lockstep"                # or "realtime"
//! pose_rate = 25.0                  # Hz: module poses recorded to poses.csv every 4th tick
//!
//! [[change]]                        # the master sends new parameters at `time`
//! time = 10.0
//! module = "shoulder"
//! energy = 0.2
//! phase = 1.0
//! ```

mod error;
mod learner;
mod link;
mod mujoco;
mod range;
mod terrain;
mod timing;
mod world;

pub use error::ScenarioError;
pub use learner::{
    CmaesSettings, DistributedSettings, LearnerKind, LearnerSettingError, LearnerSpec,
    MAX_REEVALUATION, SpsaSettings,
};
pub use link::{LinkOverride, LinkSection, LinkSectionError};
pub use mujoco::{Integrator, MujocoSection, MujocoSettings};
pub use range::{Range, WorldSectionError};
pub use terrain::{
    MAX_SAMPLES_PER_SIDE, MAX_STEPS, RELIEF_CHANGE_REFUSED, ROUGH_DEFAULT, Relief,
    SAMPLES_PER_WAVELENGTH, STEPS_DEFAULT, TERRAIN_RANGES, Terrain, TerrainKind, TerrainSection,
    WAVES, Wave, waves,
};
pub use timing::{
    ClockOverride, ClocksSection, ClocksSectionError, FirmwareSection, MAX_OFFSET, MAX_PPM,
    clock_seed,
};
pub use world::{
    EngineKind, ServoSection, SolverProfile, WORLD_RANGES, WorldChange, WorldChangeSpec,
    WorldSection,
};

use crate::clock::{ClockPlan, FirmwareTiming};
use crate::fault::{FaultSchedule, FaultsSpec};
use crate::link::LinkPlan;
use crate::message::{ParameterMessage, Tick};
use crate::quote::{name, value};
use crate::robot::Robot;
use crate::units::{TICK, check_energy};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Longest scenario, s (a day of simulated time).
pub const MAX_DURATION: f64 = 86_400.0;

/// How the physics server paces ticks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClockMode {
    /// Every tick waits for every participant: deterministic, as fast as the machine allows.
    #[default]
    Lockstep,
    /// Ticks follow the wall clock every 10 ms; a late answer is a lost packet.
    Realtime,
}

/// A scenario file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// The robot file, relative to the scenario file's folder.
    pub robot: PathBuf,
    /// Simulated duration, s.
    pub duration: f64,
    /// Seed of the oscillators' random initial states.
    #[serde(default)]
    pub seed: u64,
    /// Lockstep (default) or real time.
    #[serde(default)]
    pub clock: ClockMode,
    /// Wall-clock time the physics server waits for a tick's answers in lockstep before it calls
    /// a participant late, s, in `[MIN_DEADLINE, MAX_DEADLINE]` (default 2).
    #[serde(default = "default_deadline")]
    pub deadline: f64,
    /// How often the pose of every module part is recorded to `poses.csv`, Hz (default 25 Hz,
    /// every 4th 10 ms tick). Must divide the 100 Hz tick rate: 100, 50, 25, 20, 10, ...
    #[serde(default = "default_pose_rate")]
    pub pose_rate: f64,
    /// Parameter changes the master sends during the run.
    #[serde(default, rename = "change", skip_serializing_if = "Vec::is_empty")]
    pub changes: Vec<ChangeSpec>,
    /// Online optimisation: the master runs Powell's method for the whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimizer: Option<OptimizerSpec>,
    /// Module and master deaths (see [`crate::fault`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub faults: Option<FaultsSpec>,
    /// Bluetooth emulation of the links (absent: the plain bus).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link: Option<LinkSection>,
    /// The physical world (absent: the hardware-faithful defaults; see [`WorldSection`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<WorldSection>,
    /// The firmware's parent-state policy (absent: `hold`, the paper's; see [`FirmwareSection`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub firmware: Option<FirmwareSection>,
    /// Every module's own clock (absent: ideal clocks; see [`ClocksSection`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clocks: Option<ClocksSection>,
}

/// Where the optimisation starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OptimizerStart {
    /// Random parameters drawn from the scenario's seed (the paper's "optimisation from scratch").
    #[default]
    Random,
    /// The gait in the robot file.
    Robot,
}

/// The `[optimizer]` section of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizerSpec {
    /// Random start (default) or the robot file's gait.
    #[serde(default)]
    pub start: OptimizerStart,
    /// Mirrored limbs share parameters (default true; the paper's symmetric robots).
    #[serde(default = "yes")]
    pub symmetric: bool,
    /// End the run when Powell's method stops (converged or at its iteration limit) instead of
    /// walking the best gait until `duration` (default true).
    #[serde(default = "yes")]
    pub stop_when_converged: bool,
    /// The online learner (default Powell's method, the paper's; see [`LearnerKind`]).
    #[serde(default, skip_serializing_if = "LearnerKind::is_powell")]
    pub learner: LearnerKind,
    /// CMA-ES's settings (`[optimizer.cmaes]`, only with `learner = "cmaes"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cmaes: Option<CmaesSettings>,
    /// SPSA's settings (`[optimizer.spsa]`, only with `learner = "spsa"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spsa: Option<SpsaSettings>,
    /// The distributed learner's settings (`[optimizer.distributed]`, only with
    /// `learner = "distributed"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distributed: Option<DistributedSettings>,
}

impl Default for OptimizerSpec {
    /// A random start, symmetric, ending when the learner stops, Powell's method.
    fn default() -> OptimizerSpec {
        OptimizerSpec {
            start: OptimizerStart::Random,
            symmetric: true,
            stop_when_converged: true,
            learner: LearnerKind::Powell,
            cmaes: None,
            spsa: None,
            distributed: None,
        }
    }
}

impl OptimizerSpec {
    /// The learner and its settings.
    pub fn learner_spec(&self) -> LearnerSpec {
        LearnerSpec {
            learner: self.learner,
            cmaes: self.cmaes,
            spsa: self.spsa,
            distributed: self.distributed,
        }
    }
}

fn yes() -> bool {
    true
}

/// Shortest lockstep deadline, s. A tick's answers take about 0.3 ms on an idle machine, but a
/// process can be kept off a busy 2-core machine's CPUs for tens of milliseconds; an answer later
/// than the deadline counts as lost and breaks `yamor run` = `yamor sim`. 0.1 s is ten ticks of
/// simulated time and several scheduler time slices.
pub const MIN_DEADLINE: f64 = 0.1;

/// Longest lockstep deadline, s: a hung participant stalls the run for three of them.
pub const MAX_DEADLINE: f64 = 600.0;

fn default_deadline() -> f64 {
    2.0
}

/// Default pose recording rate, Hz.
pub const DEFAULT_POSE_RATE: f64 = 25.0;

fn default_pose_rate() -> f64 {
    DEFAULT_POSE_RATE
}

/// A scripted parameter change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChangeSpec {
    /// When the master sends it, s of simulated time.
    pub time: f64,
    /// The module's id.
    pub module: String,
    /// New E, rad^2, in [1e-3, pi/4] (`units::check_energy`).
    pub energy: f64,
    /// New phi, rad.
    pub phase: f64,
}

/// A validated scenario with its resolved robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The file as written (the robot path as given).
    pub file: ScenarioFile,
    /// Where the robot was loaded from.
    pub robot_path: PathBuf,
    /// The resolved robot.
    pub robot: Robot,
    /// When modules and the master die, from the `[faults]` section.
    pub faults: FaultSchedule,
    /// Every directed link's emulation, seeded from the scenario's seed.
    pub links: LinkPlan,
    /// Every module's clock, drawn from the scenario's seed.
    pub clocks: ClockPlan,
}

impl Scenario {
    /// Reads and validates a scenario file and its robot.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Read {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Scenario::from_toml(&text, path)
    }

    /// Validates scenario text; `path` names the file and anchors the robot path.
    pub fn from_toml(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
            file: path.to_path_buf(),
            message: crate::quote::toml_error(&e, text),
        })?;
        let folder = path.parent().unwrap_or(Path::new("."));
        let robot_path = folder.join(&file.robot);
        let robot = Robot::load(&robot_path).map_err(|e| ScenarioError::Robot {
            file: path.to_path_buf(),
            source: Box::new(e),
        })?;
        Scenario::new(file, robot_path, robot, path)
    }

    /// Validates a scenario for an already loaded robot.
    pub fn new(
        file: ScenarioFile,
        robot_path: PathBuf,
        robot: Robot,
        path: &Path,
    ) -> Result<Scenario, ScenarioError> {
        let field = |field: &'static str, problem: String| ScenarioError::Field {
            file: path.to_path_buf(),
            field,
            problem,
        };
        if !(file.duration.is_finite() && file.duration > 0.0 && file.duration <= MAX_DURATION) {
            return Err(field(
                "duration",
                format!("{} s is not in (0, {MAX_DURATION}]", value(file.duration)),
            ));
        }
        if !(file.deadline.is_finite() && (MIN_DEADLINE..=MAX_DEADLINE).contains(&file.deadline)) {
            return Err(field(
                "deadline",
                format!(
                    "{} s is not in [{MIN_DEADLINE}, {MAX_DEADLINE}]: an answer later than the \
                     deadline counts as lost (and three in a row as a dead module), so a deadline \
                     shorter than a loaded machine's scheduling delays makes live modules flap \
                     failed and rejoined, and one longer than {MAX_DEADLINE} s hides a hung process",
                    value(file.deadline)
                ),
            ));
        }
        if pose_interval(file.pose_rate).is_none() {
            return Err(field(
                "pose_rate",
                format!(
                    "{} Hz does not divide the {} Hz tick rate (use 100, 50, 25, 20, 10, ...)",
                    value(file.pose_rate),
                    1.0 / TICK
                ),
            ));
        }
        for (i, c) in file.changes.iter().enumerate() {
            let at = |what: &str| format!("change #{} ({}): {what}", i + 1, name(&c.module));
            if !(c.time.is_finite() && c.time >= 0.0 && c.time < file.duration) {
                return Err(field(
                    "change.time",
                    at(&format!("{} s is not within the run", value(c.time))),
                ));
            }
            if robot.index_of(&c.module).is_none() {
                return Err(field("change.module", at("no such module in the robot")));
            }
            if let Err(out) = check_energy(c.energy) {
                return Err(field("change.energy", at(&out.to_string())));
            }
            if !c.phase.is_finite() {
                return Err(field("change.phase", at("not a finite number")));
            }
        }
        if let Some(optimizer) = &file.optimizer {
            optimizer
                .learner_spec()
                .validate()
                .map_err(|(name, problem)| field(name, problem))?;
        }
        if file.optimizer.is_some() && !file.changes.is_empty() {
            return Err(field(
                "change",
                "scripted changes and an [optimizer] section exclude each other".into(),
            ));
        }
        let faults = match &file.faults {
            Some(spec) => FaultSchedule::new(spec, &robot, file.duration, file.seed)
                .map_err(|(name, problem)| field(name, problem))?,
            None => FaultSchedule::default(),
        };
        if let Some(world) = &file.world {
            world
                .validate(file.duration)
                .map_err(|e| ScenarioError::World {
                    file: path.to_path_buf(),
                    source: e,
                })?;
        }
        let links = match &file.link {
            None => LinkPlan::plain(file.seed),
            Some(section) => section
                .plan(&robot, file.seed)
                .map_err(|e| field(e.field, e.problem))?,
        };
        let clocks = match &file.clocks {
            None => ClockPlan::default(),
            Some(section) => section
                .plan(&robot, file.seed)
                .map_err(|e| field(e.field, e.problem))?,
        };
        Ok(Scenario {
            file,
            robot_path,
            robot,
            faults,
            links,
            clocks,
        })
    }

    /// A scenario that just runs `robot` for `duration` s with `seed`.
    pub fn for_robot(
        robot: Robot,
        robot_path: PathBuf,
        duration: f64,
        seed: u64,
    ) -> Result<Scenario, ScenarioError> {
        let file = ScenarioFile {
            robot: robot_path.clone(),
            duration,
            seed,
            clock: ClockMode::Lockstep,
            deadline: default_deadline(),
            pose_rate: default_pose_rate(),
            changes: Vec::new(),
            optimizer: None,
            faults: None,
            link: None,
            world: None,
            firmware: None,
            clocks: None,
        };
        Scenario::new(file, robot_path.clone(), robot, &robot_path)
    }

    /// Number of ticks the run lasts.
    pub fn ticks(&self) -> Tick {
        ((self.file.duration / TICK).round() as Tick).max(1)
    }

    /// The `[world]` section (empty when the file has none: every default).
    pub fn world(&self) -> WorldSection {
        self.file.world.clone().unwrap_or_default()
    }

    /// The `[firmware]` section (the default, `hold`, when the file has none).
    pub fn firmware(&self) -> FirmwareSection {
        self.file.firmware.unwrap_or_default()
    }

    /// What every module's firmware is timed by: the parent-state policy and the clocks.
    pub fn timing(&self) -> FirmwareTiming {
        FirmwareTiming {
            parent_state: self.firmware().parent_state,
            clocks: self.clocks.clone(),
        }
    }

    /// Ticks between two pose records (4 at the default 25 Hz).
    pub fn pose_interval(&self) -> Tick {
        pose_interval(self.file.pose_rate).unwrap_or(4)
    }

    /// The scripted changes as (tick, message), in file order.
    pub fn parameter_changes(&self) -> Vec<(Tick, ParameterMessage)> {
        self.file
            .changes
            .iter()
            .filter_map(|c| {
                let module = self.robot.index_of(&c.module)?;
                Some((
                    (c.time / TICK).round() as Tick,
                    ParameterMessage {
                        module: module as u32,
                        energy: c.energy,
                        phase: c.phase.rem_euclid(std::f64::consts::TAU),
                    },
                ))
            })
            .collect()
    }

    /// The scenario as it is written into a run directory: the robot path replaced by
    /// `robot_file` (the resolved robot written beside it), and the `[firmware]` section written
    /// out even when the file had none, so that the run directory records the policy in force.
    pub fn resolved_file(&self, robot_file: &Path) -> ScenarioFile {
        ScenarioFile {
            robot: robot_file.to_path_buf(),
            firmware: Some(self.firmware()),
            ..self.file.clone()
        }
    }
}

/// Ticks between pose records for a rate in Hz, if the rate divides the tick rate evenly.
pub fn pose_interval(rate: f64) -> Option<Tick> {
    if !(rate.is_finite() && rate > 0.0 && rate <= 1.0 / TICK) {
        return None;
    }
    let ticks = 1.0 / (TICK * rate);
    let whole = ticks.round();
    ((ticks - whole).abs() < 1e-9 * whole).then_some(whole as Tick)
}

#[cfg(test)]
mod tests;
