//! How many messages each process of a run rejected (a wrong protocol version, run id or
//! sender, a malformed payload, a parameter out of range, a non-finite state), in the run
//! directory.
//!
//! Every process of `yamor run` adds its count to `rejected/<process>.toml` when it ends, and a
//! module or the master the scenario kills does so just before its death, so that the count of
//! every instance of a restarted process is kept. At the end of the run the supervisor sums
//! them into `summary.toml` (`rejected_messages`, and per process in its `[rejected]` table). A
//! process killed from outside (`yamor kill`, SIGKILL) cannot report: its log still has a
//! warning for each message it rejected.

use crate::atomic::write_whole;
use crate::run_files::{RecordError, RunFile};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Rejected messages per process name (`physics-server`, `master`, `module-<n>`).
pub type Rejections = BTreeMap<String, u64>;

/// One process's record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Count {
    /// Messages rejected by every instance of the process so far.
    rejected: u64,
}

fn file(dir: &Path, process: &str) -> PathBuf {
    RunFile::Rejected.path(dir).join(format!("{process}.toml"))
}

/// Adds `count` rejected messages to `process`'s record in the run directory `dir` (an earlier
/// instance's count, if any, is kept). The record is written whole.
pub fn add(dir: &Path, process: &str, count: u64) -> Result<(), RecordError> {
    let path = file(dir, process);
    let earlier = std::fs::read_to_string(&path)
        .ok()
        .and_then(|text| toml::from_str::<Count>(&text).ok())
        .map_or(0, |c| c.rejected);
    let text = toml::to_string(&Count {
        rejected: earlier + count,
    })
    .map_err(|source| RecordError::Encode {
        path: path.clone(),
        source,
    })?;
    let written = std::fs::create_dir_all(RunFile::Rejected.path(dir))
        .and_then(|()| write_whole(&path, text.as_bytes()));
    written.map_err(|source| RecordError::Write { path, source })
}

/// Every process's record in the run directory `dir` (none if no process reported).
pub fn read(dir: &Path) -> Rejections {
    let Ok(entries) = std::fs::read_dir(RunFile::Rejected.path(dir)) else {
        return Rejections::new();
    };
    entries
        .filter_map(Result::ok)
        .filter_map(|entry| {
            let name = entry.file_name().to_string_lossy().to_string();
            let process = name.strip_suffix(".toml")?.to_string();
            let text = std::fs::read_to_string(entry.path()).ok()?;
            let count: Count = toml::from_str(&text).ok()?;
            Some((process, count.rejected))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_counts_of_two_instances_of_a_process_add_up() {
        let dir = tempfile::tempdir().expect("temp dir");
        add(dir.path(), "module-3", 5).expect("written");
        add(dir.path(), "module-3", 2).expect("written");
        add(dir.path(), "master", 0).expect("written");
        let counts = read(dir.path());
        assert_eq!(counts.get("module-3"), Some(&7));
        assert_eq!(counts.get("master"), Some(&0));
        assert_eq!(counts.len(), 2);
    }
}
