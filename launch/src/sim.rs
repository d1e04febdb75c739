//! `yamor sim`: run a robot in one process and write its run directory.

use crate::run_dir::{RunDir, RunDirError, RunInfo};
use crate::simulation::{SimConfig, Simulation};
use indicatif::ProgressBar;
use master_node::setup::{EvaluationLog, OptimizationSummary};
use master_node::{Master, MasterLogic};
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
    #[error("the master failed: {0}")]
    Master(String),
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
    let master = Master::new(SimConfig::from_scenario(scenario).changes);
    let (summary, _) = run_with_master(
        scenario,
        scenario_file,
        out,
        progress,
        MasterLogic::Scripted(master),
    )?;
    Ok(summary)
}

/// [`run_sim`] with a given master; with an optimising master every evaluation is appended to
/// `evaluations.csv` as it ends and `optimization.toml` is written at the end. Returns the
/// summary and the master as it ended.
pub fn run_with_master(
    scenario: &Scenario,
    scenario_file: Option<&Path>,
    out: &Path,
    progress: &ProgressBar,
    master: MasterLogic,
) -> Result<(Summary, MasterLogic), SimError> {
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
    let mut evaluations = match master {
        MasterLogic::Optimizing(_) => Some(EvaluationLog::create(dir.path()).map_err(
            |source| SimError::Telemetry {
                path: dir.path().join("evaluations.csv"),
                source,
            },
        )?),
        MasterLogic::Scripted(_) => None,
    };
    let mut sim = Simulation::with_master(robot, &config, master)?;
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
        if let (Some(log), Some(record)) = (evaluations.as_mut(), sim.evaluation()) {
            log.append(record).map_err(|source| SimError::Telemetry {
                path: out.join("evaluations.csv"),
                source,
            })?;
            tracing::info!(
                evaluation = record.index,
                fitness = record.fitness,
                best = record.best,
                "evaluated"
            );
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
    if let Some(e) = sim.master_error() {
        return Err(SimError::Master(e.to_string()));
    }
    if let Some(result) = sim.master().optimizer().and_then(OptimizationSummary::of) {
        let path = dir.path().join("optimization.toml");
        let text = toml::to_string_pretty(&result).map_err(|e| SimError::Master(e.to_string()))?;
        std::fs::write(&path, text).map_err(|source| SimError::Telemetry { path, source })?;
    }
    Ok((summary, sim.into_master()))
}
