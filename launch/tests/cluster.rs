//! The Slurm executor against a real one-node Slurm cluster (`scripts/slurm-local.sh start`,
//! which every test calls: it is idempotent and serialised with a lock file, and installs Slurm
//! if it is missing). The results equal the local executor's, bit for bit (wall time aside),
//! also when a task is cancelled with `scancel`; a driver killed midway and started again with
//! `--resume` finishes without running a completed run twice. docs/cluster.md.

use indicatif::ProgressBar;
use launch::evolve::{EvolveOptions, EvolveSpec, run_evolution};
use launch::executor::slurm::{job_name, log_path};
use launch::executor::{Executor, SlurmOptions};
use launch::experiment::table2::{Table2, run_table2};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime};

/// Longest any driver of these tests may take.
const LIMIT: Duration = Duration::from_secs(300);

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

/// Brings the one-node cluster up (once per test process; the script is idempotent).
fn cluster() {
    static UP: OnceLock<Result<(), String>> = OnceLock::new();
    let up = UP.get_or_init(|| {
        let out = Command::new("bash")
            .arg(repo().join("scripts/slurm-local.sh"))
            .arg("start")
            .output()
            .map_err(|e| e.to_string())?;
        if out.status.success() {
            Ok(())
        } else {
            Err(String::from_utf8_lossy(&out.stderr).into_owned())
        }
    });
    if let Err(e) = up {
        panic!("scripts/slurm-local.sh start failed: {e}");
    }
}

/// The Slurm executor with the test build's `yamor` and quick polling.
fn slurm(extra: SlurmOptions) -> Executor {
    Executor::Slurm(SlurmOptions {
        yamor: extra
            .yamor
            .clone()
            .or_else(|| Some(PathBuf::from(env!("CARGO_BIN_EXE_yamor")))),
        poll_seconds: Some(0.5),
        ..extra
    })
}

/// `squeue` lines "<job>_<task> <state>" of a job name.
fn queue(name: &str) -> Vec<(String, String)> {
    let out = Command::new("squeue")
        .args([
            "--noheader",
            "--array",
            "--me",
            "--format=%i %t",
            "--name",
            name,
        ])
        .output()
        .expect("squeue runs");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| {
            let (id, state) = l.trim().split_once(' ')?;
            Some((id.to_string(), state.to_string()))
        })
        .collect()
}

/// A CSV without its `wall_s` and `run_dir` columns.
fn without_wall(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let keep: Vec<bool> = header
        .iter()
        .map(|h| *h != "wall_s" && *h != "run_dir")
        .collect();
    text.lines()
        .map(|l| {
            l.split(',')
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(c, _)| c.to_string())
                .collect()
        })
        .collect()
}

/// Runs `f` on a thread, failing the test if it takes longer than [`LIMIT`].
fn bounded<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> mpsc::Receiver<T> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx
}

#[test]
fn table2_gives_the_same_runs_on_slurm_as_locally_even_with_a_task_cancelled_by_scancel() {
    cluster();
    let dir = tempfile::tempdir().expect("dir");
    let (local_out, slurm_out) = (dir.path().join("local"), dir.path().join("slurm"));
    let table = Table2::load(&repo().join("experiments/table2.toml"))
        .and_then(|t| t.with(Some(2), Some(1.0)))
        .expect("the repository's table2 file is valid");

    let (t, out) = (table.clone(), slurm_out.clone());
    let driver = bounded(move || {
        let executor = slurm(SlurmOptions::default());
        run_table2(&t, &out, &executor, false, &ProgressBar::hidden()).map_err(|e| e.to_string())
    });
    // Cancel the first task seen running its run (its start line is in its log), once.
    let name = job_name("table2", &slurm_out.join("slurm"));
    let started = Instant::now();
    let index = 'found: loop {
        assert!(started.elapsed() < LIMIT, "no task of {name} ever ran");
        for (id, state) in queue(&name) {
            let Some(index) = id.rsplit('_').next().and_then(|i| i.parse::<usize>().ok()) else {
                continue;
            };
            let log = std::fs::read_to_string(log_path(&slurm_out.join("slurm"), index));
            // Task i is row i / 2, seed i % 2 + 1; one that already wrote its shard is done.
            let row = ["random", "evolved", "failure"][index.min(5) / 2];
            let done = slurm_out
                .join(format!("{row}/seed-{}/result.postcard", index % 2 + 1))
                .exists();
            if state == "R" && !done && log.is_ok_and(|l| l.contains("launch::executor::task")) {
                let ok = Command::new("scancel").arg(&id).status().expect("scancel");
                assert!(ok.success());
                break 'found index;
            }
        }
        std::thread::sleep(Duration::from_millis(100));
    };

    // Meanwhile the same table locally.
    run_table2(
        &table,
        &local_out,
        &Executor::local(1),
        false,
        &ProgressBar::hidden(),
    )
    .expect("every local run ends");
    let runs = driver
        .recv_timeout(LIMIT)
        .expect("the Slurm driver ends in time")
        .expect("every Slurm run ends");
    assert_eq!(runs.len(), 6);

    // The cancelled task ran twice: its log holds both attempts and Slurm's cancellation.
    let log = std::fs::read_to_string(log_path(&slurm_out.join("slurm"), index)).expect("log");
    assert!(log.contains("CANCELLED"), "{log}");
    assert_eq!(log.matches("launch::executor::task").count(), 2, "{log}");

    assert_eq!(
        without_wall(&local_out.join("runs.csv")),
        without_wall(&slurm_out.join("runs.csv"))
    );
    for file in ["table2.csv", "table2.toml", "random/seed-2/evaluations.csv"] {
        let a = std::fs::read(local_out.join(file)).expect("local");
        let b = std::fs::read(slurm_out.join(file)).expect("slurm");
        assert!(a == b, "{file} differs between the executors");
    }
}

