//! Spawning one child: its environment, its own process group, and its stdout and stderr piped
//! line by line into `<run_dir>/logs/<name>.log`.

use super::error::SpawnError;
use super::outcome::{ExitHow, ProcessExit};
use super::spec::{ProcessSpec, Role, RunPlan};
use super::{ENV_BUS_PREFIX, ENV_BUS_ROOT, ENV_RUN_DIR, ENV_RUN_ID};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::io::{AsyncBufReadExt, AsyncRead, BufReader};
use tokio::task::JoinHandle;

/// A signal the supervisor sent, ordered by strength.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Sent {
    Int,
    Term,
    Kill,
}

impl Sent {
    pub fn number(self) -> i32 {
        match self {
            Sent::Int => libc::SIGINT,
            Sent::Term => libc::SIGTERM,
            Sent::Kill => libc::SIGKILL,
        }
    }
}

/// A log file shared by a child's two pipes and the supervisor's own notes. Every line is one
/// unbuffered write, so a killed run keeps its logs.
#[derive(Clone)]
struct Log {
    file: Arc<Mutex<File>>,
    name: Arc<str>,
}

impl Log {
    fn write(&self, bytes: &[u8]) {
        let mut file = self
            .file
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Err(e) = file.write_all(bytes) {
            tracing::warn!(process = %self.name, error = %e, "cannot write the process log");
        }
    }

    fn note(&self, text: &str) {
        self.write(format!("[yamor] {text}\n").as_bytes());
    }
}

/// One running process instance.
pub(super) struct Running {
    pub index: usize,
    pub name: String,
    pub role: Role,
    pub pid: u32,
    /// 0 for the first instance, n for the n-th restart.
    pub restart: u32,
    /// The strongest signal the supervisor sent it so far.
    pub sent: Option<Sent>,
    child: tokio::process::Child,
    log: Log,
    pipes: Vec<JoinHandle<()>>,
}

/// Spawns `plan.processes[index]`, its log in `logs`.
pub(super) fn spawn(
    plan: &RunPlan,
    index: usize,
    restart: u32,
    logs: &Path,
) -> Result<Running, SpawnError> {
    let spec: &ProcessSpec = &plan.processes[index];
    let path = logs.join(format!("{}.log", spec.name));
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|source| SpawnError::Log {
            name: spec.name.clone(),
            path: path.clone(),
            source,
        })?;
    let log = Log {
        file: Arc::new(Mutex::new(file)),
        name: spec.name.as_str().into(),
    };
    let mut cmd = tokio::process::Command::new(&spec.program);
    cmd.args(&spec.args)
        .envs(spec.env.iter().map(|(k, v)| (k, v)))
        .env(ENV_BUS_PREFIX, &plan.bus.prefix)
        .env(ENV_BUS_ROOT, &plan.bus.root)
        .env(ENV_RUN_ID, plan.run_id.to_string())
        .env(ENV_RUN_DIR, &plan.run_dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        // Its own group: the ladder's signals reach what it started too, and a Ctrl-C at the
        // terminal reaches only the supervisor, which forwards it to the Clock.
        .process_group(0)
        .kill_on_drop(true);
    die_with_parent(&mut cmd);
    let mut child = cmd.spawn().map_err(|source| SpawnError::Spawn {
        name: spec.name.clone(),
        program: spec.program.clone(),
        source,
    })?;
    let Some(pid) = child.id() else {
        return Err(SpawnError::NoPid {
            name: spec.name.clone(),
            program: spec.program.clone(),
        });
    };
    let again = if restart > 0 {
        format!(" (restart {restart})")
    } else {
        String::new()
    };
    log.note(&format!(
        "started {} pid {pid}{again}",
        spec.program.display()
    ));
    let mut pipes = Vec::with_capacity(2);
    if let Some(out) = child.stdout.take() {
        pipes.push(tokio::spawn(pipe(out, log.clone())));
    }
    if let Some(err) = child.stderr.take() {
        pipes.push(tokio::spawn(pipe(err, log.clone())));
    }
    tracing::info!(process = %spec.name, pid, program = %spec.program.display(), restart, "started");
    Ok(Running {
        index,
        name: spec.name.clone(),
        role: spec.role,
        pid,
        restart,
        sent: None,
        child,
        log,
        pipes,
    })
}

