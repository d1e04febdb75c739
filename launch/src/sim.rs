//! `yamor sim`: run a robot in one process and write its run directory.

use crate::run_dir::{RunDir, RunDirError, RunInfo};
use crate::simulation::{SimConfig, Simulation};
use indicatif::ProgressBar;
use physics_server::BuildError;
use physics_server::summary::{Summary, Track};
use physics_server::telemetry::TelemetryWriter;
use protocol::scenario::Scenario;
use protocol::units::TICK;
use std::path::Path;
use std::time::Instant;

/// Longest simulated duration one `yamor sim` accepts, s (a day).
pub const MAX_DURATION: f64 = 86_400.0;

/// `yamor sim` failed.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("--duration: {0} s is not a duration in (0, {MAX_DURATION}]")]
    Duration(f64),
    #[error("cannot build the robot's world: {0}")]
    Build(#[from] BuildError),
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    #[error("cannot write telemetry to {path}: {source}")]
    Telemetry {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
}

/// Number of ticks in `duration` seconds.
pub fn ticks_for(duration: f64) -> Result<u64, SimError> {
    if !(duration.is_finite() && duration > 0.0 && duration <= MAX_DURATION) {
        return Err(SimError::Duration(duration));
    }
    Ok((duration / TICK).round().max(1.0) as u64)
}

/// Runs `scenario` in one process, writing the run directory `out`. Returns the summary.
pub fn run_sim(
    scenario: &Scenario,
    scenario_file: Option<&Path>,
    out: &Path,
    progress: &ProgressBar,
) -> Result<Summary, SimError> {
    let ticks = ticks_for(scenario.file.duration)?;
    let config = SimConfig::from_scenario(scenario);
    let robot = scenario.robot.clone();
    let dir = RunDir::create(out)?;
    dir.write_info(&RunInfo {
        command: "sim".into(),
        scenario_file: scenario_file.map(Path::to_path_buf),
        robot_file: scenario.robot_path.clone(),
        seed: config.seed,
        duration: scenario.file.duration,
        run_id: None,
        bus_prefix: None,
        bus_root: None,
    })?;
    dir.write_robot(&robot)?;
    dir.write_scenario(scenario)?;
    let telemetry_path = dir.path().join("telemetry.csv");
    let io_error = |source| SimError::Telemetry {
        path: telemetry_path.clone(),
        source,
    };
    let mut writer = TelemetryWriter::new(dir.telemetry_file()?, &robot).map_err(io_error)?;
    let mut sim = Simulation::new(robot, &config)?;
    let started = Instant::now();
    let start = sim.world().root_pose().position;
    let mut half = start;
    progress.set_length(ticks);
    for k in 0..ticks {
        let row = sim.step();
        writer.write(row).map_err(io_error)?;
        if k == ticks / 2 {
            half = row.root.position;
        }
        if k % 50 == 0 {
            progress.set_position(k);
        }
    }
    progress.finish_and_clear();
    writer.finish().map_err(io_error)?;
    let end = sim.world().root_pose().position;
    let wall = started.elapsed().as_secs_f64();
    let summary = Summary::new(
        &sim.robot().name,
        config.seed,
        ticks,
        Track { start, half, end },
        wall,
    );
    dir.write_summary(&summary)?;
    Ok(summary)
}
