//! The Slurm executor: the tasks without a complete shard go to `sbatch --array` as one job
//! array; every task runs `yamor task ... --index $SLURM_ARRAY_TASK_ID`, which writes its shard
//! into the shared output directory. The driver follows the array with `squeue` (the cluster
//! needs no accounting database) and the shards that appear; a task that leaves the queue
//! without its shard (killed, cancelled, timed out, its node lost) is submitted again, up to
//! `max_resubmissions` times, after which the driver cancels the work's other tasks and fails
//! naming it. Tasks of an earlier driver of the same output directory that are still queued or
//! running are waited for, not submitted twice (the job name is the output directory's).

use super::{
    DEFAULT_POLL_SECONDS, DEFAULT_RESUBMISSIONS, ExecutorError, SlurmOptions, TaskResult, Work,
    shard,
};
use indicatif::ProgressBar;
use std::collections::HashSet;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Runs the tasks of `work` without a complete shard as Slurm job arrays and waits for them;
/// returns every task's result in order.
pub fn run<W: Work>(
    work: &W,
    options: &SlurmOptions,
    progress: &ProgressBar,
) -> Result<Vec<TaskResult<W::Output>>, ExecutorError> {
    let n = work.len();
    let dir = work.slurm_dir();
    std::fs::create_dir_all(&dir).map_err(|e| ExecutorError::Write {
        path: dir.clone(),
        message: e.to_string(),
    })?;
    // Named by the folder's absolute path: a driver started again from elsewhere finds its tasks.
    let name = job_name(
        &work.name(),
        &std::path::absolute(&dir).unwrap_or_else(|_| dir.clone()),
    );
    let script = write_script(&dir, options, &work.task_args())?;
    let max = options.max_resubmissions.unwrap_or(DEFAULT_RESUBMISSIONS);
    let poll = Duration::from_secs_f64(options.poll_seconds.unwrap_or(DEFAULT_POLL_SECONDS));
    let shards: Vec<PathBuf> = (0..n).map(|i| work.shard(i)).collect();
    let done = |i: usize| shards[i].exists();

    // Tasks of an earlier driver still in the queue are waited for.
    let alive = queued(&name)?;
    let mut attempts = vec![0_u32; n];
    for &i in &alive {
        if i < n {
            attempts[i] = 1;
        }
    }
    let complete = shards
        .iter()
        .zip(&attempts)
        .filter(|(path, tried)| **tried == 0 && shard::complete::<W::Output>(path).is_some())
        .count();
    if complete > 0 {
        tracing::info!(work = %work.name(), complete, "skipping the tasks whose results are there");
    }
    if !alive.is_empty() {
        tracing::info!(work = %work.name(), tasks = alive.len(), "waiting for the tasks an earlier driver submitted");
    }
    progress.set_length(n as u64);
    let count = || (0..n).filter(|&i| done(i)).count() as u64;
    loop {
        let alive = queued(&name)?;
        let mut submit = Vec::new();
        for (i, tried) in attempts.iter_mut().enumerate() {
            if done(i) || alive.contains(&i) {
                continue;
            }
            if *tried > max {
                cancel(&name);
                return Err(ExecutorError::TaskFailed {
                    work: work.name(),
                    index: i,
                    what: work.describe(i),
                    attempts: *tried,
                    log: log_path(&dir, i),
                });
            }
            if *tried > 0 {
                tracing::warn!(
                    work = %work.name(),
                    task = i,
                    what = %work.describe(i),
                    attempt = *tried + 1,
                    log = %log_path(&dir, i).display(),
                    "a task ended without its result: submitting it again"
                );
            }
            *tried += 1;
            submit.push(i);
        }
        if !submit.is_empty() {
            let job = sbatch(&name, &dir, &script, options, &submit)?;
            tracing::info!(work = %work.name(), job = %job, tasks = submit.len(), "submitted");
        }
        let next = Instant::now() + poll;
        loop {
            let finished = count();
            progress.set_position(finished);
            if finished == n as u64 {
                return collect(&shards);
            }
            if Instant::now() >= next {
                break;
            }
            std::thread::sleep(Duration::from_millis(250).min(poll));
        }
    }
}

fn collect<T: serde::de::DeserializeOwned>(
    shards: &[PathBuf],
) -> Result<Vec<TaskResult<T>>, ExecutorError> {
    shards
        .iter()
        .map(|path| {
            shard::read(path).ok_or_else(|| ExecutorError::Shard {
                path: path.clone(),
                message: "missing or undecodable after its task ended".into(),
            })
        })
        .collect()
}

/// The job name of a work: `yamor-<name>-<hash of its folder>`, so that two output
/// directories never see each other's tasks.
pub fn job_name(work: &str, dir: &Path) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for b in dir.as_os_str().as_encoded_bytes() {
        hash = (hash ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
    }
    let safe: String = work
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    format!("yamor-{safe}-{:08x}", hash as u32)
}