/// A tiny, fast evolution (as in launch/tests/evolve.rs).
fn tiny() -> EvolveSpec {
    let text = "[evolution]\npopulation = 6\ngenerations = 3\nseed = 5\ninitial_nodes = 3\n\
                [evolution.limits]\nmax_modules = 5\nmax_dof = 4\n[evolution.selection]\n\
                elite = 1\n[evaluation]\ntime = 3.0\nphysics = \"fast\"\n";
    EvolveSpec::from_toml(text, Path::new("tiny.toml")).expect("valid spec")
}

/// Every file under `dir` but the Slurm executor's, by relative path.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).expect("dir").flatten() {
            let path = entry.path();
            let relative = path.strip_prefix(root).expect("under root").to_path_buf();
            if relative.starts_with("slurm") {
                continue;
            }
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                out.insert(relative, std::fs::read(&path).expect("file"));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

#[test]
fn an_evolution_of_three_generations_is_the_same_on_slurm_as_locally() {
    cluster();
    let dir = tempfile::tempdir().expect("dir");
    let (local_out, slurm_out) = (dir.path().join("local"), dir.path().join("slurm"));
    let spec = tiny();
    let file = Path::new("tiny.toml");
    let local = run_evolution(
        &spec,
        file,
        &local_out,
        &EvolveOptions::default(),
        &ProgressBar::hidden(),
    )
    .expect("evolves locally");
    let options = EvolveOptions {
        executor: Some(slurm(SlurmOptions {
            genomes_per_task: Some(2),
            ..SlurmOptions::default()
        })),
        ..EvolveOptions::default()
    };
    let (s, out) = (spec.clone(), slurm_out.clone());
    let on_slurm = bounded(move || {
        run_evolution(
            &s,
            Path::new("tiny.toml"),
            &out,
            &options,
            &ProgressBar::hidden(),
        )
        .map_err(|e| e.to_string())
    })
    .recv_timeout(LIMIT)
    .expect("the Slurm driver ends in time")
    .expect("evolves on Slurm");
    assert!(on_slurm.finished);
    assert_eq!(local.history, on_slurm.history);
    // One array per generation, 6 genomes in 3 tasks of 2 (elites are not evaluated again).
    assert!(
        slurm_out
            .join("slurm/generation-002/shard-0.postcard")
            .exists()
    );
    assert!(
        slurm_out
            .join("slurm/generation-000/shard-2.postcard")
            .exists()
    );
    let (a, b) = (files(&local_out), files(&slurm_out));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (name, bytes) in &a {
        assert!(
            *bytes == b[name],
            "{} differs between the executors",
            name.display()
        );
    }
}

/// A sweep of six runs of a few seconds each.
fn slow_sweep(dir: &Path, executor: &str) -> PathBuf {
    let path = dir.join("sweep.toml");
    let robot = repo().join("robots/snake.toml");
    let text = format!(
        "robot = {:?}\nduration = 40.0\nseeds = [1, 2, 3]\nlatency = [0.0]\nloss = [0.0, 0.3]\n\
         variants = [\"independent\"]\nwindow = 4.0\nexecutor = \"{executor}\"\n\
         [slurm]\npoll_seconds = 0.5\n",
        robot.display().to_string()
    );
    std::fs::write(&path, text).expect("write");
    path
}

