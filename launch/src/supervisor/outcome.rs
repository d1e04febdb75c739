//! What a run reports: events while it goes on, and its outcome at the end.

use super::spec::Role;
use std::fmt;
use std::time::Duration;

/// How a process came to end, from the supervisor's point of view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExitHow {
    /// Before the supervisor signalled it: it ended on its own, crashed, or was killed by
    /// someone else (fault injection).
    Voluntary,
    /// After the supervisor's SIGINT (the Clock, when the run was interrupted).
    Interrupted,
    /// After the supervisor's SIGTERM.
    Terminated,
    /// After the supervisor's SIGKILL.
    Killed,
}

impl fmt::Display for ExitHow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ExitHow::Voluntary => "on its own",
            ExitHow::Interrupted => "after SIGINT",
            ExitHow::Terminated => "after SIGTERM",
            ExitHow::Killed => "after SIGKILL",
        })
    }
}

/// The end of one process instance (a restarted participant has one per instance).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProcessExit {
    pub name: String,
    pub pid: u32,
    pub role: Role,
    /// Which instance: 0 for the first, n for the n-th restart.
    pub restart: u32,
    /// Exit code, when it exited.
    pub status: Option<i32>,
    /// Signal number, when a signal ended it.
    pub signal: Option<i32>,
    pub how: ExitHow,
    /// Ended on its own ([`ExitHow::Voluntary`]) with a non-zero code or by a signal.
    pub crashed: bool,
    /// When, since the supervisor started.
    pub at: Duration,
}

impl ProcessExit {
    /// Exited with code 0.
    pub fn success(&self) -> bool {
        self.status == Some(0)
    }
}

/// Rust's exit code after a panic in the main thread.
const PANIC_EXIT_CODE: i32 = 101;

/// The name of a signal a process of a run may end by ("SIGSEGV"), or `None`.
fn signal_name(signal: i32) -> Option<&'static str> {
    Some(match signal {
        libc::SIGINT => "SIGINT",
        libc::SIGILL => "SIGILL",
        libc::SIGABRT => "SIGABRT",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        libc::SIGKILL => "SIGKILL",
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGPIPE => "SIGPIPE",
        libc::SIGTERM => "SIGTERM",
        _ => return None,
    })
}

/// Whether `signal` is one a process raises on itself by a fault of its own (a crash), as
/// against one sent to it (a kill).
fn is_crash_signal(signal: i32) -> bool {
    [
        libc::SIGILL,
        libc::SIGABRT,
        libc::SIGBUS,
        libc::SIGFPE,
        libc::SIGSEGV,
    ]
    .contains(&signal)
}

/// Says what happened in words: an exit code is the process's own verdict (an error it
/// reported, or a panic), a signal is a crash (SIGSEGV, SIGABRT, ...) or a kill from outside.
impl fmt::Display for ProcessExit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (pid {}) ", self.name, self.pid)?;
        let signal = |sig: i32| match signal_name(sig) {
            Some(name) => format!("signal {sig} ({name})"),
            None => format!("signal {sig}"),
        };
        match (self.status, self.signal, self.how) {
            (Some(0), _, how) => write!(f, "exited with code 0 {how}"),
            (Some(PANIC_EXIT_CODE), _, ExitHow::Voluntary) => {
                write!(f, "panicked (exit code {PANIC_EXIT_CODE})")
            }
            (Some(code), _, ExitHow::Voluntary) => {
                write!(
                    f,
                    "exited on its own with code {code}, an error it reported"
                )
            }
            (Some(code), _, how) => write!(f, "exited with code {code} {how}"),
            (None, Some(sig), ExitHow::Voluntary) if is_crash_signal(sig) => {
                write!(f, "crashed: ended by {}", signal(sig))
            }
            (None, Some(sig), ExitHow::Voluntary) => write!(
                f,
                "was ended by {} that the supervisor did not send",
                signal(sig)
            ),
            (None, Some(sig), how) => write!(f, "was ended by {} {how}", signal(sig)),
            (None, None, _) => write!(f, "was never reaped"),
        }
    }
}

/// What happened, as it happens; progress display is the caller's business.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum SupervisorEvent {
    /// A process was spawned (`restart` is 0 for the first instance).
    Started {
        name: String,
        pid: u32,
        restart: u32,
    },
    /// A process ended (during the run or during the stop ladder).
    Exited(ProcessExit),
    /// A crashed participant could not be respawned; it stays down.
    RestartFailed { name: String, error: String },
    /// The supervisor received SIGINT/SIGTERM (`signal`) or a [`super::StopHandle::stop`]
    /// (`None`). The first asks the Clock to end the run; one arriving during the stop ladder
    /// skips the rest of it to SIGKILL.
    Interrupted { signal: Option<i32> },
    /// The Clock ended (or the run was interrupted): the stop ladder begins.
    Stopping,
    /// The ladder sent `signal` to a process that was still running.
    Signalled { name: String, pid: u32, signal: i32 },
    /// The run's bus resources and registry entry were removed.
    CleanedUp { removed_bus_entries: usize },
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunOutcome {
    pub run_id: u64,
    /// The Clock's exit: the run's own verdict (`clock.success()`).
    pub clock: ProcessExit,
    /// Every process instance's exit, in the order they ended (the Clock included).
    pub exits: Vec<ProcessExit>,
    /// The run was ended by a signal to the supervisor (or a [`super::StopHandle`]).
    pub interrupted: bool,
    /// Shared-memory files and bus-root entries removed at the end.
    pub removed_bus_entries: usize,
    /// Wall time from the call to [`super::supervise`] to the end of the cleanup.
    pub wall: Duration,
}

impl RunOutcome {
    /// The exits of the process named `name`, oldest first.
    pub fn exits_of<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a ProcessExit> + 'a {
        self.exits.iter().filter(move |e| e.name == name)
    }

    /// The processes that crashed during the run.
    pub fn crashed(&self) -> impl Iterator<Item = &ProcessExit> {
        self.exits.iter().filter(|e| e.crashed)
    }
}
