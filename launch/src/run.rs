//! `yamor run`: the multi-process run. One `module-node` process per module, one `master-node`,
//! one `physics-server`, over iceoryx2 in the run's private domain, supervised to the end.

use crate::supervisor::{
    ProcessSpec, RestartPolicy, Role, RunOutcome, RunPlan, SuperviseError, SupervisorEvent,
    supervise,
};
use in_process::{RunDir, RunDirError, RunInfo, RunStatus};
use indicatif::ProgressBar;
use master_node::progress::OptimizationProgress;
use physics_server::summary::Summary;
use protocol::bus::BusDomain;
use protocol::names::ProcessName;
use protocol::run_files::RunFile;
use protocol::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// The three process binaries, which `cargo build` puts next to `yamor`.
pub const BINARIES: [&str; 3] = [
    ProcessName::PhysicsServer.binary(),
    ProcessName::Master.binary(),
    ProcessName::Module(0).binary(),
];

/// `yamor run` failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(
        "{name} not found in {dir}: build the whole workspace (cargo build --release) so that \
         the process binaries sit next to yamor"
    )]
    MissingBinary { name: &'static str, dir: PathBuf },
    #[error("cannot locate the yamor binary: {0}")]
    CurrentExe(String),
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    #[error(transparent)]
    Supervise(#[from] SuperviseError),
    #[error("the physics server failed: {status}{}; see {log}", reason.as_ref().map(|r| format!(": {r}")).unwrap_or_default(), log = log.display())]
    ServerFailed {
        status: String,
        reason: Option<String>,
        log: PathBuf,
    },
    #[error(
        "the run's bus folder {root} is {len} bytes long, more than {MAX_BUS_ROOT}: iceoryx2 makes \
         unix sockets under it and a socket path may have at most 108 bytes; set TMPDIR to a \
         shorter folder", root = root.display()
    )]
    BusRootTooLong { root: PathBuf, len: usize },
    #[error("the run ended without a summary: {0}")]
    NoSummary(protocol::run_files::RecordError),
    #[error(transparent)]
    Summary(protocol::run_files::RecordError),
    #[error(transparent)]
    WorldFigure(#[from] crate::world_figure::WorldFigureError),
}

/// Longest bus root folder, bytes. Measured with a 15-byte prefix (a 12-hex-digit run id): a
/// 56-byte root ran, a 58-byte root failed to create the first port (iceoryx2 appends its own
/// folder and file names and a unix socket path is limited to 108 bytes).
pub const MAX_BUS_ROOT: usize = 56;

/// The last error line of a process log, without its timestamp: why the process failed.
fn last_error(log: &Path) -> Option<String> {
    let text = std::fs::read_to_string(log).ok()?;
    let line = text.lines().rev().find(|l| l.contains(" ERROR "))?;
    let (_, message) = line.split_once(" ERROR ")?;
    // Drop the log target (`physics_server: `).
    let message = match message.trim().split_once(": ") {
        Some((target, rest)) if !target.contains(' ') && target.contains('_') => rest,
        _ => message.trim(),
    };
    Some(message.to_string())
}