fn sweep_driver(file: &Path, out_flag: &str, out: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_yamor"))
        .args(["experiment", "link-sweep"])
        .arg(file)
        .args([out_flag])
        .arg(out)
        .args(["--jobs", "1"])
        // The tasks inherit it: their start line stays, which counts their attempts.
        .env("YAMOR_LOG", "warn,launch::executor::task=info")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("yamor starts")
}

/// The run shards under `out` and their modification times.
fn shards(out: &Path) -> BTreeMap<PathBuf, SystemTime> {
    let mut found = BTreeMap::new();
    let Ok(cells) = std::fs::read_dir(out.join("runs")) else {
        return found;
    };
    for cell in cells.flatten() {
        for run in std::fs::read_dir(cell.path())
            .into_iter()
            .flatten()
            .flatten()
        {
            let shard = run.path().join("result.postcard");
            if let Ok(meta) = std::fs::metadata(&shard) {
                found.insert(shard, meta.modified().expect("mtime"));
            }
        }
    }
    found
}

/// Kills the driver once `at_least` runs are complete, starts it again with `--resume` and
/// checks that the runs complete before the restart were not run again and the results equal
/// an uninterrupted local sweep's.
fn killed_and_resumed(executor: &str) -> (PathBuf, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("dir");
    let file = slow_sweep(dir.path(), executor);
    let out = dir.path().join("out");
    let mut driver = sweep_driver(&file, "--out", &out);
    let started = Instant::now();
    while shards(&out).len() < 2 {
        assert!(started.elapsed() < LIMIT, "no run completed");
        assert!(
            driver.try_wait().expect("wait").is_none(),
            "the driver ended"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    driver.kill().expect("SIGKILL");
    let _ = driver.wait();
    let before = shards(&out);
    assert!(before.len() < 6, "the sweep was already done: {before:?}");

    let mut resumed = sweep_driver(&file, "--resume", &out);
    let started = Instant::now();
    let status = loop {
        if let Some(status) = resumed.try_wait().expect("wait") {
            break status;
        }
        if started.elapsed() > LIMIT {
            let _ = resumed.kill();
            panic!("the resumed driver did not end");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(status.success(), "the resumed driver failed");
    let after = shards(&out);
    assert_eq!(after.len(), 6);
    for (shard, time) in &before {
        assert_eq!(after[shard], *time, "{} was run again", shard.display());
    }

    let reference = dir.path().join("reference");
    launch::experiment::link_sweep(
        &file,
        None,
        &reference,
        &Executor::local(2),
        false,
        &ProgressBar::hidden(),
    )
    .expect("the sweep runs");
    assert_eq!(
        std::fs::read(reference.join("results.csv")).expect("reference"),
        std::fs::read(out.join("results.csv")).expect("resumed")
    );
    (out, dir)
}

#[test]
fn a_killed_slurm_driver_started_again_finishes_without_running_a_run_twice() {
    cluster();
    let (out, _dir) = killed_and_resumed("slurm");
    // Every task ran exactly once: the second driver waited for the first one's tasks.
    for i in 0..6 {
        let log = std::fs::read_to_string(log_path(&out.join("slurm"), i)).expect("log");
        assert_eq!(
            log.matches("launch::executor::task").count(),
            1,
            "task {i}: {log}"
        );
    }
}

#[test]
fn a_killed_local_driver_started_again_finishes_without_redoing_completed_runs() {
    killed_and_resumed("local");
}

#[test]
fn a_task_that_always_dies_is_submitted_again_then_the_driver_fails_naming_it() {
    cluster();
    let dir = tempfile::tempdir().expect("dir");
    let out = dir.path().join("out");
    let file = repo().join("experiments/tiny-sweep.toml");
    // Every task's "yamor" exits 1 without a shard, as a task killed on its node would.
    let executor = slurm(SlurmOptions {
        yamor: Some(PathBuf::from("/bin/false")),
        max_resubmissions: Some(1),
        ..SlurmOptions::default()
    });
    let (o, f) = (out.clone(), file.clone());
    let e = bounded(move || {
        launch::experiment::link_sweep(&f, None, &o, &executor, false, &ProgressBar::hidden())
            .map(|_| ())
            .map_err(|e| e.to_string())
    })
    .recv_timeout(LIMIT)
    .expect("the driver ends in time")
    .expect_err("no task can succeed");
    assert!(
        e.contains("link-sweep: task ")
            && e.contains("seed 1)")
            && e.contains("ended 2 times without its result")
            && e.contains("task-"),
        "{e}"
    );
    // The driver cancelled the rest: nothing of the sweep stays in the queue.
    let name = job_name("link-sweep", &out.join("slurm"));
    let started = Instant::now();
    while !queue(&name).is_empty() {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "{:?}",
            queue(&name)
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}
