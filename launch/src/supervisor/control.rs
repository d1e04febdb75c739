//! Requests to a running supervisor from another `yamor` process (`yamor restart`): a file
//! `control/restart-<process>` in the run directory, which the supervisor picks up within
//! [`POLL`] and removes.

use std::path::{Path, PathBuf};
use std::time::Duration;

/// How often the supervisor looks for requests.
pub const POLL: Duration = Duration::from_millis(200);

fn folder(run_dir: &Path) -> PathBuf {
    run_dir.join("control")
}

/// The request file for restarting `process`.
pub fn restart_request(run_dir: &Path, process: &str) -> PathBuf {
    folder(run_dir).join(format!("restart-{process}"))
}

/// Asks the supervisor of the run in `run_dir` to start `process` again (if it is not running).
pub fn request_restart(run_dir: &Path, process: &str) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(folder(run_dir))?;
    let path = restart_request(run_dir, process);
    std::fs::write(&path, b"")?;
    Ok(path)
}

/// The processes whose restart was requested, removing the requests.
pub(super) fn take_restarts(run_dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(folder(run_dir)) else {
        return Vec::new();
    };
    let mut names = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        if let Some(process) = name.strip_prefix("restart-") {
            names.push(process.to_string());
            let _ = std::fs::remove_file(entry.path());
        }
    }
    names.sort();
    names
}
