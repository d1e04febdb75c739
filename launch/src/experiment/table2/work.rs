//! The table's runs as an executor's [`Work`]: task `i` is row `i / seeds`, seed `i % seeds + 1`;
//! its shard, written last into its run directory, is the directory's "complete" marker.

use super::Table2Error;
use super::run::{RunOutcome, run_dir, run_one};
use super::spec::{Row, Table2};
use crate::executor::{RunFailure, Work};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// The shard of a run, in its run directory: written last, so a directory holding it is complete.
pub const COMPLETE: &str = "result.postcard";

/// The runs of a table into an output directory.
#[derive(Debug, Clone)]
pub struct Table2Work {
    /// The table as run (loaded from the output directory's `table2.toml`).
    pub table: Table2,
    /// The output directory as the driver names it.
    pub out: PathBuf,
    /// Its absolute path, which the tasks get.
    pub absolute_out: PathBuf,
    /// Every run: row by row, seed by seed.
    pub runs: Vec<(Row, u64)>,
}

impl Table2Work {
    /// The runs of `table` into `out`: every row.
    pub fn new(table: Table2, out: &Path) -> Result<Table2Work, Table2Error> {
        Table2Work::of_rows(table, out, &Row::ALL)
    }

    /// The runs of `rows` of `table` into `out` (`yamor experiment sensitivity` runs some rows
    /// per cell of its grid).
    pub fn of_rows(table: Table2, out: &Path, rows: &[Row]) -> Result<Table2Work, Table2Error> {
        let absolute_out = std::path::absolute(out).map_err(|e| Table2Error::Write {
            path: out.to_path_buf(),
            message: e.to_string(),
        })?;
        let runs = rows
            .iter()
            .flat_map(|&row| table.seeds().map(move |seed| (row, seed)))
            .collect();
        Ok(Table2Work {
            table,
            out: out.to_path_buf(),
            absolute_out,
            runs,
        })
    }

    /// The runs of the table in `out/table2.toml` (a task's view).
    pub fn load(out: &Path) -> Result<Table2Work, Table2Error> {
        Table2Work::new(Table2::load(&out.join("table2.toml"))?, out)
    }
}

impl Work for Table2Work {
    type Output = RunOutcome;

    fn name(&self) -> String {
        "table2".into()
    }

    fn len(&self) -> usize {
        self.runs.len()
    }

    fn describe(&self, index: usize) -> String {
        let (row, seed) = self.runs[index];
        format!("{} seed {seed}", row.name())
    }

    fn shard(&self, index: usize) -> PathBuf {
        let (row, seed) = self.runs[index];
        run_dir(&self.out, row, seed).join(COMPLETE)
    }

    fn run(&self, index: usize) -> Result<RunOutcome, RunFailure> {
        let (row, seed) = self.runs[index];
        // A run directory without its shard is what a killed run left: start it afresh.
        let dir = run_dir(&self.out, row, seed);
        if dir.exists() {
            std::fs::remove_dir_all(&dir)
                .map_err(|e| RunFailure::new(format!("cannot clear {}: {e}", dir.display())))?;
        }
        run_one(&self.table, row, seed, &self.out).map_err(|e| RunFailure::of(&e))
    }

    fn task_args(&self) -> Vec<OsString> {
        vec![
            "task".into(),
            "table2".into(),
            self.absolute_out.clone().into_os_string(),
        ]
    }

    fn slurm_dir(&self) -> PathBuf {
        self.out.join("slurm")
    }
}
