//! The local executor: the tasks on threads of this machine ([`run_parallel`]), each result
//! written to its shard as it ends.

use super::{ExecutorError, TaskResult, Work, shard};
use crate::experiment::jobs::run_parallel;
use indicatif::ProgressBar;

/// Runs the tasks of `work` without a complete shard on `jobs` threads; returns every task's
/// result in order.
pub fn run<W: Work>(
    work: &W,
    jobs: usize,
    progress: &ProgressBar,
) -> Result<Vec<TaskResult<W::Output>>, ExecutorError> {
    let mut results: Vec<Option<TaskResult<W::Output>>> = (0..work.len())
        .map(|i| {
            work.local_shards()
                .then(|| shard::complete(&work.shard(i)).map(Ok))
                .flatten()
        })
        .collect();
    let pending: Vec<usize> = (0..work.len()).filter(|&i| results[i].is_none()).collect();
    if pending.len() < work.len() {
        tracing::info!(
            work = %work.name(),
            complete = work.len() - pending.len(),
            "skipping the tasks whose results are there"
        );
    }
    progress.set_length(work.len() as u64);
    progress.set_position((work.len() - pending.len()) as u64);
    let ran = run_parallel(&pending, jobs, progress, |&i| {
        let result = work.run(i);
        if work.local_shards() {
            shard::write(&work.shard(i), &result)?;
        }
        Ok::<_, ExecutorError>(result)
    });
    for (&i, result) in pending.iter().zip(ran) {
        results[i] = Some(result?);
    }
    Ok(results.into_iter().flatten().collect())
}
