//! The registry of live runs behind `yamor ps`: one small TOML file per run,
//! `<registry>/<run_id>.toml`, written by the run's supervisor and removed at its end.

use protocol::bus::BusDomain;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// Environment variable that moves the registry (tests isolate themselves with it).
pub const ENV_RUNS_DIR: &str = "YAMOR_RUNS_DIR";

/// `$YAMOR_RUNS_DIR`, or `<tmp>/yamor-runs`.
pub fn default_dir() -> PathBuf {
    match std::env::var_os(ENV_RUNS_DIR) {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => std::env::temp_dir().join("yamor-runs"),
    }
}

/// One process of a live run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LiveProcess {
    pub name: String,
    pub pid: u32,
    /// `clock` or `participant`.
    pub role: String,
    /// Whether the pid answered `kill(pid, 0)` when the registry was read (not stored).
    #[serde(skip)]
    pub alive: bool,
}

/// A run as registered by its supervisor.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LiveRun {
    pub run_id: u64,
    pub run_dir: PathBuf,
    pub bus_prefix: String,
    pub bus_root: PathBuf,
    pub supervisor_pid: u32,
    /// Seconds since the Unix epoch.
    pub started_unix: u64,
    #[serde(default, rename = "process")]
    pub processes: Vec<LiveProcess>,
}

impl LiveRun {
    /// How many of its processes were alive when read.
    pub fn alive(&self) -> usize {
        self.processes.iter().filter(|p| p.alive).count()
    }
}

/// The registry entry could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RegistryError {
    #[error("run {run_id} is already live (supervisor pid {pid}, {path})")]
    InUse {
        run_id: u64,
        pid: u32,
        path: PathBuf,
    },
    #[error("cannot write the run registry {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot encode the run registry entry {path}: {message}")]
    Encode { path: PathBuf, message: String },
}

/// The file of run `run_id` in `registry`.
pub fn entry_path(registry: &Path, run_id: u64) -> PathBuf {
    registry.join(format!("{run_id}.toml"))
}

/// Seconds since the Unix epoch (0 for a clock before 1970).
pub fn now_unix() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// Fails if `run_id` is registered by a live supervisor (this process included: another thread
/// may be supervising it); an entry of a dead supervisor is stale and will be overwritten.
pub fn check_free(registry: &Path, run_id: u64) -> Result<(), RegistryError> {
    let path = entry_path(registry, run_id);
    if let Some(old) = read_entry(&path)
        && pid_alive(old.supervisor_pid)
    {
        return Err(RegistryError::InUse {
            run_id,
            pid: old.supervisor_pid,
            path,
        });
    }
    Ok(())
}

/// Writes (or rewrites) the entry of `run` atomically: a temporary file, then a rename.
pub fn write(registry: &Path, run: &LiveRun) -> Result<PathBuf, RegistryError> {
    let path = entry_path(registry, run.run_id);
    let io = |source| RegistryError::Io {
        path: path.clone(),
        source,
    };
    std::fs::create_dir_all(registry).map_err(io)?;
    let text = toml::to_string(run).map_err(|e| RegistryError::Encode {
        path: path.clone(),
        message: e.to_string(),
    })?;
    let tmp = registry.join(format!(".{}.toml.tmp", run.run_id));
    std::fs::write(&tmp, text).map_err(io)?;
    std::fs::rename(&tmp, &path).map_err(io)?;
    Ok(path)
}

/// Whether a process with this pid exists and runs (EPERM counts as alive). A zombie is not
/// alive: it has exited and holds nothing, it only waits to be reaped (for the children of a
/// killed supervisor, by whoever adopted them, which may take seconds).
pub fn pid_alive(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    if pid <= 0 {
        return false;
    }
    // SAFETY: kill with signal 0 only checks that the process exists and may be signalled.
    let rc = unsafe { libc::kill(pid, 0) };
    let exists = rc == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM);
    exists && !zombie(pid)
}

