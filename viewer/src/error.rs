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

/// Encoding a picture (PNG, GIF) failed.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    #[error("PNG encoding failed: {0}")]
    Png(#[from] png::EncodingError),
    #[error("GIF encoding failed: {0}")]
    Gif(#[from] gif::EncodingError),
    #[error("cannot write the picture: {0}")]
    Io(#[from] std::io::Error),
    #[error("a GIF's {what} of {px} px is too large (at most 65535 px)")]
    TooLarge { what: &'static str, px: u32 },
    #[error("GIF frames must all be {expected:?} px; this one is {got:?}")]
    FrameSize {
        expected: (u32, u32),
        got: (u32, u32),
    },
    #[error("no frames to write")]
    NoFrames,
}
