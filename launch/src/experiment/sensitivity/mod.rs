//! `yamor experiment sensitivity`: rows of the paper's Table II (by default the random start and
//! the failure) over a grid of world parameters (by default the servo's stall torque x the
//! friction), few seeds and few minutes each; which physical parameter moves the speeds towards
//! the paper's (docs/reproduction.md).
//!
//! - [`spec`]: the sensitivity file, its axes (any numeric field of `[world]`) and its cells, each a
//!   Table II under the cell's world;
//! - [`work`]: every cell's Table II runs as one executor's work (the table2 runner per run);
//! - [`output`]: `runs.csv`, `cells.csv` and `report.md`; [`figures`]: a heatmap per row and
//!   quantity, the paper's value marked.

pub mod figures;
pub mod output;
pub mod spec;
pub mod work;

pub use spec::{Sensitivity, SensitivityFile, WorldField};

use crate::executor::{Executor, ExecutorError, TaskResult, Work, shard};
use crate::experiment::table2::cells::CellsWork;
use crate::experiment::table2::{RunOutcome, Table2Error};
use crate::plot::PlotError;
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use work::SPEC;

/// `yamor experiment sensitivity` failed.
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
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
        "{0} already holds a sensitivity grid (sensitivity.toml); choose another --out or --resume it"
    )]
    Exists(PathBuf),
    #[error("{0} holds no sensitivity grid (sensitivity.toml) to resume")]
    NothingToResume(PathBuf),
    #[error("{file} differs from the grid in {dir} (only the executor may change on resume)")]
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
    #[error("{} of {total} runs failed (the CSVs, report and heatmaps hold the others): {}", .failed.len(), .failed.join("; "))]
    RunsFailed { failed: Vec<String>, total: usize },
}

/// Every cell's runs that ended, in the order of the grid's cells; each cell's runs row by row
/// (in Table II's order), seed by seed.
pub type GridRuns = Vec<Vec<RunOutcome>>;

/// Runs `grid` with `executor` into `out` and writes `sensitivity.toml` (the file as run,
/// without its executor), `runs.csv`, `cells.csv`, `report.md` and the heatmaps; returns every
/// cell's runs. `out` must not hold a grid yet, unless `resume`: then it must hold this grid,
/// and the runs whose run directories are complete are not run again. A run that fails does not
/// stop the others: the outputs are written from those that ended, then the failures are
/// returned as [`SensitivityError::RunsFailed`]. With `report_only` (and `resume`), nothing is
/// run: the outputs are written from the runs that are complete (the report counts the others).
pub fn run_sensitivity(
    grid: &Sensitivity,
    out: &Path,
    executor: &Executor,
    (resume, report_only): (bool, bool),
    progress: &ProgressBar,
) -> Result<GridRuns, SensitivityError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| SensitivityError::Write {
            path,
            message: e.to_string(),
        }
    };
    let copy = out.join(SPEC);
    let mut file = grid.file.clone();
    // The copy stands beside the runs, so its robot path is absolute; the executor is where the
    // grid ran, not what it is.
    file.robot = std::path::absolute(&grid.robot_path).map_err(io(&grid.robot_path))?;
    file.executor = None;
    file.slurm = None;
    let text = toml::to_string(&file).map_err(|e| SensitivityError::Write {
        path: copy.clone(),
        message: e.to_string(),
    })?;
    match (copy.exists(), resume) {
        (true, false) => return Err(SensitivityError::Exists(out.to_path_buf())),
        (false, true) => return Err(SensitivityError::NothingToResume(out.to_path_buf())),
        (false, false) if report_only => {
            return Err(SensitivityError::NothingToResume(out.to_path_buf()));
        }
        (true, true) => {
            if Sensitivity::load(&copy)?.file != file {
                return Err(SensitivityError::Differs {
                    file: grid.path.clone(),
                    dir: out.to_path_buf(),
                });
            }
        }
        (false, false) => {
            std::fs::create_dir_all(out).map_err(io(out))?;
            std::fs::write(&copy, text).map_err(io(&copy))?;
        }
    }
    // Every executor runs the grid as the tasks load it: from the copy.
    let (_, work) = work::load(out)?;
    if report_only {
        // The runs whose shards hold a result, the others missing (as a grid still running or
        // stopped leaves them).
        let results = (0..work.tasks.len())
            .map(|i| shard::complete::<RunOutcome>(&work.shard(i)).map(Ok))
            .collect();
        return write_outputs(grid, &work, results, out);
    }
    tracing::info!(
        cells = work.cells.len(),
        runs = work.tasks.len(),
        executor = ?executor.kind(),
        minutes = grid.file.minutes,
        "sensitivity"
    );
    let results = executor.run(&work, progress)?;
    progress.finish_and_clear();
    write_outputs(grid, &work, results.into_iter().map(Some).collect(), out)
}

/// Writes the CSVs, the report and the heatmaps from every task's result (`None`: not complete
/// yet).
fn write_outputs(
    grid: &Sensitivity,
    work: &CellsWork,
    results: Vec<Option<TaskResult<RunOutcome>>>,
    out: &Path,
) -> Result<GridRuns, SensitivityError> {
    let gathered = work.gather(results);
    let (runs, failed, pending) = (gathered.runs, gathered.failed, gathered.pending);
    output::write_runs_csv(grid, &runs, out)?;
    output::write_cells_csv(grid, &runs, out)?;
    output::write_report(grid, &runs, (&failed, pending), out)?;
    figures::write_heatmaps(grid, &runs, out)?;
    if !failed.is_empty() {
        return Err(SensitivityError::RunsFailed {
            failed,
            total: work.tasks.len(),
        });
    }
    Ok(runs)
}
