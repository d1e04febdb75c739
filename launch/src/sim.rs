//! `yamor sim`: run a robot in one process and write its run directory.

use crate::run_dir::{RunDir, RunDirError, RunInfo, Summary};
use crate::simulation::{SimConfig, Simulation};
use crate::telemetry::{TelemetryRow, TelemetryWriter};
use indicatif::ProgressBar;
use physics_server::BuildError;
use protocol::Robot;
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

/// Runs `robot` for `duration` s, writing the run directory `out`. Returns the summary.
pub fn run_sim(
    robot: Robot,
    robot_file: &Path,
    config: &SimConfig,
    duration: f64,
    out: &Path,
    progress: &ProgressBar,
) -> Result<Summary, SimError> {
    let ticks = ticks_for(duration)?;
    let dir = RunDir::create(out)?;
    dir.write_info(&RunInfo {
        command: "sim".into(),
        robot_file: robot_file.to_path_buf(),
        seed: config.seed,
        duration,
    })?;
    dir.write_robot(&robot)?;
    let telemetry_path = dir.path().join("telemetry.csv");
    let io_error = |source| SimError::Telemetry {
        path: telemetry_path.clone(),
        source,
    };
    let mut writer = TelemetryWriter::new(dir.telemetry_file()?, &robot).map_err(io_error)?;
    let mut sim = Simulation::new(robot, config)?;
    let mut row = TelemetryRow::new(sim.robot());
    let started = Instant::now();
    let start = sim.world().root_pose().position;
    let mut half = start;
    progress.set_length(ticks);
    for k in 0..ticks {
        sim.step(&mut row);
        writer.write(&row).map_err(io_error)?;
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
    let simulated = ticks as f64 * TICK;
    let second_half = simulated - (ticks / 2) as f64 * TICK;
    let summary = Summary {
        robot: sim.robot().name.clone(),
        seed: config.seed,
        ticks,
        duration: simulated,
        mean_forward_speed: (end[0] - start[0]) / simulated,
        settled_forward_speed: (end[0] - half[0]) / second_half,
        ground_speed: (end[0] - start[0]).hypot(end[1] - start[1]) / simulated,
        start: [start[0], start[1]],
        end: [end[0], end[1]],
        wall_seconds: wall,
        speed_up: simulated / wall.max(1e-9),
    };
    dir.write_summary(&summary)?;
    Ok(summary)
}