/// Whether `spec.program` names an executable file: as a path when it has a `/`, else in the
/// `PATH` the child will see. Checked for every process before the first spawn, so a typo does
/// not start (and stop) the physics server.
pub(super) fn findable(spec: &ProcessSpec) -> bool {
    use std::os::unix::fs::PermissionsExt;
    let executable = |p: &Path| {
        std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    };
    if spec.program.components().count() > 1 || spec.program.is_absolute() {
        return executable(&spec.program);
    }
    let path = spec
        .env
        .iter()
        .rev()
        .find(|(k, _)| k == "PATH")
        .map(|(_, v)| v.clone())
        .or_else(|| std::env::var_os("PATH"))
        .unwrap_or_default();
    std::env::split_paths(&path).any(|dir| {
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".").to_path_buf()
        } else {
            dir
        };
        executable(&dir.join(&spec.program))
    })
}

/// Linux: the child gets SIGKILL if the supervisor's thread dies (even by SIGKILL), so a killed
/// supervisor leaves no module running; and its umask is 077, so that the files it creates
/// (the bus's shared memory among them) are readable and writable by the run's user only. The supervisor's runtime is single-threaded, on the
/// thread that called `supervise`, which outlives every child.
#[cfg(target_os = "linux")]
fn die_with_parent(cmd: &mut tokio::process::Command) {
    let parent = std::process::id();
    // SAFETY: the closure runs between fork and exec and only makes async-signal-safe calls
    // (umask, prctl, getppid, _exit); it allocates nothing.
    unsafe {
        cmd.pre_exec(move || {
            // What the run's processes create is theirs alone (docs/security.md).
            libc::umask(0o077);
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if u32::try_from(libc::getppid()).ok() != Some(parent) {
                libc::_exit(1);
            }
            Ok(())
        });
    }
}

#[cfg(not(target_os = "linux"))]
fn die_with_parent(_cmd: &mut tokio::process::Command) {}

async fn pipe<R: AsyncRead + Unpin>(reader: R, log: Log) {
    let mut reader = BufReader::new(reader);
    let mut line = Vec::with_capacity(256);
    loop {
        line.clear();
        match reader.read_until(b'\n', &mut line).await {
            Ok(0) => break,
            Ok(_) => {
                if line.last() != Some(&b'\n') {
                    line.push(b'\n');
                }
                log.write(&line);
            }
            Err(e) => {
                log.note(&format!("cannot read the process output: {e}"));
                break;
            }
        }
    }
}

impl Running {
    /// Sends `sig` to the process group (the process itself if that fails). The process is not
    /// reaped yet (the supervisor reaps on its own thread and forgets reaped processes), so its
    /// pid cannot have been reused.
    pub fn signal(&mut self, sig: Sent) {
        let (Ok(pid), n) = (libc::pid_t::try_from(self.pid), sig.number()) else {
            return;
        };
        // SAFETY: plain syscalls on a pid we own and have not reaped.
        let ok = unsafe { libc::killpg(pid, n) == 0 || libc::kill(pid, n) == 0 };
        if !ok {
            let e = std::io::Error::last_os_error();
            tracing::debug!(process = %self.name, pid, signal = n, error = %e, "signal not sent");
        }
        self.log.note(&format!("supervisor sent signal {n}"));
        self.sent = self.sent.max(Some(sig));
    }

    /// Reaps the process if it has exited.
    pub fn try_reap(&mut self) -> Option<ExitStatus> {
        match self.child.try_wait() {
            Ok(status) => status,
            Err(e) => {
                tracing::warn!(process = %self.name, pid = self.pid, error = %e, "cannot wait");
                None
            }
        }
    }

    /// The record of this instance's end, noted in its log.
    pub fn exit(&self, status: Option<ExitStatus>, at: Duration) -> ProcessExit {
        let how = match self.sent {
            None => ExitHow::Voluntary,
            Some(Sent::Int) => ExitHow::Interrupted,
            Some(Sent::Term) => ExitHow::Terminated,
            Some(Sent::Kill) => ExitHow::Killed,
        };
        let code = status.and_then(|s| s.code());
        let signal = status.and_then(|s| s.signal());
        let exit = ProcessExit {
            name: self.name.clone(),
            pid: self.pid,
            role: self.role,
            restart: self.restart,
            status: code,
            signal,
            how,
            crashed: how == ExitHow::Voluntary && code != Some(0),
            at,
        };
        self.log.note(&exit.to_string());
        exit
    }

    /// After the reap: kills what the process may have left in its group, and hands back the log
    /// pipes to be drained.
    pub fn finish(self) -> Vec<JoinHandle<()>> {
        if let Ok(pid) = libc::pid_t::try_from(self.pid) {
            // SAFETY: a plain syscall. While members remain, the group id cannot be reused;
            // with none left this is ESRCH (unless, within these microseconds, a new process
            // took the pid and made itself a group leader).
            unsafe { libc::killpg(pid, libc::SIGKILL) };
        }
        self.pipes
    }
}
