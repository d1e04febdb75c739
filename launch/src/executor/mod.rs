//! Where an experiment's independent runs are executed: on this machine's cores ([`local`]) or
//! as Slurm job arrays ([`slurm`]). `yamor experiment table2`, `yamor experiment link-sweep` and
//! `yamor evolve` hand their runs to an [`Executor`] as a [`Work`]: a numbered list of tasks,
//! each of which can be run in this process or, by another `yamor` process, as
//! `yamor task <kind> OUT --index I` ([`task`]).
//!
//! A task's result is its shard ([`shard`]): one file written last and atomically (beside, then
//! renamed), so a shard that exists is complete. Both executors write the same shards (the GA's
//! local evaluations keep theirs in memory: the checkpoint is its resume) and the experiments
//! merge what they return the same way, so the results do not depend on the executor. A driver
//! started again skips the tasks whose shards hold a result; a shard that holds a run's error
//! is run again. `docs/cluster.md` is the user's side of this.

pub mod local;
pub mod shard;
pub mod slurm;
pub mod task;

use indicatif::ProgressBar;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::path::PathBuf;

/// The executor key of an experiment file (`executor = "slurm"`) and of `--executor`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ExecutorKind {
    /// Threads on this machine.
    #[default]
    Local,
    /// Slurm job arrays (`sbatch --array`), one task per run.
    Slurm,
}

/// The `[slurm]` section of an experiment file; the command line overrides it field by field.
/// (No field skips serialising: the GA's batch file is postcard, which is not self-describing;
/// TOML leaves `None` out by itself.)
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmOptions {
    /// `sbatch --partition`.
    #[serde(default)]
    pub partition: Option<String>,
    /// `sbatch --account`.
    #[serde(default)]
    pub account: Option<String>,
    /// `sbatch --time`, per task (Slurm's formats, e.g. "90", "1:30:00", "1-00:00:00").
    #[serde(default)]
    pub time_limit: Option<String>,
    /// `sbatch --cpus-per-task` (default 1: every task is one single-threaded simulation).
    #[serde(default)]
    pub cpus_per_task: Option<u32>,
    /// More `sbatch` arguments, as given (e.g. `["--qos=long", "--mem=2G"]`).
    #[serde(default)]
    pub sbatch_args: Vec<String>,
    /// How often a task that ended without its shard is submitted again before the driver
    /// gives up (default 2).
    #[serde(default)]
    pub max_resubmissions: Option<u32>,
    /// `yamor evolve`: genomes evaluated by one task (default 4).
    #[serde(default)]
    pub genomes_per_task: Option<usize>,
    /// Seconds between two `squeue` calls of the driver (default 5).
    #[serde(default)]
    pub poll_seconds: Option<f64>,
    /// The `yamor` binary as the compute nodes see it (default: the running one's path).
    #[serde(default)]
    pub yamor: Option<PathBuf>,
}

/// Default of [`SlurmOptions::max_resubmissions`].
pub const DEFAULT_RESUBMISSIONS: u32 = 2;
/// Default of [`SlurmOptions::genomes_per_task`].
pub const DEFAULT_GENOMES_PER_TASK: usize = 4;
/// Default of [`SlurmOptions::poll_seconds`].
pub const DEFAULT_POLL_SECONDS: f64 = 5.0;

impl SlurmOptions {
    /// These options with every field `other` sets replaced (the command line over the file).
    pub fn overridden_by(mut self, other: &SlurmOptions) -> SlurmOptions {
        fn pick<T: Clone>(mine: &mut Option<T>, theirs: &Option<T>) {
            if theirs.is_some() {
                mine.clone_from(theirs);
            }
        }
        pick(&mut self.partition, &other.partition);
        pick(&mut self.account, &other.account);
        pick(&mut self.time_limit, &other.time_limit);
        pick(&mut self.cpus_per_task, &other.cpus_per_task);
        pick(&mut self.max_resubmissions, &other.max_resubmissions);
        pick(&mut self.genomes_per_task, &other.genomes_per_task);
        pick(&mut self.poll_seconds, &other.poll_seconds);
        pick(&mut self.yamor, &other.yamor);
        if !other.sbatch_args.is_empty() {
            self.sbatch_args.clone_from(&other.sbatch_args);
        }
        self
    }

    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<(), ExecutorError> {
        let field = |field: &'static str, problem: String| ExecutorError::Option { field, problem };
        if self.cpus_per_task == Some(0) {
            return Err(field("slurm.cpus_per_task", "must be at least 1".into()));
        }
        if self.genomes_per_task == Some(0) {
            return Err(field("slurm.genomes_per_task", "must be at least 1".into()));
        }
        if let Some(p) = self.poll_seconds
            && !(p.is_finite() && p > 0.0)
        {
            return Err(field(
                "slurm.poll_seconds",
                format!("{p} s is not positive"),
            ));
        }
        for (name, value) in [
            ("slurm.partition", &self.partition),
            ("slurm.account", &self.account),
            ("slurm.time_limit", &self.time_limit),
        ] {
            if value.as_deref().is_some_and(|v| v.trim().is_empty()) {
                return Err(field(name, "is empty".into()));
            }
        }
        Ok(())
    }
}

