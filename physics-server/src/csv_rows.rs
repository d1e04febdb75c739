//! A CSV file written one row at a time and flushed every few rows, so a killed run keeps its
//! record: the common part of `telemetry.csv` and `poses.csv`.

use std::io::{self, Write};

/// A CSV file after its header: rows are built in one reused line buffer.
pub struct CsvRows<W: Write> {
    out: W,
    line: String,
    rows: u64,
    flush_every: u64,
}

impl<W: Write> CsvRows<W> {
    /// Writes `header` as the first line; the file is flushed every `flush_every` rows.
    pub fn new(mut out: W, header: &str, flush_every: u64) -> io::Result<Self> {
        writeln!(out, "{header}")?;
        Ok(CsvRows {
            out,
            line: String::new(),
            rows: 0,
            flush_every: flush_every.max(1),
        })
    }

    /// The next row, empty, to be written into (writing into a `String` cannot fail).
    pub fn start(&mut self) -> &mut String {
        self.line.clear();
        &mut self.line
    }

    /// Ends the row [`Self::start`] began: appends it to the file.
    pub fn end(&mut self) -> io::Result<()> {
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())?;
        self.rows += 1;
        if self.rows.is_multiple_of(self.flush_every) {
            self.out.flush()?;
        }
        Ok(())
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts the flushes it is asked for.
    struct Counting(Vec<u8>, usize);

    impl Write for Counting {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.0.write(buf)
        }
        fn flush(&mut self) -> io::Result<()> {
            self.1 += 1;
            Ok(())
        }
    }

    #[test]
    fn rows_follow_the_header_and_every_third_row_is_flushed() {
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
        // After rows 3 and 6, and at the end.
        assert_eq!(out.1, 3);
    }
}
