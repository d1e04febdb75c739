//! `yamor experiment table2`: the paper's Table II on one robot. Three scenarios (online
//! optimisation from a random start; from the evolved gait, which is the robot file's; from the
//! evolved gait with the first module of a limb failed), several seeds each, every run an
//! in-process simulation in its own run directory, run in parallel.
//!
//! - [`spec`]: the table2 file and the scenario of each row;
//! - [`run`]: one run and what it measured; [`work`]: the runs as an executor's work;
//! - [`table`]: the statistics, `table2.md`, `table2.csv` and `runs.csv`;
//! - [`paper`]: the paper's numbers;
//! - [`figures`]: Fig. 5, Fig. 6 and Fig. 4 as PNG and SVG;
//! - [`cells`]: several tables as one executor's work (sensitivity, learners).

pub mod cells;
pub mod figures;
pub mod paper;
pub mod run;
pub mod spec;
pub mod table;
pub mod work;

pub use run::RunOutcome;
pub use spec::{Row, Table2, Table2File};

use crate::executor::{Executor, ExecutorError};
use crate::plot::PlotError;
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use work::Table2Work;

/// `yamor experiment table2` failed.
#[derive(Debug, thiserror::Error)]
pub enum Table2Error {
    #[error("cannot read {file}: {message}")]
    Read { file: PathBuf, message: String },
    #[error("{file}: {message}")]
    Syntax { file: PathBuf, message: String },
    #[error("{file}: field '{field}': {problem}")]
    Field {
        file: PathBuf,
        field: &'static str,
        problem: String,
    },
    #[error(transparent)]
    Robot(#[from] protocol::RobotError),
    #[error("{0} already holds a table2 run (table2.toml); choose another --out or --resume it")]
    Exists(PathBuf),
    #[error("{0} holds no table2 run (table2.toml) to resume")]
    NothingToResume(PathBuf),
    #[error("{file} differs from the table in {dir} (only the executor may change on resume)")]
    Differs { file: PathBuf, dir: PathBuf },
    #[error("{file}: {source}")]
    Executor {
        file: PathBuf,
        source: ExecutorError,
    },
    #[error(transparent)]
    Execution(#[from] ExecutorError),
    #[error(transparent)]
    Scenario(protocol::scenario::ScenarioError),
    #[error("run {} seed {seed}: {message}", row.name())]
    Run {
        row: Row,
        seed: u64,
        message: String,
    },
    #[error("cannot write {path}: {message}")]
    Write { path: PathBuf, message: String },
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("{} of {total} runs failed (the table and plots hold the others): {}", .failed.len(), .failed.join("; "))]
    RunsFailed { failed: Vec<String>, total: usize },
}

/// Runs `table` with `executor` into `out` and writes `table2.toml` (the file as run, without
/// its executor), `table2.md`, `table2.csv`, `runs.csv` and the figures; returns every run.
/// The runs of the table in `out` that an earlier sitting finished, which `--resume` keeps
/// (none when `out` holds no table yet).
pub fn finished_runs(out: &Path) -> Result<Vec<(Row, u64)>, Table2Error> {
    use crate::executor::{Work, shard};
    let copy = out.join("table2.toml");
    if !copy.exists() {
        return Ok(Vec::new());
    }
    let work = Table2Work::new(Table2::load(&copy)?, out)?;
    Ok((0..work.len())
        .filter(|&i| matches!(shard::read::<RunOutcome>(&work.shard(i)), Some(Ok(_))))
        .map(|i| work.runs[i])
        .collect())
}

/// `out` must not hold a table2 run yet, unless `resume`: then it must hold this table, and the
/// runs whose run directories are complete are not run again. A run that fails does not stop
/// the others: the table and the figures are written from those that ended, then the failures
/// are returned as [`Table2Error::RunsFailed`].
pub fn run_table2(
    table: &Table2,
    out: &Path,
    executor: &Executor,
    resume: bool,
    progress: &ProgressBar,
) -> Result<Vec<RunOutcome>, Table2Error> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| Table2Error::Write {
            path,
            message: e.to_string(),
        }
    };
    let copy = out.join("table2.toml");
    let mut file = table.file.clone();
    // The copy stands beside the runs, so its robot path is absolute; the executor is where the
    // table ran, not what it is.
    file.robot = std::path::absolute(&table.robot_path).map_err(io(&table.robot_path))?;
    file.executor = None;
    file.slurm = None;
    let text = toml::to_string(&file).map_err(|e| Table2Error::Write {
        path: copy.clone(),
        message: e.to_string(),
    })?;
    match (copy.exists(), resume) {
        (true, false) => return Err(Table2Error::Exists(out.to_path_buf())),
        (false, true) => return Err(Table2Error::NothingToResume(out.to_path_buf())),
        (true, true) => {
            let before = Table2::load(&copy)?;
            if before.file != file {
                return Err(Table2Error::Differs {
                    file: table.path.clone(),
                    dir: out.to_path_buf(),
                });
            }
        }
        (false, false) => {
            std::fs::create_dir_all(out).map_err(io(out))?;
            std::fs::write(&copy, text).map_err(io(&copy))?;
        }
    }
    // Every executor runs the table as the tasks load it: from the copy.
    let work = Table2Work::new(Table2::load(&copy)?, out)?;
    tracing::info!(
        runs = work.runs.len(),
        executor = ?executor.kind(),
        minutes = table.file.minutes,
        "table2"
    );
    let results = executor.run(&work, progress)?;
    progress.finish_and_clear();
    let mut runs = Vec::new();
    let mut failed = Vec::new();
    for (result, &(row, seed)) in results.into_iter().zip(&work.runs) {
        match result {
            Ok(mut run) => {
                run.dir = run::run_dir(out, row, seed);
                runs.push(run);
            }
            Err(e) => failed.push(e.message),
        }
    }
    table::write_table_csv(&runs, out)?;
    table::write_runs_csv(&runs, out)?;
    table::write_report(table, &runs, &failed, out)?;
    figures::write_figures(&runs, table.file.trajectory_window, out)?;
    if !failed.is_empty() {
        return Err(Table2Error::RunsFailed {
            failed,
            total: work.runs.len(),
        });
    }
    Ok(runs)
}
