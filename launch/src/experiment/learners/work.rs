//! The comparison's runs as one executor's [`Work`]: each cell's rows are a [`Table2Work`] into
//! the cell's directory `<out>/<robot>-<learner>/` (its runs `<out>/<cell>/<row>/seed-<n>`), and
//! the work's tasks are every cell's tasks, seed by seed (then cell by cell, row by row). A run is
//! Table II's run: same runner, same shard (its "complete" marker), same run directory.

use super::LearnersError;
use super::spec::Learners;
use crate::executor::{RunFailure, Work};
use crate::experiment::table2::RunOutcome;
use crate::experiment::table2::work::Table2Work;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// The file a learners output directory holds: the comparison as run.
pub const SPEC: &str = "learners.toml";

/// The runs of a comparison into an output directory.
#[derive(Debug, Clone)]
pub struct LearnersWork {
    /// The comparison as run (loaded from the output directory's `learners.toml`).
    pub learners: Learners,
    /// Every cell's runs, in the order of the cells.
    pub cells: Vec<Table2Work>,
    /// Every task: its cell and its index in the cell's work; seed by seed, then cell by cell.
    pub tasks: Vec<(usize, usize)>,
    /// The output directory's absolute path, which the tasks get.
    pub absolute_out: PathBuf,
    /// The output directory as the driver names it.
    pub out: PathBuf,
}

impl LearnersWork {
    /// The runs of `learners` into `out`.
    pub fn new(learners: Learners, out: &Path) -> Result<LearnersWork, LearnersError> {
        let absolute_out = std::path::absolute(out).map_err(|e| LearnersError::Write {
            path: out.to_path_buf(),
            message: e.to_string(),
        })?;
        let cells = learners
            .cells
            .iter()
            .map(|c| Table2Work::of_rows(c.table.clone(), &out.join(&c.name), &learners.file.rows))
            .collect::<Result<Vec<_>, _>>()
            .map_err(LearnersError::Table2)?;
        // Seed by seed: a comparison stopped early (or looked at with --report-only) has every
        // learner's first seeds.
        let mut tasks: Vec<(usize, usize)> = cells
            .iter()
            .enumerate()
            .flat_map(|(c, w)| (0..w.runs.len()).map(move |i| (c, i)))
            .collect();
        tasks.sort_by_key(|&(c, i)| (cells[c].runs[i].1, c, i));
        Ok(LearnersWork {
            learners,
            cells,
            tasks,
            absolute_out,
            out: out.to_path_buf(),
        })
    }

    /// The runs of the comparison in `out/learners.toml` (a task's view).
    pub fn load(out: &Path) -> Result<LearnersWork, LearnersError> {
        LearnersWork::new(Learners::load(&out.join(SPEC))?, out)
    }

    fn task(&self, index: usize) -> (&Table2Work, usize) {
        let (cell, i) = self.tasks[index];
        (&self.cells[cell], i)
    }
}

impl Work for LearnersWork {
    type Output = RunOutcome;

    fn name(&self) -> String {
        "learners".into()
    }

    fn len(&self) -> usize {
        self.tasks.len()
    }

    fn describe(&self, index: usize) -> String {
        let (cell, i) = self.tasks[index];
        format!(
            "{} {}",
            self.learners.cells[cell].name,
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
            "learners".into(),
            self.absolute_out.clone().into_os_string(),
        ]
    }

    fn slurm_dir(&self) -> PathBuf {
        self.out.join("slurm")
    }
}
