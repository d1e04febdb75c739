//! What to run: the processes of one run, their roles and restart policies, and the stop ladder.

use super::registry;
use protocol::bus::BusDomain;
use std::ffi::OsString;
use std::path::PathBuf;
use std::time::Duration;

/// What a process is to the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The physics server, owner of simulated time: when it exits, the run is over.
    Clock,
    /// Everyone else (module nodes, the master): supervised, but its exit does not end the run.
    Participant,
}

impl Role {
    /// `clock` or `participant`, as written to the run registry.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Clock => "clock",
            Role::Participant => "participant",
        }
    }
}

/// What the supervisor does when a participant ends during the run (dora-rs vocabulary).
///
/// Only participants are restarted, only while the run goes on (never during the stop ladder),
/// and only after a crash: a non-zero exit or a signal. The Clock is never restarted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RestartPolicy {
    /// Record the exit and go on without the process (fault injection relies on this).
    #[default]
    Never,
    /// Respawn a crashed process, at most `max_restarts` times over the run, after
    /// [`RESTART_DELAY`]. Its log file is appended to.
    OnFailure { max_restarts: u32 },
}

/// Pause between a crash and the respawn, so that a process failing at start-up does not spin.
pub const RESTART_DELAY: Duration = Duration::from_millis(100);

/// One process of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct ProcessSpec {
    /// Unique within the run; names the log file `logs/<name>.log` (e.g. `physics-server`,
    /// `module-3`, `master`): ASCII letters, digits, `-`, `_` and `.` only.
    pub name: String,
    /// The executable (looked up in `PATH` when it has no `/`).
    pub program: PathBuf,
    pub args: Vec<OsString>,
    /// Set on top of the supervisor's own environment; the `YAMOR_*` run variables
    /// ([`super::ENV_BUS_PREFIX`] etc.) are set last and win.
    pub env: Vec<(OsString, OsString)>,
    pub role: Role,
    pub restart: RestartPolicy,
}

impl ProcessSpec {
    /// A process without arguments, extra environment or restarts.
    pub fn new(name: impl Into<String>, program: impl Into<PathBuf>, role: Role) -> ProcessSpec {
        ProcessSpec {
            name: name.into(),
            program: program.into(),
            args: Vec::new(),
            env: Vec::new(),
            role,
            restart: RestartPolicy::Never,
        }
    }

    /// Appends arguments.
    pub fn args<I, S>(mut self, args: I) -> ProcessSpec
    where
        I: IntoIterator<Item = S>,
        S: Into<OsString>,
    {
        self.args.extend(args.into_iter().map(Into::into));
        self
    }

    /// Adds one environment variable.
    pub fn env(mut self, key: impl Into<OsString>, value: impl Into<OsString>) -> ProcessSpec {
        self.env.push((key.into(), value.into()));
        self
    }

    /// Sets the restart policy.
    pub fn restart(mut self, policy: RestartPolicy) -> ProcessSpec {
        self.restart = policy;
        self
    }
}

/// How the remaining processes are stopped once the Clock has ended (or the run was
/// interrupted): wait `grace` for them to exit on their own, send SIGTERM, wait `term`, send
/// SIGKILL, reap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StopLadder {
    /// Wait for voluntary exits after the Clock ended (and, on an interrupt, for the Clock to end
    /// after its SIGINT).
    pub grace: Duration,
    /// Wait after SIGTERM before SIGKILL.
    pub term: Duration,
}

impl Default for StopLadder {
    fn default() -> StopLadder {
        StopLadder {
            grace: Duration::from_secs(3),
            term: Duration::from_secs(2),
        }
    }
}

/// Everything [`super::supervise`] needs for one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPlan {
    pub run_id: u64,
    /// The run directory; the logs go to `<run_dir>/logs/`.
    pub run_dir: PathBuf,
    /// The run's own iceoryx2 domain, removed at the end.
    pub bus: BusDomain,
    /// Exactly one [`Role::Clock`]; the rest are participants, started in this order.
    pub processes: Vec<ProcessSpec>,
    pub stop: StopLadder,
    /// Where the live run is registered for `yamor ps` ([`registry::default_dir`] by default).
    pub registry: PathBuf,
}

impl RunPlan {
    /// A plan with the run's own bus domain, the default stop ladder and the default registry.
    pub fn new(run_id: u64, run_dir: impl Into<PathBuf>, processes: Vec<ProcessSpec>) -> RunPlan {
        RunPlan {
            run_id,
            run_dir: run_dir.into(),
            bus: BusDomain::for_run(run_id),
            processes,
            stop: StopLadder::default(),
            registry: registry::default_dir(),
        }
    }

    /// Checks the plan: exactly one Clock, unique names fit for a file name.
    pub fn validate(&self) -> Result<(), PlanError> {
        let mut clocks = self.processes.iter().filter(|p| p.role == Role::Clock);
        match (clocks.next(), clocks.next()) {
            (None, _) => return Err(PlanError::NoClock),
            (Some(a), Some(b)) => {
                return Err(PlanError::TwoClocks(a.name.clone(), b.name.clone()));
            }
            _ => {}
        }
        for (i, p) in self.processes.iter().enumerate() {
            let fits = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
            if p.name.is_empty() || p.name.starts_with('.') || !p.name.chars().all(fits) {
                return Err(PlanError::BadName(p.name.clone()));
            }
            if self.processes[..i].iter().any(|q| q.name == p.name) {
                return Err(PlanError::DuplicateName(p.name.clone()));
            }
        }
        Ok(())
    }

    /// The Clock process, if the plan has one.
    pub fn clock(&self) -> Option<&ProcessSpec> {
        self.processes.iter().find(|p| p.role == Role::Clock)
    }
}

/// A [`RunPlan`] that cannot be run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlanError {
    #[error("the run has no clock process (the physics server)")]
    NoClock,
    #[error("the run has two clock processes: {0} and {1}")]
    TwoClocks(String, String),
    #[error("two processes are named {0:?}")]
    DuplicateName(String),
    #[error("process name {0:?} is not a file name (use letters, digits, '-', '_', '.')")]
    BadName(String),
}
