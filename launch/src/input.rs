//! What `yamor sim`, `run` and `check` accept: a scenario file, or a robot file that is run as a
//! plain scenario. A file with a top-level `robot` key is a scenario.

use protocol::Robot;
use protocol::robot::RobotError;
use protocol::scenario::{ClockMode, Scenario, ScenarioError};
use std::path::Path;

/// The input could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error(transparent)]
    Robot(#[from] RobotError),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("--duration: {0} s is not a duration in (0, {max}]", max = protocol::scenario::MAX_DURATION)]
    Duration(f64),
    #[error("{file}: {error}", file = file.display())]
    Engine {
        file: std::path::PathBuf,
        error: Box<physics_server::BuildError>,
    },
    #[error("{file}: the robot cannot be assembled: {error}", file = file.display())]
    Assembly {
        file: std::path::PathBuf,
        error: Box<physics_server::BuildError>,
    },
    #[error("{file}: {error}", file = file.display())]
    Master {
        file: std::path::PathBuf,
        error: Box<master_node::setup::OptimizerSetupError>,
    },
}

/// Every check a run makes before it starts, beyond the file's own validation: the physics
/// server's (its engine is built in, the robot can be assembled without overlapping parts) and the master's (its optimiser can be set up). `yamor check` runs them too, so a file
/// it accepts is one `yamor sim` and `yamor run` accept.
pub fn preflight(scenario: &Scenario, file: &Path) -> Result<(), InputError> {
    let world = physics_server::WorldConfig::from_section(&scenario.world());
    physics_server::check_built_in(world.engine).map_err(|error| InputError::Engine {
        file: file.to_path_buf(),
        error: Box::new(error),
    })?;
    physics_server::RobotWorld::check_assembly(&scenario.robot, &world).map_err(|error| {
        InputError::Assembly {
            file: file.to_path_buf(),
            error: Box::new(error),
        }
    })?;
    master_node::setup::master_for(scenario).map_err(|error| InputError::Master {
        file: file.to_path_buf(),
        error: Box::new(error),
    })?;
    Ok(())
}

/// Whether the file at `path` is a scenario (it has a top-level `robot` key). A file that is
/// not valid TOML is a scenario if a line before its first table header sets `robot` (so that
/// its syntax error is called a scenario's, not a robot file's); unreadable files count as robot
/// files, whose loader reports the problem.
pub fn is_scenario(path: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(path) else {
        return false;
    };
    match text.parse::<toml::Table>() {
        Ok(table) => table.contains_key("robot"),
        Err(_) => text
            .lines()
            .map(str::trim_start)
            .take_while(|line| !line.starts_with('['))
            .any(|line| {
                let key = line.trim_start_matches(['"', '\'']);
                key.strip_prefix("robot")
                    .map(|rest| rest.trim_start_matches(['"', '\'']).trim_start())
                    .is_some_and(|rest| rest.starts_with('='))
            }),
    }
}

/// Overrides from the command line.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// Simulated duration, s.
    pub duration: Option<f64>,
    /// Seed of the initial oscillator states.
    pub seed: Option<u64>,
    /// Run in real time.
    pub realtime: bool,
    /// The physics engine (`[world] engine`).
    pub engine: Option<physics_server::EngineKind>,
}

/// What [`drop_past`] left out of a scenario: its timed entries at or after the end.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Dropped {
    /// `[[world.change]]` entries.
    pub world_changes: usize,
    /// Scripted `[[change]]` entries.
    pub changes: usize,
    /// `[[faults.kill]]` deaths, their restarts and `kill_master` times.
    pub faults: usize,
}

impl Dropped {
    /// "1 world change, 2 scripted changes and 1 fault", or `None` when nothing was dropped.
    pub fn sentence(&self) -> Option<String> {
        let parts: Vec<String> = [
            (self.world_changes, "world change"),
            (self.changes, "scripted change"),
            (self.faults, "fault"),
        ]
        .iter()
        .filter(|(n, _)| *n > 0)
        .map(|(n, what)| format!("{n} {what}{}", if *n == 1 { "" } else { "s" }))
        .collect();
        match parts.as_slice() {
            [] => None,
            [one] => Some(one.clone()),
            [init @ .., last] => Some(format!("{} and {last}", init.join(", "))),
        }
    }
}

/// The one rule for every timed entry of a scenario whose duration the command line shortened
/// to `duration` s: a `[[world.change]]`, a scripted `[[change]]`, a fault's death or restart
/// and a master death at or after the end is left out, as the shorter run never reaches it (in
/// the file itself such an entry is refused: there it is a mistake).
pub fn drop_past(file: &mut protocol::scenario::ScenarioFile, duration: f64) -> Dropped {
    let within = |t: f64| t < duration;
    let mut dropped = Dropped::default();
    let before = file.changes.len();
    file.changes.retain(|c| within(c.time));
    dropped.changes = before - file.changes.len();
    if let Some(world) = file.world.as_mut() {
        let before = world.changes.len();
        world.changes.retain(|c| within(c.time));
        dropped.world_changes = before - world.changes.len();
    }
    if let Some(faults) = file.faults.as_mut() {
        let before = faults.kills.len() + faults.kill_master.len();
        faults.kills.retain(|k| within(k.time));
        faults.kill_master.retain(|&t| within(t));
        dropped.faults = before - faults.kills.len() - faults.kill_master.len();
        for k in &mut faults.kills {
            if k.restart.is_some_and(|r| !within(r)) {
                k.restart = None;
                dropped.faults += 1;
            }
        }
    }
    dropped
}

/// Loads a scenario, or a robot file as a scenario (20 s, seed 0 unless overridden). With a
/// `--duration` override, [`drop_past`] leaves out the timed entries the run does not reach,
/// with one warning that says what.
pub fn load(path: &Path, overrides: Overrides) -> Result<Scenario, InputError> {
    let mut scenario = if is_scenario(path) {
        Scenario::load(path)?
    } else {
        let robot = Robot::load(path)?;
        Scenario::for_robot(robot, path.to_path_buf(), 20.0, 0)?
    };
    let mut file = scenario.file.clone();
    if let Some(d) = overrides.duration {
        if !(d.is_finite() && d > 0.0 && d <= protocol::scenario::MAX_DURATION) {
            return Err(InputError::Duration(d));
        }
        file.duration = d;
        let dropped = drop_past(&mut file, d);
        if let Some(what) = dropped.sentence() {
            tracing::warn!("--duration {d} s ends the run before {what}: left out");
        }
    }
    if let Some(s) = overrides.seed {
        file.seed = s;
    }
    if overrides.realtime {
        file.clock = ClockMode::Realtime;
    }
    if let Some(engine) = overrides.engine {
        file.world.get_or_insert_default().engine = Some(engine);
    }
    if file != scenario.file {
        scenario = Scenario::new(file, scenario.robot_path, scenario.robot, path)?;
    }
    Ok(scenario)
}
