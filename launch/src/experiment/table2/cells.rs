//! Several Table IIs as one executor's [`Work`] (the cells of `yamor experiment sensitivity` and
//! of `yamor experiment learners`): each cell's rows are a [`Table2Work`] into the cell's
//! directory `<out>/<cell>/` (its runs `<out>/<cell>/<row>/seed-<n>`), and the work's tasks are
//! every cell's tasks, seed by seed (then cell by cell, row by row). A run is Table II's run:
//! same runner, same shard (its "complete" marker), same run directory.

use super::work::Table2Work;
use super::{Row, RunOutcome, Table2, Table2Error, run::run_dir};
use crate::executor::{RunFailure, TaskResult, Work};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// The runs of several Table IIs into an output directory.
#[derive(Debug, Clone)]
pub struct CellsWork {
    /// The experiment: the work's name and the `yamor task` kind of its tasks.
    pub kind: &'static str,
    /// Every cell's directory name.
    pub names: Vec<String>,
    /// Every cell's runs, in the order of the cells.
    pub cells: Vec<Table2Work>,
    /// Every task: its cell and its index in the cell's work; seed by seed, then cell by cell.
    pub tasks: Vec<(usize, usize)>,
    /// The output directory's absolute path, which the tasks get.
    pub absolute_out: PathBuf,
    /// The output directory as the driver names it.
    pub out: PathBuf,
}

/// Every cell's runs that ended (row by row in Table II's order, seed by seed), the runs that
/// failed ("<cell>: <why>") and how many are not complete.
#[derive(Debug, Clone, Default)]
pub struct Gathered {
    /// Per cell, in the order of the cells.
    pub runs: Vec<Vec<RunOutcome>>,
    /// The failures.
    pub failed: Vec<String>,
    /// Runs without a result yet.
    pub pending: usize,
}

impl CellsWork {
    /// The runs of `rows` of every `(name, table)` cell into `out/<name>/`.
    pub fn new(
        kind: &'static str,
        cells: impl IntoIterator<Item = (String, Table2)>,
        rows: &[Row],
        out: &Path,
    ) -> Result<CellsWork, Table2Error> {
        let absolute_out = std::path::absolute(out).map_err(|e| Table2Error::Write {
            path: out.to_path_buf(),
            message: e.to_string(),
        })?;
        let (names, cells): (Vec<String>, Vec<Result<Table2Work, Table2Error>>) = cells
            .into_iter()
            .map(|(name, table)| {
                let work = Table2Work::of_rows(table, &out.join(&name), rows);
                (name, work)
            })
            .unzip();
        let cells = cells.into_iter().collect::<Result<Vec<_>, _>>()?;
        // Seed by seed: an experiment stopped early (or looked at with --report-only) has every
        // cell's first seeds.
        let mut tasks: Vec<(usize, usize)> = cells
            .iter()
            .enumerate()
            .flat_map(|(c, w)| (0..w.runs.len()).map(move |i| (c, i)))
            .collect();
        tasks.sort_by_key(|&(c, i)| (cells[c].runs[i].1, c, i));
        Ok(CellsWork {
            kind,
            names,
            cells,
            tasks,
            absolute_out,
            out: out.to_path_buf(),
        })
    }

    /// Sorts every task's result (`None`: not complete yet) into its cell.
    pub fn gather(&self, results: Vec<Option<TaskResult<RunOutcome>>>) -> Gathered {
        let mut gathered = Gathered {
            runs: vec![Vec::new(); self.cells.len()],
            ..Gathered::default()
        };
        for (result, &(cell, i)) in results.into_iter().zip(&self.tasks) {
            match result {
                None => gathered.pending += 1,
                Some(Ok(mut run)) => {
                    let (row, seed) = self.cells[cell].runs[i];
                    run.dir = run_dir(&self.cells[cell].out, row, seed);
                    gathered.runs[cell].push(run);
                }
                Some(Err(e)) => gathered.failed.push(format!("{}: {e}", self.names[cell])),
            }
        }
        for cell in &mut gathered.runs {
            cell.sort_by_key(|r| (Row::ALL.iter().position(|&row| row == r.row), r.seed));
        }
        gathered
    }

    fn task(&self, index: usize) -> (&Table2Work, usize) {
        let (cell, i) = self.tasks[index];
        (&self.cells[cell], i)
    }
}

impl Work for CellsWork {
    type Output = RunOutcome;

    fn name(&self) -> String {
        self.kind.into()
    }

    fn len(&self) -> usize {
        self.tasks.len()
    }

    fn describe(&self, index: usize) -> String {
        let (cell, i) = self.tasks[index];
        format!("{} {}", self.names[cell], self.cells[cell].describe(i))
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
            self.kind.into(),
            self.absolute_out.clone().into_os_string(),
        ]
    }

    fn slurm_dir(&self) -> PathBuf {
        self.out.join("slurm")
    }
}
