//! What can go wrong reading a run or writing its pictures: always names the file.

use std::path::PathBuf;

/// Reading a run directory or writing a rendering or export failed.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    #[error("{}: {problem}", path.display())]
    File { path: PathBuf, problem: String },
    #[error("{}:{line}: {problem}", path.display())]
    Line {
        path: PathBuf,
        line: usize,
        problem: String,
    },
    #[error("{what}: {problem}")]
    Request { what: &'static str, problem: String },
}

impl ViewerError {
    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> ViewerError {
        ViewerError::File {
            path: path.to_path_buf(),
            problem: e.to_string(),
        }
    }
}
