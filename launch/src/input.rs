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

/// Whether the file at `path` is a scenario (it has a top-level `robot` key). Unreadable or
/// malformed files count as robot files, whose loader reports the problem.
pub fn is_scenario(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|text| text.parse::<toml::Table>().ok())
        .is_some_and(|table| table.contains_key("robot"))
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

/// Loads a scenario, or a robot file as a scenario (20 s, seed 0 unless overridden).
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
        // A shorter run simply never reaches the later changes.
        let before = file.changes.len();
        file.changes.retain(|c| c.time < d);
        if file.changes.len() < before {
            tracing::warn!(
                dropped = before - file.changes.len(),
                "--duration {d} s ends the run before some scripted changes"
            );
        }
        // And before some faults.
        if let Some(faults) = file.faults.as_mut() {
            faults.kills.retain(|k| k.time < d);
            for k in &mut faults.kills {
                k.restart = k.restart.filter(|&r| r < d);
            }
            faults.kill_master.retain(|&t| t < d);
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
