//! The records of a run's master in its run directory, written as they happen. Both runners
//! (`yamor optimize` in one process and the master process of `yamor run`) use these.
//!
//! With an optimising master:
//! - `evaluations.csv`: one row per fitness evaluation, appended and flushed when it ends;
//! - `iterations.csv`: one row per completed Powell iteration;
//! - `master.checkpoint`: the master's whole state, saved after every evaluation (before the
//!   rows, so the rows never hold an evaluation the checkpoint lacks);
//! - `best-robot.toml`: the robot with the best gait so far, a robot file `yamor sim` accepts,
//!   rewritten whenever the best gait changes and at the end;
//! - `optimization.toml`: the summary in the paper's Table II columns, at the end.
//!
//! A scripted master records nothing.

use crate::checkpoint::{self, CheckpointError};
use crate::optimize::Candidate;
use crate::setup::OptimizationSummary;
use crate::{EvaluationRecord, IterationRecord, MasterLogic};
use protocol::Robot;
use protocol::run_files::RunFile;
use std::fs::File;
use std::path::{Path, PathBuf};

/// Writing a master's records failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    File(#[from] protocol::run_files::RecordError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
}

const EVALUATIONS: &str = RunFile::Evaluations.name();
const EVALUATIONS_HEADER: &str =
    "index,started_s,ended_s,iteration,line,fitness,settled,best,estimates,vector";
const ITERATIONS: &str = RunFile::Iterations.name();
const ITERATIONS_HEADER: &str = "iteration,ended_s,evaluations,speed_start,speed_end,best";
/// The best gait so far, as a robot file.
pub const BEST_ROBOT: &str = RunFile::BestRobot.name();

struct Files {
    evaluations: File,
    iterations: File,
    /// Iteration rows written so far.
    iterations_written: usize,
    /// The best gait's vector last written to `best-robot.toml`.
    best_written: Option<Vec<f64>>,
}

/// The master's records in one run directory.
pub struct Records {
    dir: PathBuf,
    robot: Robot,
    files: Option<Files>,
}

fn seconds(tick: u64) -> f64 {
    tick as f64 * protocol::units::TICK
}

fn join(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(" ")
}

fn evaluation_row(r: &EvaluationRecord) -> String {
    format!(
        "{},{},{},{},{},{},{},{},{},{}",
        r.index,
        seconds(r.started),
        seconds(r.ended),
        r.iteration,
        r.line.map_or(String::new(), |l| l.to_string()),
        r.fitness,
        r.settled,
        r.best,
        join(&r.estimates),
        join(&r.vector)
    )
}

fn iteration_row(r: &IterationRecord) -> String {
    format!(
        "{},{},{},{},{},{}",
        r.iteration,
        seconds(r.ended),
        r.evaluations,
        r.speed_start,
        r.speed_end,
        r.best
    )
}

impl Records {
    /// Starts the records of `master`, which runs `robot`, in `dir`: the CSV files are written
    /// from the master's state, then appended to. A new master has no rows yet; a master resumed
    /// from its checkpoint has every evaluation that ended, so a row the dead master wrote only in
    /// part is not kept.
    pub fn create(master: &MasterLogic, robot: &Robot, dir: &Path) -> Result<Records, RecordError> {
        let files = match master.optimizer() {
            Some(m) => {
                let evaluations: Vec<String> = m.records().iter().map(evaluation_row).collect();
                let iterations: Vec<String> = m.iterations().iter().map(iteration_row).collect();
                Some(Files {
                    evaluations: start_csv(dir, EVALUATIONS, EVALUATIONS_HEADER, &evaluations)?,
                    iterations: start_csv(dir, ITERATIONS, ITERATIONS_HEADER, &iterations)?,
                    iterations_written: iterations.len(),
                    best_written: None,
                })
            }
            None => None,
        };
        Ok(Records {
            dir: dir.to_path_buf(),
            robot: robot.clone(),
            files,
        })
    }

