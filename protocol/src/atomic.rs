//! Records written whole. Small records: a temporary file beside the record, renamed over it, so
//! a crash or a full disk leaves the old record (or none), never a cut or empty one. Appended CSV
//! rows: one write per row, cut back to the last whole row on failure.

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

/// Appends `row` and its newline to `file` (opened for appending) in one `write_all`; if that
/// fails (a full disk), the file is cut back to its length before, so it never ends mid-row.
pub fn append_row(file: &mut std::fs::File, row: &str) -> io::Result<()> {
    let before = file.metadata()?.len();
    let mut line = String::with_capacity(row.len() + 1);
    line.push_str(row);
    line.push('\n');
    let written = file.write_all(line.as_bytes()).and_then(|()| file.flush());
    if written.is_err() {
        let _ = file.set_len(before);
    }
    written
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_appended_with_their_newline() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("r.csv");
        std::fs::write(&path, "a,b\n").expect("header");
        let mut file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .expect("open");
        append_row(&mut file, "1,2").expect("row");
        append_row(&mut file, "3,4").expect("row");
        assert_eq!(
            std::fs::read_to_string(&path).expect("read"),
            "a,b\n1,2\n3,4\n"
        );
    }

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