/// Whether `/proc/<pid>/stat` says the process has exited (state `Z` zombie or `X` dead).
fn zombie(pid: libc::pid_t) -> bool {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return false;
    };
    // "pid (comm) S ...": the name may hold spaces and parentheses, the state follows the last ')'.
    stat.rfind(')')
        .and_then(|i| stat[i + 1..].split_whitespace().next())
        .is_some_and(|state| state == "Z" || state == "X")
}

/// How long `yamor ps` waits for the processes of a run whose supervisor died to end (they get
/// SIGKILL with their parent's death, see `child::die_with_parent`) before it leaves them.
pub const ORPHAN_GRACE: std::time::Duration = std::time::Duration::from_secs(3);

fn read_entry(path: &Path) -> Option<LiveRun> {
    let text = std::fs::read_to_string(path).ok()?;
    match toml::from_str::<LiveRun>(&text) {
        Ok(run) => Some(run),
        Err(e) => {
            tracing::warn!(path = %path.display(), error = %e, "unreadable run registry entry");
            None
        }
    }
}

/// The live runs in `registry`, oldest first, each process marked alive or not. Entries whose
/// supervisor is dead are dropped and their files deleted, with their bus resources when none of
/// their processes is alive (orphans may still use them). Unreadable entries are skipped.
pub fn list_runs(registry: &Path) -> Vec<LiveRun> {
    let Ok(entries) = std::fs::read_dir(registry) else {
        return Vec::new();
    };
    let mut runs = Vec::new();
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') || !name.ends_with(".toml") {
            continue;
        }
        let Some(mut run) = read_entry(&path) else {
            continue;
        };
        if !pid_alive(run.supervisor_pid) {
            remove_stale(&path, &run);
            continue;
        }
        for p in &mut run.processes {
            p.alive = pid_alive(p.pid);
        }
        runs.push(run);
    }
    runs.sort_by_key(|r| (r.started_unix, r.run_id));
    runs
}

/// Deletes the entry of a run whose supervisor died, and its bus resources too when none of its
/// processes is left (they are the run's own; orphans still running keep them), waiting up to
/// [`ORPHAN_GRACE`] for them to die of their parent's death.
fn remove_stale(path: &Path, run: &LiveRun) {
    tracing::info!(run_id = run.run_id, path = %path.display(), "removing stale run entry");
    if let Err(e) = std::fs::remove_file(path) {
        tracing::warn!(path = %path.display(), error = %e, "cannot remove stale entry");
    }
    let until = std::time::Instant::now() + ORPHAN_GRACE;
    while run.processes.iter().any(|p| pid_alive(p.pid)) {
        if std::time::Instant::now() >= until {
            tracing::warn!(
                run_id = run.run_id,
                "processes of a dead supervisor still run: bus kept"
            );
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let bus = BusDomain {
        prefix: run.bus_prefix.clone(),
        root: run.bus_root.clone(),
    };
    match bus.remove_resources() {
        Ok(n) => tracing::info!(
            run_id = run.run_id,
            removed = n,
            "stale bus resources removed"
        ),
        Err(e) => tracing::warn!(run_id = run.run_id, error = %e, "cannot remove stale bus"),
    }
}

/// `yamor ps` output: one line per run, then one per process.
pub struct PsTable<'a>(pub &'a [LiveRun]);

impl fmt::Display for PsTable<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return writeln!(f, "no live runs");
        }
        let now = now_unix();
        writeln!(
            f,
            "{:<20} {:>10} {:>8} {:>7}  {:<10} RUN DIR",
            "RUN", "SUPERVISOR", "UPTIME", "ALIVE", "BUS"
        )?;
        for run in self.0 {
            let up = now.saturating_sub(run.started_unix);
            writeln!(
                f,
                "{:<20} {:>10} {:>8} {:>7}  {:<10} {}",
                run.run_id,
                run.supervisor_pid,
                format!("{}:{:02}", up / 60, up % 60),
                format!("{}/{}", run.alive(), run.processes.len()),
                run.bus_prefix,
                run.run_dir.display()
            )?;
            for p in &run.processes {
                let state = if p.alive { "alive" } else { "dead" };
                writeln!(
                    f,
                    "  {:<18} {:>10} {:>8} {:>7}",
                    p.name, p.pid, p.role, state
                )?;
            }
        }
        Ok(())
    }
}