/// An executor could not run a work's tasks.
#[derive(Debug, thiserror::Error)]
pub enum ExecutorError {
    #[error("field '{field}': {problem}")]
    Option {
        field: &'static str,
        problem: String,
    },
    #[error("cannot write {path}: {message}")]
    Write { path: PathBuf, message: String },
    #[error("cannot read the shard {path}: {message}")]
    Shard { path: PathBuf, message: String },
    #[error("cannot run {command}: {message} (is Slurm installed and this a submit host?)")]
    Command { command: String, message: String },
    #[error("{command} failed: {message}")]
    Slurm { command: String, message: String },
    #[error(
        "{work}: task {index} ({what}) ended {attempts} times without its result; its log is {log}"
    )]
    TaskFailed {
        work: String,
        index: usize,
        what: String,
        attempts: u32,
        log: PathBuf,
    },
    #[error("cannot find the running yamor binary to submit to Slurm: {0}")]
    Binary(String),
}

/// A numbered list of independent tasks, each runnable here or by `yamor task` elsewhere.
pub trait Work: Sync {
    /// A task's result.
    type Output: Serialize + DeserializeOwned + Send;
    /// What this work is, for messages and the Slurm job name ("table2", "evolve generation 3").
    fn name(&self) -> String;
    /// How many tasks.
    fn len(&self) -> usize;
    /// Whether there is no task.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// What task `index` runs, for messages ("random seed 2").
    fn describe(&self, index: usize) -> String;
    /// The shard file of task `index`.
    fn shard(&self, index: usize) -> PathBuf;
    /// Runs task `index` in this process; `Err` is the run's own failure, which is a result
    /// like any other: it is kept in the shard and not retried by the executor.
    fn run(&self, index: usize) -> Result<Self::Output, RunFailure>;
    /// Whether the local executor writes shards (and so skips complete tasks when started again).
    fn local_shards(&self) -> bool {
        true
    }
    /// The arguments of `yamor` that run one task of this work in another process, without
    /// `--index` (which the executor adds): `task <kind> <absolute out dir> ...`.
    fn task_args(&self) -> Vec<OsString>;
    /// The folder for the Slurm executor's files (batch script, task logs).
    fn slurm_dir(&self) -> PathBuf;
}

/// A task's result: the run's output, or the run's own failure.
pub type TaskResult<T> = Result<T, RunFailure>;

/// A run's own failure (its scenario does not build, its master fails, a record cannot be
/// written), as the one sentence a user reads: kept in the task's shard like an output, so it
/// crosses from a Slurm task to the experiment that collects the results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[error("{message}")]
pub struct RunFailure {
    /// The error and its causes, each added once.
    pub message: String,
}

impl RunFailure {
    /// `error` and its sources as one sentence.
    pub fn of(error: &(dyn std::error::Error + 'static)) -> RunFailure {
        RunFailure {
            message: crate::sentence_of(error),
        }
    }

    /// A failure the run itself states.
    pub fn new(message: impl Into<String>) -> RunFailure {
        RunFailure {
            message: message.into(),
        }
    }
}

/// Where the tasks run.
#[derive(Debug, Clone, PartialEq)]
pub enum Executor {
    /// On `jobs` threads of this machine.
    Local {
        /// Threads.
        jobs: usize,
    },
    /// As Slurm job arrays.
    Slurm(SlurmOptions),
}

impl Executor {
    /// The local executor on `jobs` threads.
    pub fn local(jobs: usize) -> Executor {
        Executor::Local { jobs }
    }

    /// The executor `kind` with `options` (checked), or local on `jobs` threads.
    pub fn of(
        kind: ExecutorKind,
        options: SlurmOptions,
        jobs: usize,
    ) -> Result<Executor, ExecutorError> {
        Ok(match kind {
            ExecutorKind::Local => Executor::Local { jobs },
            ExecutorKind::Slurm => {
                options.validate()?;
                Executor::Slurm(options)
            }
        })
    }

    /// The executor of an experiment: the command line's kind and Slurm options over the
    /// file's (`executor` key and `[slurm]` section), else local on `jobs` threads.
    pub fn choose(
        file_kind: Option<ExecutorKind>,
        file_slurm: Option<&SlurmOptions>,
        kind: Option<ExecutorKind>,
        slurm: &SlurmOptions,
        jobs: usize,
    ) -> Result<Executor, ExecutorError> {
        let options = file_slurm.cloned().unwrap_or_default().overridden_by(slurm);
        Executor::of(kind.or(file_kind).unwrap_or_default(), options, jobs)
    }

    /// Its kind.
    pub fn kind(&self) -> ExecutorKind {
        match self {
            Executor::Local { .. } => ExecutorKind::Local,
            Executor::Slurm(_) => ExecutorKind::Slurm,
        }
    }

    /// Runs every task of `work` that has no complete shard yet and returns every task's
    /// result, in the order of the tasks; `progress` counts the finished tasks.
    pub fn run<W: Work>(
        &self,
        work: &W,
        progress: &ProgressBar,
    ) -> Result<Vec<TaskResult<W::Output>>, ExecutorError> {
        match self {
            Executor::Local { jobs } => local::run(work, *jobs, progress),
            Executor::Slurm(options) => slurm::run(work, options, progress),
        }
    }
}
