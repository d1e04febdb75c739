//! The grid's runs as one executor's [`Work`]: each cell's rows are a [`Table2Work`] into the
//! cell's directory `<out>/<cell>/` (its runs `<out>/<cell>/<row>/seed-<n>`), and the work's
//! tasks are every cell's tasks, seed by seed (then cell by cell, row by row). A run is Table II's run: same runner, same shard
//! (its "complete" marker), same run directory.

use super::SensitivityError;
use super::spec::Sensitivity;
use crate::executor::{RunFailure, Work};
use crate::experiment::table2::RunOutcome;
use crate::experiment::table2::work::Table2Work;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// The file a sensitivity output directory holds: the grid as run.
pub const SPEC: &str = "sensitivity.toml";

/// The runs of a grid into an output directory.
#[derive(Debug, Clone)]
pub struct SensitivityWork {
    /// The grid as run (loaded from the output directory's `sensitivity.toml`).
    pub grid: Sensitivity,
    /// Every cell's runs, in the order of the cells.
    pub cells: Vec<Table2Work>,
    /// Every task: its cell and its index in the cell's work; seed by seed, then cell by cell.
    pub tasks: Vec<(usize, usize)>,
    /// The output directory's absolute path, which the tasks get.
    pub absolute_out: PathBuf,
    /// The output directory as the driver names it.
    pub out: PathBuf,
}

impl SensitivityWork {
    /// The runs of `grid` into `out`.
    pub fn new(grid: Sensitivity, out: &Path) -> Result<SensitivityWork, SensitivityError> {
        let absolute_out = std::path::absolute(out).map_err(|e| SensitivityError::Write {
            path: out.to_path_buf(),
            message: e.to_string(),
        })?;
        let cells = grid
            .cells
            .iter()
            .map(|c| Table2Work::of_rows(c.table.clone(), &out.join(&c.name), &grid.file.rows))
            .collect::<Result<Vec<_>, _>>()
            .map_err(SensitivityError::Table2)?;
        // Seed by seed: the whole grid's first seed comes first, so that a grid stopped early
        // (or looked at with --report-only) has every cell.
        let mut tasks: Vec<(usize, usize)> = cells
            .iter()
            .enumerate()
            .flat_map(|(c, w)| (0..w.runs.len()).map(move |i| (c, i)))
            .collect();
        tasks.sort_by_key(|&(c, i)| (cells[c].runs[i].1, c, i));
        Ok(SensitivityWork {
            grid,
            cells,
            tasks,
            absolute_out,
            out: out.to_path_buf(),
        })
    }

    /// The runs of the grid in `out/sensitivity.toml` (a task's view).
    pub fn load(out: &Path) -> Result<SensitivityWork, SensitivityError> {
        SensitivityWork::new(Sensitivity::load(&out.join(SPEC))?, out)
    }

    fn task(&self, index: usize) -> (&Table2Work, usize) {
        let (cell, i) = self.tasks[index];
        (&self.cells[cell], i)
    }
}

impl Work for SensitivityWork {
    type Output = RunOutcome;

    fn name(&self) -> String {
        "sensitivity".into()
    }

    fn len(&self) -> usize {
        self.tasks.len()
    }

    fn describe(&self, index: usize) -> String {
        let (cell, i) = self.tasks[index];
        format!(
            "{} {}",
            self.grid.cells[cell].name,
            self.cells[cell].describe(i)
        )
    }

    fn shard(&self, index: usize) -> PathBuf {
        let (work, i) = self.task(index);
        work.shard(i)
    }

    fn run(&self, index: usize) -> Result<RunOutcome, RunFailure> {
        let (work, i) = self.task(index);
        work.run(i)
    }

    fn task_args(&self) -> Vec<OsString> {
        vec![
            "task".into(),
            "sensitivity".into(),
            self.absolute_out.clone().into_os_string(),
        ]
    }

    fn slurm_dir(&self) -> PathBuf {
        self.out.join("slurm")
    }
}