/// A fresh run id: wall-clock nanoseconds mixed with the process id, never 0.
pub fn new_run_id() -> u64 {
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    let mixed = (nanos ^ (u64::from(std::process::id()) << 40)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    (mixed >> 16).max(1)
}

/// Where the process binaries are: beside the running `yamor`.
pub fn binary_dir() -> Result<PathBuf, RunError> {
    let exe = std::env::current_exe().map_err(|e| RunError::CurrentExe(e.to_string()))?;
    let dir = exe
        .parent()
        .ok_or_else(|| RunError::CurrentExe(exe.display().to_string()))?
        .to_path_buf();
    for name in BINARIES {
        if !dir.join(name).is_file() {
            return Err(RunError::MissingBinary { name, dir });
        }
    }
    Ok(dir)
}

/// How often a master that crashed unplanned is started again over a run.
pub const MASTER_RESTARTS: u32 = 3;

/// The process `name` of a run, running its binary from `binaries`.
fn process(name: ProcessName, binaries: &Path, role: Role) -> ProcessSpec {
    ProcessSpec::new(name.to_string(), binaries.join(name.binary()), role)
}

/// The processes of a run of `scenario` in `run_dir`: the physics server (the clock), the
/// master, and one module process per module.
pub fn plan(scenario: &Scenario, run_id: u64, run_dir: &Path, binaries: &Path) -> RunPlan {
    let mut processes = vec![
        process(ProcessName::PhysicsServer, binaries, Role::Clock),
        // A crashed master is started again: it resumes from its checkpoint. Each scheduled
        // death has its restart, on top of those for unplanned crashes.
        process(ProcessName::Master, binaries, Role::Participant).restart(
            RestartPolicy::OnFailure {
                max_restarts: MASTER_RESTARTS + scenario.faults.master.len() as u32,
            },
        ),
    ];
    for i in 0..scenario.robot.len() {
        let spec = process(ProcessName::Module(i), binaries, Role::Participant)
            .args(["--module".to_string(), i.to_string()]);
        // A module the scenario kills and brings back is started again after its death; the
        // new process waits for its restart tick.
        processes.push(if scenario.faults.restart(i).is_some() {
            spec.restart(RestartPolicy::OnFailure { max_restarts: 1 })
        } else {
            spec
        });
    }
    RunPlan::new(run_id, run_dir, processes)
}

/// What a multi-process run produced.
#[derive(Debug)]
pub struct RunResult {
    /// The physics server's summary.
    pub summary: Summary,
    /// How every process ended.
    pub outcome: RunOutcome,
}

/// Runs `scenario` as processes, writing the run directory `out`.
pub fn run_processes(
    scenario: &Scenario,
    scenario_file: &Path,
    out: &Path,
    progress: &ProgressBar,
) -> Result<RunResult, RunError> {
    let binaries = binary_dir()?;
    let run_id = new_run_id();
    // The longest root a run id can give (12 hex digits), so that no run fails by chance.
    let longest = BusDomain::for_run(u64::MAX >> 16).root;
    let len = longest.as_os_str().len();
    if len > MAX_BUS_ROOT {
        return Err(RunError::BusRootTooLong { root: longest, len });
    }
    let dir = RunDir::create(out)?;
    let plan = plan(scenario, run_id, dir.path(), &binaries);
    let info = RunInfo {
        command: "run".into(),
        scenario_file: Some(scenario_file.to_path_buf()),
        robot_file: scenario.robot_path.clone(),
        seed: scenario.file.seed,
        duration: scenario.file.duration,
        run_id: Some(run_id),
        bus_prefix: Some(plan.bus.prefix.clone()),
        bus_root: Some(plan.bus.root.clone()),
        status: Some(RunStatus::Running),
        reason: None,
    };
    dir.record_run(
        &info,
        || supervise_run(scenario, &dir, &plan, progress),
        |r| r.outcome.interrupted,
    )
}

/// The supervised run of [`run_processes`], `run.toml` written.
fn supervise_run(
    scenario: &Scenario,
    dir: &RunDir,
    plan: &RunPlan,
    progress: &ProgressBar,
) -> Result<RunResult, RunError> {
    dir.write_robot(&scenario.robot)?;
    dir.write_scenario(scenario)?;
    // The supervisor's routine lines (every start and exit) go to the run's own log.
    let supervisor_log = dir.path().join("logs/supervisor.log");
    if let Err(e) = crate::console::log_run_to(&supervisor_log) {
        tracing::warn!("cannot write {}: {e}", supervisor_log.display());
    }
    progress.set_length(scenario.ticks());
    let done = Arc::new(AtomicBool::new(false));
    let watcher = watch_progress(dir.path().to_path_buf(), progress.clone(), done.clone());
    let outcome = supervise(plan, |event| match event {
        SupervisorEvent::Exited(exit) if !exit.success() => {
            tracing::warn!(name = %exit.name, pid = exit.pid, "process ended: {exit}");
        }
        SupervisorEvent::Started { name, pid, .. } => tracing::debug!(%name, pid, "started"),
        _ => {}
    });
    done.store(true, Ordering::SeqCst);
    let _ = watcher.join();
    progress.finish_and_clear();
    let outcome = outcome?;
    let summary = Summary::read(dir.path());
    if !outcome.clock.success() {
        let log = dir.path().join("logs/physics-server.log");
        return Err(RunError::ServerFailed {
            status: outcome.clock.to_string(),
            reason: last_error(&log),
            log,
        });
    }
    // Every process has ended: their counts of rejected messages join the server's summary.
    let summary = summary
        .map_err(RunError::NoSummary)?
        .with_rejections(protocol::rejections::read(dir.path()));
    summary.write(dir.path()).map_err(RunError::Summary)?;
    crate::world_figure::write(dir.path())?;
    Ok(RunResult { summary, outcome })
}

/// A file the run appends to, followed from where it was last read.
struct Follow {
    path: PathBuf,
    offset: u64,
    lines: u64,
    last_line: String,
    partial: String,
}

impl Follow {
    fn new(path: PathBuf) -> Follow {
        Follow {
            path,
            offset: 0,
            lines: 0,
            last_line: String::new(),
            partial: String::new(),
        }
    }

    /// Reads what was appended since the last call.
    fn read(&mut self) {
        use std::io::{Read, Seek, SeekFrom};
        let Ok(mut file) = std::fs::File::open(&self.path) else {
            return;
        };
        let mut buffer = Vec::new();
        if file.seek(SeekFrom::Start(self.offset)).is_err()
            || file.read_to_end(&mut buffer).is_err()
        {
            return;
        }
        self.offset += buffer.len() as u64;
        self.partial.push_str(&String::from_utf8_lossy(&buffer));
        while let Some(end) = self.partial.find('\n') {
            self.last_line = self.partial[..end].to_string();
            self.partial.drain(..=end);
            self.lines += 1;
        }
    }
}

/// Follows the telemetry file's length to move the progress bar, and the optimiser's
/// evaluations (if the run optimises) for its message.
fn watch_progress(
    run_dir: PathBuf,
    progress: ProgressBar,
    done: Arc<AtomicBool>,
) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        let mut telemetry = Follow::new(RunFile::Telemetry.path(&run_dir));
        let mut evaluations = Follow::new(RunFile::Evaluations.path(&run_dir));
        while !done.load(Ordering::SeqCst) {
            telemetry.read();
            progress.set_position(telemetry.lines.saturating_sub(1));
            evaluations.read();
            if let Some(p) = OptimizationProgress::from_row(&evaluations.last_line) {
                progress.set_message(p.to_string());
            }
            std::thread::sleep(Duration::from_millis(250));
        }
    })
}
