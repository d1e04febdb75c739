//! A CSV file written in whole rows and flushed every few rows, so a killed run keeps its record:
//! the common part of `telemetry.csv` and `poses.csv`.
//!
//! Rows are collected in memory and written every `flush_every` rows with one `write_all`. If a
//! write fails (a full disk), the file is cut back to the last whole row written before: the file
//! never ends in a partial row, whatever stopped the run.

use std::io::{self, Seek, SeekFrom, Write};

/// A writer whose end can be cut back to a length (the file's last whole row).
pub trait CutBack: Write {
    /// Shortens the output to `len` bytes and continues writing there.
    fn cut_back(&mut self, len: u64) -> io::Result<()>;
}

impl CutBack for std::fs::File {
    fn cut_back(&mut self, len: u64) -> io::Result<()> {
        self.set_len(len)?;
        self.seek(SeekFrom::Start(len)).map(|_| ())
    }
}

impl CutBack for Vec<u8> {
    fn cut_back(&mut self, len: u64) -> io::Result<()> {
        self.truncate(usize::try_from(len).unwrap_or(usize::MAX));
        Ok(())
    }
}

impl CutBack for io::Sink {
    fn cut_back(&mut self, _len: u64) -> io::Result<()> {
        Ok(())
    }
}

/// A CSV file after its header: rows are built in one reused line buffer.
pub struct CsvRows<W: CutBack> {
    out: W,
    line: String,
    /// Whole rows not written yet.
    pending: Vec<u8>,
    /// Bytes of whole rows in the file.
    committed: u64,
    rows: u64,
    flush_every: u64,
}

impl<W: CutBack> CsvRows<W> {
    /// Writes `header` as the first line; rows are written every `flush_every` rows.
    pub fn new(out: W, header: &str, flush_every: u64) -> io::Result<Self> {
        let mut csv = CsvRows {
            out,
            line: String::new(),
            pending: Vec::new(),
            committed: 0,
            rows: 0,
            flush_every: flush_every.max(1),
        };
        csv.pending.extend_from_slice(header.as_bytes());
        csv.pending.push(b'\n');
        csv.commit()?;
        Ok(csv)
    }

    /// The next row, empty, to be written into (writing into a `String` cannot fail).
    pub fn start(&mut self) -> &mut String {
        self.line.clear();
        &mut self.line
    }

    /// Ends the row [`Self::start`] began: appends it to the file (every `flush_every` rows).
    pub fn end(&mut self) -> io::Result<()> {
        self.pending.extend_from_slice(self.line.as_bytes());
        self.pending.push(b'\n');
        self.rows += 1;
        if self.rows.is_multiple_of(self.flush_every) {
            self.commit()?;
        }
        Ok(())
    }

    /// Writes the pending rows in one call; on failure cuts the file back to its last whole row.
    fn commit(&mut self) -> io::Result<()> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let written = self
            .out
            .write_all(&self.pending)
            .and_then(|()| self.out.flush());
        if let Err(e) = written {
            // Best effort: the write's error is the one to report.
            let _ = self.out.cut_back(self.committed);
            self.pending.clear();
            return Err(e);
        }
        self.committed += self.pending.len() as u64;
        self.pending.clear();
        Ok(())
    }

    /// Writes what is pending and returns the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.commit()?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts the writes it is asked for.
    struct Counting(Vec<u8>, usize);

    impl Write for Counting {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.1 += 1;
            self.0.write(buf)
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    impl CutBack for Counting {
        fn cut_back(&mut self, len: u64) -> io::Result<()> {
            self.0.cut_back(len)
        }
    }

    /// A disk that holds `room` bytes: a write beyond writes what fits, then fails.
    struct Full {
        data: Vec<u8>,
        room: usize,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            let free = self.room - self.data.len();
            if free == 0 {
                return Err(io::Error::from_raw_os_error(28)); // ENOSPC
            }
            let n = buf.len().min(free);
            self.data.extend_from_slice(&buf[..n]);
            Ok(n)
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    impl CutBack for Full {
        fn cut_back(&mut self, len: u64) -> io::Result<()> {
            self.data.cut_back(len)
        }
    }

    #[test]
    fn rows_follow_the_header_and_every_third_row_is_written_in_one_call() {
        let mut csv = CsvRows::new(Counting(Vec::new(), 0), "a,b", 3).expect("header");
        for i in 0..7 {
            use std::fmt::Write as _;
            let _ = write!(csv.start(), "{i},{}", i * 2);
            csv.end().expect("row");
        }
        let out = csv.finish().expect("finish");
        assert_eq!(
            String::from_utf8(out.0).expect("utf8"),
            "a,b\n0,0\n1,2\n2,4\n3,6\n4,8\n5,10\n6,12\n"
        );
        // The header, rows 1-3, rows 4-6, and row 7 at the end.
        assert_eq!(out.1, 4);
    }

    #[test]
    fn on_a_full_disk_the_file_is_cut_back_to_its_last_whole_row() {
        for room in 9..40 {
            let Ok(mut csv) = CsvRows::new(
                Full {
                    data: Vec::new(),
                    room,
                },
                "a,b",
                2,
            ) else {
                continue;
            };
            let mut failed = false;
            for i in 0..20 {
                use std::fmt::Write as _;
                let _ = write!(csv.start(), "{i},{}", i * 1000);
                if csv.end().is_err() {
                    failed = true;
                    break;
                }
            }
            assert!(failed, "room {room}: the disk never filled");
            let text = String::from_utf8(csv.out.data.clone()).expect("utf8");
            assert!(text.ends_with('\n'), "room {room}: {text:?}");
            for line in text.lines().skip(1) {
                assert_eq!(line.split(',').count(), 2, "room {room}: {text:?}");
            }
        }
    }
}
