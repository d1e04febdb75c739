//! `yamor experiment table2`: the paper's Table II on one robot. Three scenarios (online
//! optimisation from a random start; from the evolved gait, which is the robot file's; from the
//! evolved gait with the first module of a limb failed), several seeds each, every run an
//! in-process simulation in its own run directory, run in parallel.
//!
//! - [`spec`]: the table2 file and the scenario of each row;
//! - [`run`]: one run and what it measured;
//! - [`table`]: the statistics, `table2.md`, `table2.csv` and `runs.csv`;
//! - [`paper`]: the paper's numbers;
//! - [`figures`]: Fig. 5, Fig. 6 and Fig. 4 as PNG and SVG.

pub mod figures;
pub mod paper;
pub mod run;
pub mod spec;
pub mod table;

pub use run::RunOutcome;
pub use spec::{Row, Table2, Table2File};

use super::jobs::run_parallel;
use crate::plot::PlotError;
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};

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
    #[error("{0} already holds a table2 run (table2.toml); choose another --out")]
    Exists(PathBuf),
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

/// Runs `table` on `jobs` threads into `out` (which must not hold a table2 run yet) and writes `table2.toml` (the file as run),
/// `table2.md`, `table2.csv`, `runs.csv` and the figures; returns every run. A run that fails
/// does not stop the others: the table and the figures are written from those that ended, then
/// the failures are returned as [`Table2Error::RunsFailed`].
pub fn run_table2(
    table: &Table2,
    out: &Path,
    jobs: usize,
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
    if copy.exists() {
        return Err(Table2Error::Exists(out.to_path_buf()));
    }
    std::fs::create_dir_all(out).map_err(io(out))?;
    let mut file = table.file.clone();
    // The copy stands beside the runs, so its robot path is absolute.
    file.robot = std::path::absolute(&table.robot_path).map_err(io(&table.robot_path))?;
    let text = toml::to_string(&file).map_err(|e| Table2Error::Write {
        path: copy.clone(),
        message: e.to_string(),
    })?;
    std::fs::write(&copy, text).map_err(io(&copy))?;
    let work: Vec<(Row, u64)> = Row::ALL
        .iter()
        .flat_map(|&row| table.seeds().map(move |seed| (row, seed)))
        .collect();
    tracing::info!(
        runs = work.len(),
        jobs,
        minutes = table.file.minutes,
        "table2"
    );
    let results = run_parallel(&work, jobs, progress, |&(row, seed)| {
        run::run_one(table, row, seed, out)
    });
    let mut runs = Vec::new();
    let mut failed = Vec::new();
    for result in results {
        match result {
            Ok(run) => runs.push(run),
            Err(e) => failed.push(e.to_string()),
        }
    }
    table::write_table_csv(&runs, out)?;
    table::write_runs_csv(&runs, out)?;
    table::write_report(table, &runs, &failed, out)?;
    figures::write_figures(&runs, table.file.trajectory_window, out)?;
    if !failed.is_empty() {
        return Err(Table2Error::RunsFailed {
            failed,
            total: work.len(),
        });
    }
    Ok(runs)
}
