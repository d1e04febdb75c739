//! A task's shard: its result (or its run's error) as postcard, written to a file beside and
//! renamed into place, so that a shard which exists is complete. It is the "complete" marker of
//! a run directory: written last, after everything else the run leaves there.

use super::{ExecutorError, TaskResult};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::Path;

/// Writes `result` to `path` atomically (creating the folder).
pub fn write<T: Serialize>(path: &Path, result: &TaskResult<T>) -> Result<(), ExecutorError> {
    let error = |message: String| ExecutorError::Write {
        path: path.to_path_buf(),
        message,
    };
    if let Some(folder) = path.parent() {
        std::fs::create_dir_all(folder).map_err(|e| error(e.to_string()))?;
    }
    let bytes = postcard::to_allocvec(result).map_err(|e| error(e.to_string()))?;
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| error(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(|e| error(e.to_string()))
}

/// The shard at `path`: `None` if there is none, or if it cannot be decoded (a shard of another
/// version of yamor: the task is run again).
pub fn read<T: DeserializeOwned>(path: &Path) -> Option<TaskResult<T>> {
    let bytes = std::fs::read(path).ok()?;
    match postcard::from_bytes(&bytes) {
        Ok(result) => Some(result),
        Err(e) => {
            tracing::warn!(shard = %path.display(), error = %e, "undecodable shard: running its task again");
            None
        }
    }
}

/// The complete result at `path`, if there is one; a shard holding a run's error is removed,
/// so that its task runs again.
pub fn complete<T: DeserializeOwned>(path: &Path) -> Option<T> {
    match read::<T>(path)? {
        Ok(value) => Some(value),
        Err(_) => {
            let _ = std::fs::remove_file(path);
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::RunFailure;

    #[test]
    fn a_shard_written_when_a_failure_was_a_plain_string_reads_as_that_failure() {
        let dir = tempfile::tempdir().expect("dir");
        let path = dir.path().join("result.postcard");
        let old: Result<u8, String> = Err("the master failed".into());
        std::fs::write(&path, postcard::to_allocvec(&old).expect("encode")).expect("write");
        assert_eq!(
            read::<u8>(&path),
            Some(Err(RunFailure::new("the master failed")))
        );
    }

    #[test]
    fn a_shard_reads_back_bit_for_bit_and_an_error_shard_is_not_complete() {
        let dir = tempfile::tempdir().expect("dir");
        let path = dir.path().join("a/b/result.postcard");
        let value = (0.1_f64 + 0.2, vec![f64::MIN_POSITIVE, -0.0]);
        write(&path, &Ok(value.clone())).expect("write");
        let back: (f64, Vec<f64>) = complete(&path).expect("complete");
        assert_eq!(back.0.to_bits(), value.0.to_bits());
        assert_eq!(back.1[1].to_bits(), (-0.0_f64).to_bits());
        write::<u8>(&path, &Err(RunFailure::new("it failed"))).expect("write");
        assert_eq!(read::<u8>(&path), Some(Err(RunFailure::new("it failed"))));
        assert_eq!(complete::<u8>(&path), None);
        assert!(
            !path.exists(),
            "an error shard is removed, so its task runs again"
        );
    }
}
