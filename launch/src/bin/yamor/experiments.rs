//! The experiments: `yamor experiment link-sweep | table2 | sensitivity | learners`, and `yamor task`, one
//! run of an experiment in its own process (what Slurm's array tasks run).

use anyhow::{Context, Result, bail};
use launch::console::{PlainEvery, Progress};
use launch::executor::{Executor, ExecutorError, ExecutorKind, SlurmOptions};
use std::path::PathBuf;
use std::time::{SystemTime, UNIX_EPOCH};

/// `runs/<name>-<unix time>`.
fn timestamped(name: &str) -> PathBuf {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    PathBuf::from("runs").join(format!("{name}-{now}"))
}

/// `--jobs`, else the number of cores.
fn jobs_or_cores(jobs: Option<usize>) -> Result<usize> {
    let jobs = jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    if jobs == 0 {
        bail!("--jobs: needs at least one");
    }
    Ok(jobs)
}

/// Where an experiment writes (`--resume DIR`, else `--out DIR`, else `runs/<name>-<unix
/// time>`) and whether it resumes.
fn out_dir(resume: Option<PathBuf>, out: Option<PathBuf>, name: &str) -> (PathBuf, bool) {
    let resuming = resume.is_some();
    let dir = resume.or(out).unwrap_or_else(|| timestamped(name));
    (dir, resuming)
}

/// The executor the command line asks for over the experiment file's (`jobs` threads when
/// local).
fn executor(
    file_kind: Option<ExecutorKind>,
    file_slurm: Option<&SlurmOptions>,
    args: &launch::cli::ExecutorArgs,
    jobs: usize,
) -> Result<Executor, ExecutorError> {
    Executor::choose(file_kind, file_slurm, args.executor, &args.slurm(), jobs)
}

/// Stops before any run starts when the binary lacks the engine the runs ask for.
fn built_in(engine: Option<physics_server::EngineKind>) -> Result<()> {
    Ok(physics_server::check_built_in(engine.unwrap_or_default())?)
}

fn runs_bar(what: &str) -> Progress {
    Progress::new(
        what,
        &format!("{{spinner}} {what} {{bar:30}} {{pos}}/{{len}} runs ({{elapsed}}, {{eta}} left)"),
        PlainEvery::Tenth,
    )
}

pub(crate) fn link_sweep(args: launch::cli::LinkSweepArgs) -> Result<()> {
    let context = || format!("yamor experiment link-sweep {}", args.file.display());
    let (out, resume) = out_dir(args.resume, args.out, "link-sweep");
    let jobs = jobs_or_cores(args.jobs)?;
    let file = launch::experiment::Sweep::load(&args.file)
        .with_context(context)?
        .file;
    built_in(args.engine.engine.or(file.engine))?;
    let executor =
        executor(file.executor, file.slurm.as_ref(), &args.executor, jobs).with_context(context)?;
    let progress = runs_bar("link sweep");
    let results = launch::experiment::link_sweep(
        &args.file,
        args.engine.engine,
        &out,
        &executor,
        resume,
        progress.bar(),
    )
    .with_context(context)?;
    progress.finish();
    let runs: usize = results.iter().map(|c| c.runs.len()).sum();
    println!(
        "{} cells, {runs} runs; results.csv, report.md and plots in {}",
        results.len(),
        out.display()
    );
    Ok(())
}

