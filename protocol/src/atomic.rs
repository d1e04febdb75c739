//! Small records written whole: a temporary file beside the record, renamed over it. A crash or
//! a full disk leaves the old record (or none), never a cut or empty one.

use std::io::{self, Write};
use std::path::Path;

/// Writes `bytes` to `path` atomically: into `<path>.tmp`, synced, then renamed over `path`. On
/// failure the temporary file is removed and `path` is left as it was.
pub fn write_whole(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut temporary = path.as_os_str().to_owned();
    temporary.push(".tmp");
    let temporary = Path::new(&temporary);
    let written = std::fs::File::create(temporary).and_then(|mut file| {
        file.write_all(bytes)?;
        file.sync_all()
    });
    let result = written.and_then(|()| std::fs::rename(temporary, path));
    if result.is_err() {
        let _ = std::fs::remove_file(temporary);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_is_replaced_whole_and_no_temporary_file_stays() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("r.toml");
        write_whole(&path, b"a = 1\n").expect("first");
        write_whole(&path, b"a = 2\n").expect("second");
        assert_eq!(std::fs::read(&path).expect("read"), b"a = 2\n");
        assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 1);
    }

    #[test]
    fn a_failed_write_leaves_the_old_record() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("r.toml");
        write_whole(&path, b"a = 1\n").expect("first");
        // A folder where the temporary file would go: the write fails.
        std::fs::create_dir(dir.path().join("r.toml.tmp")).expect("mkdir");
        assert!(write_whole(&path, b"a = 2\n").is_err());
        assert_eq!(std::fs::read(&path).expect("read"), b"a = 1\n");
    }
}
