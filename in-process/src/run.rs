//! A scenario run in one process, writing its run directory (`yamor sim`, `yamor optimize`,
//! the experiments' runs).

use crate::lockstep::{SimConfig, Simulation};
use crate::run_dir::{RunDir, RunDirError, RunInfo, RunStatus};
use indicatif::ProgressBar;
use master_node::progress::OptimizationProgress;
use master_node::records::{RecordError, Records};
use master_node::setup::{OptimizerSetupError, master_for, master_in};
use master_node::topology::TopologyLog;
use master_node::{MasterLogic, OptimizingMasterError};
use physics_server::BuildError;
use physics_server::faults::FaultLog;
use physics_server::records::{RecordsError, TickRecords};
use physics_server::summary::{Summary, TrackRecorder};
use protocol::names::ProcessName;
use protocol::run_files::RunFile;
use protocol::scenario::Scenario;
use std::path::Path;
use std::time::Instant;

/// A run in one process failed.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("cannot build the robot's world: {0}")]
    Build(#[from] BuildError),
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    #[error("the master failed: {0}")]
    Master(#[source] OptimizingMasterError),
    #[error(transparent)]
    Setup(#[from] OptimizerSetupError),
    #[error(transparent)]
    Records(#[from] RecordError),
    #[error(transparent)]
    Telemetry(#[from] RecordsError),
    #[error(transparent)]
    File(#[from] protocol::run_files::RecordError),
}

fn fault_error(path: &Path, source: std::io::Error) -> SimError {
    SimError::Records(RecordError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Runs `scenario` in one process, writing the run directory `out`. Returns the summary.
pub fn run_sim(
    scenario: &Scenario,
    scenario_file: Option<&Path>,
    out: &Path,
    progress: &ProgressBar,
) -> Result<Summary, SimError> {
    let master = master_for(scenario)?;
    let (summary, _) = run_with_master(scenario, scenario_file, out, progress, master)?;
    Ok(summary)
}

/// [`run_sim`] with a given master, whose [`Records`] go into the run directory. Returns the
/// summary and the master as it ended.
pub fn run_with_master(
    scenario: &Scenario,
    scenario_file: Option<&Path>,
    out: &Path,
    progress: &ProgressBar,
    master: MasterLogic,
) -> Result<(Summary, MasterLogic), SimError> {
    let dir = RunDir::create(out)?;
    let info = RunInfo {
        command: "sim".into(),
        scenario_file: scenario_file.map(Path::to_path_buf),
        robot_file: scenario.robot_path.clone(),
        seed: scenario.file.seed,
        duration: scenario.file.duration,
        run_id: None,
        bus_prefix: None,
        bus_root: None,
        status: Some(RunStatus::Running),
        reason: None,
    };
    dir.record_run(
        &info,
        || simulate(scenario, &dir, progress, master),
        |_| false,
    )
}

/// The simulation of [`run_with_master`] in its run directory, `run.toml` written.
fn simulate(
    scenario: &Scenario,
    dir: &RunDir,
    progress: &ProgressBar,
    master: MasterLogic,
) -> Result<(Summary, MasterLogic), SimError> {
    let ticks = scenario.ticks();
    let config = SimConfig::from_scenario(scenario);
    let robot = scenario.robot.clone();
    dir.write_robot(&robot)?;
    dir.write_scenario(scenario)?;
    let mut tick_records = TickRecords::create(dir.path(), &robot, scenario.pose_interval())?;
    let mut records = Records::create(&master, &robot, dir.path())?;
    let mut sim = Simulation::with_master(robot, &config, master)?;
    let started = Instant::now();
    let mut track = TrackRecorder::default();
    let mut ran = 0;
    let mut faults = FaultLog::new(dir.path());
    let mut topology = TopologyLog::new(dir.path());
    let names: Vec<String> = sim.robot().modules.iter().map(|m| m.id.clone()).collect();
    progress.set_length(ticks);
    sim.emulate_master_deaths();
    for k in 0..ticks {
        // A master that died in the last tick is started again, as the supervisor does: from
        // the checkpoint in the run directory, its records and topology log afresh.
        if sim.master_restart_due() {
            let (master, resumed) = master_in(scenario, dir.path())?;
            records = Records::create(&master, sim.robot(), dir.path())?;
            topology = TopologyLog::new(dir.path());
            sim.restart_master(master, resumed);
        }
        let row = sim.step();
        tick_records.write(row)?;
        track.push(row.root.position);
        ran += 1;
        for (tick, event) in sim.fault_events() {
            faults
                .record(*tick, event.clone(), &names)
                .map_err(|e| fault_error(faults.path(), e))?;
        }
        if let Some(t) = sim.topology() {
            topology
                .record(k, t, sim.robot())
                .map_err(|e| fault_error(&RunFile::Topology.path(dir.path()), e))?;
        }
        if let Some(record) = sim.evaluation() {
            records.evaluated(sim.master(), record)?;
            progress.set_message(OptimizationProgress::of(record).to_string());
        }
        if k % 50 == 0 {
            progress.set_position(k);
        }
        if sim.master().wants_stop() {
            tracing::info!(tick = k, "the optimisation is over: ending the run");
            break;
        }
    }
    progress.finish_and_clear();
    tick_records.finish()?;
    let end = sim.world().root_pose().position;
    let wall = started.elapsed().as_secs_f64();
    // Every process's rejected messages, named as `yamor run`'s processes report them: in one
    // process nothing crosses a bus, so only the firmware's refusals (a parameter out of range,
    // a non-finite state) count.
    let mut rejected = protocol::rejections::Rejections::new();
    rejected.insert(ProcessName::PhysicsServer.to_string(), 0);
    rejected.insert(ProcessName::Master.to_string(), 0);
    for m in 0..sim.robot().len() {
        rejected.insert(ProcessName::Module(m).to_string(), sim.cpg().rejected(m));
    }
    let summary = Summary::new(&sim.robot().name, config.seed, ran, track.track(end), wall)
        .with_rejections(rejected);
    summary.write(dir.path())?;
    sim.broadcast().write(dir.path())?;
    if let Some(e) = sim.master_error() {
        return Err(SimError::Master(e.clone()));
    }
    records.finish(sim.master())?;
    Ok((summary, sim.into_master()))
}