pub(crate) fn table2(args: launch::cli::Table2Args) -> Result<()> {
    use launch::experiment::table2::{Table2, finished_runs, run_table2, table::markdown_table};
    let context = || format!("yamor experiment table2 {}", args.file.display());
    let mut table = Table2::load(&args.file)
        .and_then(|t| t.with(args.seeds, args.minutes))
        .and_then(|t| t.with_engine(args.engine.engine))
        .with_context(context)?;
    built_in(table.file.world.as_ref().and_then(|w| w.engine))?;
    table.file.keep_telemetry |= args.keep_telemetry;
    let (out, resume) = out_dir(args.resume, args.out, "table2");
    let jobs = jobs_or_cores(args.jobs)?;
    let (file_kind, file_slurm) = (table.file.executor, table.file.slurm.as_ref());
    let executor = executor(file_kind, file_slurm, &args.executor, jobs).with_context(context)?;
    // The runs an earlier sitting finished are in the table but not in this sitting's figures.
    let earlier = if resume {
        finished_runs(&out).with_context(context)?
    } else {
        Vec::new()
    };
    let started = std::time::Instant::now();
    let progress = runs_bar("table2");
    let runs = run_table2(&table, &out, &executor, resume, progress.bar()).with_context(context)?;
    progress.finish();
    println!("{}", markdown_table(&runs));
    let wall = started.elapsed().as_secs_f64();
    let now: Vec<_> = runs
        .iter()
        .filter(|r| !earlier.contains(&(r.row, r.seed)))
        .collect();
    let simulated: f64 = now.iter().map(|r| r.summary.minutes).sum();
    let run_walls: f64 = now.iter().map(|r| r.wall).sum();
    let on = match &executor {
        Executor::Local { jobs } => format!("on {jobs} threads"),
        Executor::Slurm(_) => "as Slurm tasks".to_string(),
    };
    let kept = match runs.len() - now.len() {
        0 => String::new(),
        k => format!(" ({k} more kept from an earlier sitting)"),
    };
    if now.is_empty() {
        println!(
            "nothing left to run: all {} runs were kept from an earlier sitting; table2.md, \
             table2.csv, runs.csv and the figures in {}",
            runs.len(),
            out.display()
        );
        return Ok(());
    }
    println!(
        "{} runs{kept} {on} in {wall:.0} s wall: {simulated:.0} simulated minutes, \
         {:.2} wall s per simulated minute, {:.2}x parallel speed-up (sum of the runs' wall \
         times / wall); table2.md, table2.csv, runs.csv and the figures in {}",
        now.len(),
        wall / simulated.max(1e-9),
        run_walls / wall.max(1e-9),
        out.display()
    );
    Ok(())
}

pub(crate) fn sensitivity(args: launch::cli::SensitivityArgs) -> Result<()> {
    use launch::experiment::sensitivity::{Sensitivity, run_sensitivity};
    let context = || format!("yamor experiment sensitivity {}", args.file.display());
    let grid = Sensitivity::load(&args.file)
        .and_then(|g| g.with(args.seeds, args.minutes))
        .and_then(|g| g.with_engine(args.engine.engine))
        .with_context(context)?;
    built_in(grid.file.world.as_ref().and_then(|w| w.engine))?;
    let (out, resume) = out_dir(args.resume, args.out, "sensitivity");
    let jobs = jobs_or_cores(args.jobs)?;
    let (file_kind, file_slurm) = (grid.file.executor, grid.file.slurm.as_ref());
    let executor = executor(file_kind, file_slurm, &args.executor, jobs).with_context(context)?;
    let started = std::time::Instant::now();
    let progress = runs_bar("sensitivity");
    let how = (resume, args.report_only);
    let runs = run_sensitivity(&grid, &out, &executor, how, progress.bar());
    progress.finish();
    let runs = runs.with_context(context)?;
    let simulated: f64 = runs.iter().flatten().map(|r| r.summary.minutes).sum();
    println!(
        "{} cells, {} runs in {:.0} s wall ({simulated:.0} simulated minutes); runs.csv, \
         cells.csv, report.md and the heatmaps in {}",
        runs.len(),
        runs.iter().map(Vec::len).sum::<usize>(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

pub(crate) fn learners(args: launch::cli::LearnersArgs) -> Result<()> {
    use launch::experiment::learners::{Learners, run_learners};
    let context = || format!("yamor experiment learners {}", args.file.display());
    let learners = Learners::load(&args.file)
        .and_then(|l| l.with(args.seeds, args.minutes))
        .with_context(context)?;
    let (out, resume) = out_dir(args.resume, args.out, "learners");
    let jobs = jobs_or_cores(args.jobs)?;
    let (file_kind, file_slurm) = (learners.file.executor, learners.file.slurm.as_ref());
    let executor = executor(file_kind, file_slurm, &args.executor, jobs).with_context(context)?;
    let started = std::time::Instant::now();
    let progress = runs_bar("learners");
    let how = (resume, args.report_only);
    let runs = run_learners(&learners, &out, &executor, how, progress.bar());
    progress.finish();
    let runs = runs.with_context(context)?;
    let simulated: f64 = runs.iter().flatten().map(|r| r.summary.minutes).sum();
    println!(
        "{} cells, {} runs in {:.0} s wall ({simulated:.0} simulated minutes); learners.md, \
         learners.csv, runs.csv and the plots in {}",
        runs.len(),
        runs.iter().map(Vec::len).sum::<usize>(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// `yamor task` (hidden): one task of an experiment, as a Slurm array task runs it.
pub(crate) fn task(args: launch::cli::TaskArgs) -> Result<()> {
    launch::executor::task::run(args.kind, &args.out, args.index, args.generation).with_context(
        || {
            format!(
                "yamor task {:?} {} --index {}",
                args.kind,
                args.out.display(),
                args.index
            )
        },
    )?;
    Ok(())
}
