//! Fault injection into a live run: `yamor kill RUN MODULE` and `yamor restart RUN MODULE`.
//!
//! RUN is the run directory (as given to `--out`, or its name), or the run id; MODULE is a module
//! id of the run's robot, `master`, or a process name such as `module-3`. The root module cannot
//! be killed (as in a scenario), and a running process cannot be restarted.

use crate::supervisor::{LiveRun, list_runs, registry, request_restart, restart_request};
use protocol::Robot;
use protocol::names::ProcessName;
use protocol::run_files::RunFile;
use std::path::Path;
use std::time::{Duration, Instant};

/// Fault injection failed.
#[derive(Debug, thiserror::Error)]
pub enum InjectError {
    #[error("no live run matches {} (see `yamor ps`)", protocol::quote::name(.0))]
    NoRun(String),
    #[error("cannot read the run's robot {path}: {message}")]
    Robot { path: String, message: String },
    #[error(
        "the run has no module {}; its modules are: {known}",
        protocol::quote::name(module)
    )]
    NoModule { module: String, known: String },
    #[error("{0} is not running in this run")]
    NotRunning(String),
    #[error(
        "cannot restart {name}: it is running (pid {pid}); kill it first (`yamor kill RUN MODULE`)"
    )]
    Running { name: String, pid: u32 },
    #[error(
        "module '{0}' is the root: it cannot fail (it holds the robot's frame), the same rule as \
         for a scenario's [faults]"
    )]
    Root(String),
    #[error("cannot signal {name} (pid {pid}): {message}")]
    Signal {
        name: String,
        pid: u32,
        message: String,
    },
    #[error("cannot ask the supervisor: {0}")]
    Request(String),
    #[error("the supervisor did not take the restart request within {0:?}")]
    NotTaken(Duration),
}

/// The live run `arg` names.
pub fn find_run(arg: &str) -> Result<LiveRun, InjectError> {
    let runs = list_runs(&registry::default_dir());
    let wanted = Path::new(arg);
    let canonical = std::fs::canonicalize(wanted).ok();
    runs.into_iter()
        .find(|r| {
            r.run_id.to_string() == arg
                || r.run_dir == wanted
                || canonical
                    .as_ref()
                    .is_some_and(|c| std::fs::canonicalize(&r.run_dir).is_ok_and(|d| &d == c))
                || r.run_dir.file_name().is_some_and(|n| n == arg)
        })
        .ok_or_else(|| InjectError::NoRun(arg.to_string()))
}

/// The process name of `module` in `run`: `master`, `module-<n>` as given, or the process of
/// the module with that id (robot files may not use `master` or `module-<n>` as ids, so the
/// forms never clash).
pub fn process_name(run: &LiveRun, module: &str) -> Result<String, InjectError> {
    if ProcessName::parse(module) == Some(ProcessName::Master) {
        return Ok(module.to_string());
    }
    let path = RunFile::Robot.path(&run.run_dir);
    let robot = Robot::load(&path).map_err(|e| InjectError::Robot {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let index = match ProcessName::parse(module) {
        Some(ProcessName::Module(i)) => Some(i).filter(|&i| i < robot.len()),
        Some(_) => None,
        None => robot.index_of(module),
    };
    let Some(index) = index else {
        return Err(InjectError::NoModule {
            module: module.to_string(),
            known: robot
                .modules
                .iter()
                .map(|m| m.id.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        });
    };
    if robot.modules[index].parent().is_none() {
        // The same rule as a scenario's [faults] section (protocol::fault::FaultSchedule).
        return Err(InjectError::Root(robot.modules[index].id.clone()));
    }
    Ok(ProcessName::Module(index).to_string())
}

/// SIGKILLs `name` in `run`; returns its pid.
pub fn kill(run: &LiveRun, name: &str) -> Result<u32, InjectError> {
    let process = run
        .processes
        .iter()
        .find(|p| p.name == name && p.alive)
        .ok_or_else(|| InjectError::NotRunning(name.to_string()))?;
    // SAFETY: kill(2) with a pid from the run registry, which lists only live processes of the
    // run (checked by `alive`).
    let r = unsafe { libc::kill(process.pid as i32, libc::SIGKILL) };
    if r != 0 {
        return Err(InjectError::Signal {
            name: name.to_string(),
            pid: process.pid,
            message: std::io::Error::last_os_error().to_string(),
        });
    }
    Ok(process.pid)
}

/// Asks the run's supervisor to start `name` again and waits until it took the request. A
/// process that is running is not restarted: that is an error.
pub fn restart(run: &LiveRun, name: &str, timeout: Duration) -> Result<(), InjectError> {
    if let Some(p) = run.processes.iter().find(|p| p.name == name && p.alive) {
        return Err(InjectError::Running {
            name: name.to_string(),
            pid: p.pid,
        });
    }
    request_restart(&run.run_dir, name).map_err(|e| InjectError::Request(e.to_string()))?;
    let until = Instant::now() + timeout;
    while restart_request(&run.run_dir, name).exists() {
        if Instant::now() > until {
            return Err(InjectError::NotTaken(timeout));
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    Ok(())
}
