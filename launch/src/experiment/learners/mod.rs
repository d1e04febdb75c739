//! `yamor experiment learners`: Table II's rows on some robots for every online learner (Powell's
//! method, CMA-ES, SPSA), the same budget of simulated minutes each, measured the same way
//! (docs/learners.md).
//!
//! - [`spec`]: the learners file and its cells (robot x learner), each a Table II with that
//!   learner;
//! - [`work`]: every cell's runs as one executor's work (the table2 runner per run);
//! - [`output`]: `runs.csv`, `learners.csv`, `learners.md` and a Fig. 5 per robot and learner;
//!   [`metrics`]: minutes to 90 % of the final speed, the share of runs stuck.

pub mod metrics;
pub mod output;
pub mod spec;
pub mod work;

pub use spec::{Learners, LearnersFile};

use crate::executor::{Executor, ExecutorError, TaskResult, Work, shard};
use crate::experiment::table2::cells::CellsWork;
use crate::experiment::table2::{RunOutcome, Table2Error};
use crate::plot::PlotError;
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use work::SPEC;

/// `yamor experiment learners` failed.
#[derive(Debug, thiserror::Error)]
pub enum LearnersError {
    #[error("cannot read {file}: {message}")]
    Read { file: PathBuf, message: String },
    #[error("{file}: {message}")]
    Syntax { file: PathBuf, message: String },
    #[error("{file}: field '{field}': {problem}")]
    Field {
        file: PathBuf,
        field: String,
        problem: String,
    },
    #[error("a cell's Table II: {0}")]
    Table2(Table2Error),
    #[error(
        "{0} already holds a learners comparison (learners.toml); choose another --out or --resume it"
    )]
    Exists(PathBuf),
    #[error("{0} holds no learners comparison (learners.toml) to resume")]
    NothingToResume(PathBuf),
    #[error("{file} differs from the comparison in {dir} (only the executor may change on resume)")]
    Differs { file: PathBuf, dir: PathBuf },
    #[error("{file}: {source}")]
    Executor {
        file: PathBuf,
        source: ExecutorError,
    },
    #[error(transparent)]
    Execution(#[from] ExecutorError),
    #[error("cannot write {path}: {message}")]
    Write { path: PathBuf, message: String },
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("{} of {total} runs failed (the CSVs, report and plots hold the others): {}", .failed.len(), .failed.join("; "))]
    RunsFailed { failed: Vec<String>, total: usize },
}

/// Every cell's runs that ended, in the order of the cells; each cell's runs row by row (in
/// Table II's order), seed by seed.
pub type CellRuns = Vec<Vec<RunOutcome>>;

/// Runs `learners` with `executor` into `out` and writes `learners.toml` (the file as run, robot
/// paths absolute, without its executor), `runs.csv`, `learners.csv`, `learners.md` and the
/// plots; returns every cell's runs. `out` must not hold a comparison yet, unless `resume`: then
/// it must hold this one, and the runs whose run directories are complete are not run again. A
/// run that fails does not stop the others (the outputs hold those that ended, then the
/// failures are returned). With `report_only` (and `resume`) nothing is run.
pub fn run_learners(
    learners: &Learners,
    out: &Path,
    executor: &Executor,
    (resume, report_only): (bool, bool),
    progress: &ProgressBar,
) -> Result<CellRuns, LearnersError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| LearnersError::Write {
            path,
            message: e.to_string(),
        }
    };
    let copy = out.join(SPEC);
    let mut file = learners.file.clone();
    let folder = learners.path.parent().unwrap_or(Path::new("."));
    for robot in &mut file.robots {
        let path = folder.join(&robot.robot);
        robot.robot = std::path::absolute(&path).map_err(io(&path))?;
    }
    file.executor = None;
    file.slurm = None;
    let text = toml::to_string(&file).map_err(|e| LearnersError::Write {
        path: copy.clone(),
        message: e.to_string(),
    })?;
    match (copy.exists(), resume) {
        (true, false) => return Err(LearnersError::Exists(out.to_path_buf())),
        (false, true) => return Err(LearnersError::NothingToResume(out.to_path_buf())),
        (false, false) if report_only => {
            return Err(LearnersError::NothingToResume(out.to_path_buf()));
        }
        (true, true) => {
            if Learners::load(&copy)?.file != file {
                return Err(LearnersError::Differs {
                    file: learners.path.clone(),
                    dir: out.to_path_buf(),
                });
            }
        }
        (false, false) => {
            std::fs::create_dir_all(out).map_err(io(out))?;
            std::fs::write(&copy, text).map_err(io(&copy))?;
        }
    }
    // Every executor runs the comparison as the tasks load it: from the copy.
    let (_, work) = work::load(out)?;
    if report_only {
        let results = (0..work.tasks.len())
            .map(|i| shard::complete::<RunOutcome>(&work.shard(i)).map(Ok))
            .collect();
        return write_outputs(learners, &work, results, out);
    }
    tracing::info!(
        cells = work.cells.len(),
        runs = work.tasks.len(),
        executor = ?executor.kind(),
        minutes = learners.file.minutes,
        "learners"
    );
    let results = executor.run(&work, progress)?;
    progress.finish_and_clear();
    write_outputs(
        learners,
        &work,
        results.into_iter().map(Some).collect(),
        out,
    )
}

/// Writes the CSVs, the report and the plots from every task's result (`None`: not complete).
fn write_outputs(
    learners: &Learners,
    work: &CellsWork,
    results: Vec<Option<TaskResult<RunOutcome>>>,
    out: &Path,
) -> Result<CellRuns, LearnersError> {
    let gathered = work.gather(results);
    let (runs, failed, pending) = (gathered.runs, gathered.failed, gathered.pending);
    output::write_runs_csv(learners, &runs, out)?;
    output::write_learners_csv(learners, &runs, out)?;
    output::write_report(learners, &runs, (&failed, pending), out)?;
    output::write_plots(learners, &runs, out)?;
    if !failed.is_empty() {
        return Err(LearnersError::RunsFailed {
            failed,
            total: work.tasks.len(),
        });
    }
    Ok(runs)
}