    /// Records the evaluation `r` that just ended: saves the checkpoint of `master`, then appends
    /// the rows and rewrites `best-robot.toml` if the best gait changed.
    pub fn evaluated(
        &mut self,
        master: &MasterLogic,
        r: &EvaluationRecord,
    ) -> Result<(), RecordError> {
        tracing::info!(
            evaluation = r.index,
            iteration = r.iteration,
            fitness = r.fitness,
            best = r.best,
            "evaluated"
        );
        let (Some(files), Some(m)) = (self.files.as_mut(), master.optimizer()) else {
            return Ok(());
        };
        checkpoint::save(&self.dir, &self.robot, m)?;
        let dir = &self.dir;
        append(dir, EVALUATIONS, &mut files.evaluations, &evaluation_row(r))?;
        for it in &m.iterations()[files.iterations_written.min(m.iterations().len())..] {
            append(dir, ITERATIONS, &mut files.iterations, &iteration_row(it))?;
        }
        files.iterations_written = m.iterations().len();
        if let Some((best, speed)) = m.optimizer().best()
            && files.best_written.as_ref() != Some(&best.vector)
        {
            write_best_robot(dir, &self.robot, &best, speed)?;
            files.best_written = Some(best.vector);
        }
        Ok(())
    }

    /// Writes `optimization.toml` and `best-robot.toml` for an optimising master that evaluated
    /// anything.
    pub fn finish(&self, master: &MasterLogic) -> Result<(), RecordError> {
        let Some(m) = master.optimizer() else {
            return Ok(());
        };
        let Some(result) = OptimizationSummary::of(m) else {
            return Ok(());
        };
        if let Some((best, speed)) = m.optimizer().best() {
            write_best_robot(&self.dir, &self.robot, &best, speed)?;
        }
        RunFile::Optimization.write_toml(&self.dir, &result)?;
        Ok(())
    }
}

fn write_error(dir: &Path, name: &str) -> impl Fn(std::io::Error) -> RecordError {
    let path = dir.join(name);
    move |source| RecordError::Write {
        path: path.clone(),
        source,
    }
}

/// Writes `name` in `dir` whole (a temporary file renamed over it).
fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), RecordError> {
    protocol::atomic::write_whole(&dir.join(name), bytes).map_err(write_error(dir, name))
}

/// Writes `name` with its header and `rows`, then opens it for appending.
fn start_csv(dir: &Path, name: &str, header: &str, rows: &[String]) -> Result<File, RecordError> {
    let mut text = format!("{header}\n");
    for row in rows {
        text.push_str(row);
        text.push('\n');
    }
    write_file(dir, name, text.as_bytes())?;
    std::fs::OpenOptions::new()
        .append(true)
        .open(dir.join(name))
        .map_err(write_error(dir, name))
}

fn append(dir: &Path, name: &str, file: &mut File, row: &str) -> Result<(), RecordError> {
    protocol::atomic::append_row(file, row).map_err(write_error(dir, name))
}

/// The robot with the gait `best` (m/s: `speed`) as a robot file.
pub fn best_robot(robot: &Robot, best: &Candidate, speed: f64) -> Robot {
    let mut robot = robot.clone();
    for g in &best.gait {
        if let Some(m) = robot.modules.get_mut(g.module) {
            m.energy = g.energy;
            m.phase = g.phase;
        }
    }
    robot.genotype.description = Some(format!(
        "The best gait of an online optimisation of '{}': {speed:.4} m/s (mean of its latest \
         evaluations).",
        robot.name
    ));
    robot
}

fn write_best_robot(
    dir: &Path,
    robot: &Robot,
    best: &Candidate,
    speed: f64,
) -> Result<(), RecordError> {
    let file = best_robot(robot, best, speed).to_explicit_file();
    RunFile::BestRobot.write_toml(dir, &file)?;
    Ok(())
}
