//! One generation's fitness evaluations as an executor's [`Work`]: task `i` evaluates genomes
//! `i * per_task ..` of the generation. The local executor evaluates one genome per task on the
//! spec's threads and keeps the fitnesses in memory (the checkpoint after every generation is
//! the GA's resume); the Slurm executor gets `OUT/slurm/generation-NNN/genomes.postcard` (this
//! batch) for its tasks, and each task's fitnesses come back as its shard beside it.

use super::evaluate::fitness;
use super::spec::EvolveSpec;
use crate::executor::{
    DEFAULT_GENOMES_PER_TASK, Executor, ExecutorError, RunFailure, TaskResult, Work,
};
use coevolution::Genome;
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// What the tasks of one generation need: the spec, the genomes and how many a task evaluates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationBatch {
    /// The spec as run.
    pub spec: EvolveSpec,
    /// The generation.
    pub generation: usize,
    /// Its genomes without a fitness, in the GA's order.
    pub genomes: Vec<Genome>,
    /// Genomes per task (at least 1).
    pub per_task: usize,
}

/// The folder of generation `generation`'s Slurm files under the run directory `out`.
pub fn generation_dir(out: &Path, generation: usize) -> PathBuf {
    out.join("slurm")
        .join(format!("generation-{generation:03}"))
}

/// The batch file's name in [`generation_dir`].
pub const BATCH: &str = "genomes.postcard";

impl GenerationBatch {
    /// Reads the batch a driver left for generation `generation` in the run directory `out`.
    pub fn load(out: &Path, generation: usize) -> Result<GenerationBatch, ExecutorError> {
        let path = generation_dir(out, generation).join(BATCH);
        let error = |message: String| ExecutorError::Shard {
            path: path.clone(),
            message,
        };
        let bytes = std::fs::read(&path).map_err(|e| error(e.to_string()))?;
        postcard::from_bytes(&bytes).map_err(|e| error(e.to_string()))
    }

    /// Writes the batch for the tasks (beside, then renamed).
    fn write(&self, out: &Path) -> Result<(), ExecutorError> {
        let dir = generation_dir(out, self.generation);
        let path = dir.join(BATCH);
        let error = |message: String| ExecutorError::Write {
            path: path.clone(),
            message,
        };
        std::fs::create_dir_all(&dir).map_err(|e| error(e.to_string()))?;
        let bytes = postcard::to_allocvec(self).map_err(|e| error(e.to_string()))?;
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, bytes).map_err(|e| error(e.to_string()))?;
        std::fs::rename(&tmp, &path).map_err(|e| error(e.to_string()))
    }

    /// Its tasks, with the run directory `out` (absolute for the tasks).
    pub fn work(&self, out: &Path) -> GenerationWork<'_> {
        GenerationWork {
            batch: self,
            out: std::path::absolute(out).unwrap_or_else(|_| out.to_path_buf()),
        }
    }
}

/// The tasks of a [`GenerationBatch`].
#[derive(Debug, Clone)]
pub struct GenerationWork<'a> {
    batch: &'a GenerationBatch,
    out: PathBuf,
}

impl Work for GenerationWork<'_> {
    type Output = Vec<f64>;

    fn name(&self) -> String {
        format!("evolve generation {}", self.batch.generation)
    }

    fn len(&self) -> usize {
        self.batch
            .genomes
            .len()
            .div_ceil(self.batch.per_task.max(1))
    }

    fn describe(&self, index: usize) -> String {
        let k = self.batch.per_task.max(1);
        let end = ((index + 1) * k).min(self.batch.genomes.len());
        format!("genomes {} to {}", index * k, end.saturating_sub(1))
    }

    fn shard(&self, index: usize) -> PathBuf {
        generation_dir(&self.out, self.batch.generation).join(format!("shard-{index}.postcard"))
    }

    fn run(&self, index: usize) -> Result<Vec<f64>, RunFailure> {
        let k = self.batch.per_task.max(1);
        let genomes = self.batch.genomes.iter().skip(index * k).take(k);
        Ok(genomes.map(|g| fitness(g, &self.batch.spec)).collect())
    }

    fn local_shards(&self) -> bool {
        false
    }

    fn task_args(&self) -> Vec<OsString> {
        vec![
            "task".into(),
            "evolve".into(),
            self.out.clone().into_os_string(),
            "--generation".into(),
            self.batch.generation.to_string().into(),
        ]
    }

    fn slurm_dir(&self) -> PathBuf {
        generation_dir(&self.out, self.batch.generation)
    }
}

/// The fitness of every genome of `generation`, in order, evaluated by `executor`; the run
/// directory `out` holds the Slurm executor's files. The result does not depend on the executor.
pub fn evaluate_generation(
    executor: &Executor,
    spec: &EvolveSpec,
    out: &Path,
    generation: usize,
    genomes: Vec<Genome>,
    progress: &ProgressBar,
) -> Result<Vec<f64>, ExecutorError> {
    let per_task = match executor {
        Executor::Local { .. } => 1,
        Executor::Slurm(options) => options.genomes_per_task.unwrap_or(DEFAULT_GENOMES_PER_TASK),
    };
    let batch = GenerationBatch {
        spec: spec.as_run(),
        generation,
        genomes,
        per_task,
    };
    if let Executor::Slurm(_) = executor {
        batch.write(out)?;
    }
    let results: Vec<TaskResult<Vec<f64>>> = executor.run(&batch.work(out), progress)?;
    let mut fitness = Vec::with_capacity(batch.genomes.len());
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(f) => fitness.extend(f),
            Err(failure) => {
                return Err(ExecutorError::Shard {
                    path: batch.work(out).shard(i),
                    message: failure.message,
                });
            }
        }
    }
    Ok(fitness)
}
