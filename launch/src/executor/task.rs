//! `yamor task KIND OUT --index I`: one task of an experiment in its own process, as a Slurm
//! array task runs it (hidden from `yamor --help`). It loads what the driver left in `OUT`
//! (the table2, sweep or sensitivity file as run, or the GA's spec and the generation's genomes), runs the
//! task and writes its shard. A run's own failure is written into the shard (exit 0: running it
//! again would fail the same way); anything else exits non-zero without a shard, so that the
//! driver submits the task again.

use super::{ExecutorError, Work, shard};
use std::path::{Path, PathBuf};

/// What a `yamor task` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TaskKind {
    /// One run of `yamor experiment table2` (OUT/table2.toml).
    Table2,
    /// One run of `yamor experiment link-sweep` (OUT/sweep.toml).
    LinkSweep,
    /// One optimisation run of a link sweep's `[powell]` section (OUT/sweep.toml).
    LinkSweepPowell,
    /// One run of `yamor experiment sensitivity` (OUT/sensitivity.toml).
    Sensitivity,
    /// One run of `yamor experiment learners` (OUT/learners.toml).
    Learners,
    /// A batch of genomes of one generation of `yamor evolve` (OUT/spec.toml and
    /// OUT/slurm/generation-NNN/genomes.postcard).
    Evolve,
}

/// A task could not be run.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    #[error("{0}")]
    Load(String),
    #[error("task {index} does not exist: {work} has {len} tasks")]
    Index {
        work: String,
        index: usize,
        len: usize,
    },
    #[error("yamor task evolve needs --generation")]
    Generation,
    #[error(transparent)]
    Shard(#[from] ExecutorError),
}

/// Runs task `index` of `work` and writes its shard.
pub fn run_one<W: Work>(work: &W, index: usize) -> Result<(), TaskError> {
    if index >= work.len() {
        return Err(TaskError::Index {
            work: work.name(),
            index,
            len: work.len(),
        });
    }
    tracing::info!(work = %work.name(), task = index, what = %work.describe(index), "task");
    let result = work.run(index);
    if let Err(e) = &result {
        tracing::warn!(error = %e, "the run failed; its shard says so");
    }
    shard::write(&work.shard(index), &result)?;
    Ok(())
}

/// `yamor task KIND OUT --index I [--generation G]`.
pub fn run(
    kind: TaskKind,
    out: &Path,
    index: usize,
    generation: Option<usize>,
) -> Result<(), TaskError> {
    let out: PathBuf = std::path::absolute(out).map_err(|e| TaskError::Load(e.to_string()))?;
    match kind {
        TaskKind::Table2 => {
            let work = crate::experiment::table2::work::Table2Work::load(&out)
                .map_err(|e| TaskError::Load(e.to_string()))?;
            run_one(&work, index)
        }
        TaskKind::LinkSweep => {
            let sweep = crate::experiment::Sweep::load(&out.join("sweep.toml"))
                .map_err(|e| TaskError::Load(e.to_string()))?;
            let work = crate::experiment::sweep::SweepWork::new(&sweep, Some(&out));
            run_one(&work, index)
        }
        TaskKind::LinkSweepPowell => {
            let sweep = crate::experiment::Sweep::load(&out.join("sweep.toml"))
                .map_err(|e| TaskError::Load(e.to_string()))?;
            let work = crate::experiment::powell::PowellWork::new(&sweep, &out);
            run_one(&work, index)
        }
        TaskKind::Sensitivity => {
            let (_, work) = crate::experiment::sensitivity::work::load(&out)
                .map_err(|e| TaskError::Load(e.to_string()))?;
            run_one(&work, index)
        }
        TaskKind::Learners => {
            let (_, work) = crate::experiment::learners::work::load(&out)
                .map_err(|e| TaskError::Load(e.to_string()))?;
            run_one(&work, index)
        }
        TaskKind::Evolve => {
            let generation = generation.ok_or(TaskError::Generation)?;
            let batch = crate::evolve::generation::GenerationBatch::load(&out, generation)
                .map_err(|e| TaskError::Load(e.to_string()))?;
            run_one(&batch.work(&out), index)
        }
    }
}