/// The log of task `index` (every attempt appends to it).
pub fn log_path(dir: &Path, index: usize) -> PathBuf {
    dir.join(format!("task-{index}.out"))
}

fn quote(arg: &std::ffi::OsStr) -> String {
    format!("'{}'", arg.to_string_lossy().replace('\'', r"'\''"))
}

/// Writes `task.sh`, the batch script of every task: `yamor task ... --index $SLURM_ARRAY_TASK_ID`.
fn write_script(
    dir: &Path,
    options: &SlurmOptions,
    args: &[OsString],
) -> Result<PathBuf, ExecutorError> {
    let binary = match &options.yamor {
        Some(path) => path.clone(),
        None => std::env::current_exe().map_err(|e| ExecutorError::Binary(e.to_string()))?,
    };
    let mut line = quote(binary.as_os_str());
    for a in args {
        line.push(' ');
        line.push_str(&quote(a));
    }
    let text = format!(
        "#!/bin/sh\n# One task of a yamor experiment (docs/cluster.md): it writes its shard and exits.\n\
         exec {line} --index \"$SLURM_ARRAY_TASK_ID\"\n"
    );
    let path = dir.join("task.sh");
    std::fs::write(&path, text).map_err(|e| ExecutorError::Write {
        path: path.clone(),
        message: e.to_string(),
    })?;
    Ok(path)
}

/// `0-3,5,7-8`: the array indices of `tasks` (sorted).
pub fn array_spec(tasks: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < tasks.len() {
        let start = tasks[i];
        let mut end = start;
        while i + 1 < tasks.len() && tasks[i + 1] == end + 1 {
            i += 1;
            end = tasks[i];
        }
        parts.push(if end > start {
            format!("{start}-{end}")
        } else {
            start.to_string()
        });
        i += 1;
    }
    parts.join(",")
}

fn output(mut command: Command, what: &str) -> Result<String, ExecutorError> {
    let out = command.output().map_err(|e| ExecutorError::Command {
        command: what.to_string(),
        message: e.to_string(),
    })?;
    if !out.status.success() {
        return Err(ExecutorError::Slurm {
            command: what.to_string(),
            message: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Submits `tasks` as one array; returns the job id.
fn sbatch(
    name: &str,
    dir: &Path,
    script: &Path,
    options: &SlurmOptions,
    tasks: &[usize],
) -> Result<String, ExecutorError> {
    let mut command = Command::new("sbatch");
    command
        .arg("--parsable")
        .arg(format!("--array={}", array_spec(tasks)))
        .arg(format!("--job-name={name}"))
        .arg(format!(
            "--cpus-per-task={}",
            options.cpus_per_task.unwrap_or(1)
        ))
        .arg("--open-mode=append")
        .arg("--output")
        .arg(dir.join("task-%a.out"));
    if let Some(p) = &options.partition {
        command.arg(format!("--partition={p}"));
    }
    if let Some(a) = &options.account {
        command.arg(format!("--account={a}"));
    }
    if let Some(t) = &options.time_limit {
        command.arg(format!("--time={t}"));
    }
    command.args(&options.sbatch_args).arg(script);
    let text = output(command, "sbatch")?;
    Ok(text
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_string())
}

/// The array indices of this work's tasks that are in the queue (pending, running, completing).
fn queued(name: &str) -> Result<HashSet<usize>, ExecutorError> {
    let mut command = Command::new("squeue");
    command.args([
        "--noheader",
        "--array",
        "--me",
        "--format=%K",
        "--name",
        name,
    ]);
    let text = output(command, "squeue")?;
    Ok(text.lines().filter_map(|l| l.trim().parse().ok()).collect())
}

/// Cancels every task of this work still in the queue.
fn cancel(name: &str) {
    let status = Command::new("scancel")
        .args(["--me", "--name", name])
        .status();
    if !status.is_ok_and(|s| s.success()) {
        tracing::warn!(
            job = name,
            "scancel failed: the work's remaining tasks may still run"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_indices_are_written_as_ranges() {
        assert_eq!(array_spec(&[0, 1, 2, 3, 5, 7, 8]), "0-3,5,7-8");
        assert_eq!(array_spec(&[4]), "4");
        assert_eq!(array_spec(&[]), "");
    }

    #[test]
    fn two_output_directories_get_two_job_names() {
        let a = job_name("table2", Path::new("/runs/a/slurm"));
        let b = job_name("table2", Path::new("/runs/b/slurm"));
        assert_ne!(a, b);
        assert!(a.starts_with("yamor-table2-"), "{a}");
        assert_eq!(
            job_name("evolve generation 3", Path::new("/x"))
                .split('-')
                .nth(3),
            Some("3")
        );
    }
}
