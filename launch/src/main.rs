//! `yamor`: the YaMoR simulator's command line. All logic lives in the `launch` library.

use anyhow::{Context, Result, bail};
use clap::Parser;
use launch::bench;
use launch::cli::{
    BenchArgs, CheckArgs, Cli, Command, EvolveArgs, ExperimentCommand, ExportArgs, InjectArgs,
    RenderArgs, RunArgs, ScenarioArgs, SimArgs, ViewArgs,
};
use launch::console::{self, PlainEvery, Progress};
use launch::evolve::{EvolveOptions, EvolveSpec, run_evolution};
use launch::executor::Executor;
use launch::inject;
use launch::input::{self, Overrides};
use launch::outcome::Outcome;
use launch::run::run_processes;
use launch::sim::{run_sim, run_with_master};
use launch::supervisor::{PsTable, list_runs, registry};
use physics_server::summary::Summary;
use protocol::run_files::RunFile;
use protocol::scenario::{OptimizerSpec, OptimizerStart, Scenario};
use protocol::{Robot, Role};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    // Per-evaluation and per-process lines would bury the progress and the result
    // (YAMOR_LOG=info brings them back).
    console::init_logging(console::DEFAULT_FILTER);
    let result = match cli.command {
        Command::Sim(args) => sim(args),
        Command::Optimize(args) => optimize(args),
        Command::Run(args) => run(args),
        Command::Ps => ps(),
        Command::Kill(args) => kill(args),
        Command::Restart(args) => restart(args),
        Command::Check(args) => check(args),
        Command::Bench(args) => bench_command(args),
        Command::Evolve(args) => evolve(args),
        Command::Render(args) => render(args),
        Command::View(args) => view(args),
        Command::Export(args) => export(args),
        Command::Experiment(ExperimentCommand::LinkSweep(args)) => link_sweep(args),
        Command::Experiment(ExperimentCommand::Table2(args)) => table2(args),
        Command::Experiment(ExperimentCommand::Sensitivity(args)) => sensitivity(args),
        Command::Task(args) => task(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", launch::one_sentence(&e));
            std::process::ExitCode::FAILURE
        }
    }
}

fn default_out(scenario: &Scenario, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| {
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        PathBuf::from("runs").join(format!(
            "{}-seed{}-{now}",
            scenario.robot.name, scenario.file.seed
        ))
    })
}

/// The progress of a run: a bar on a terminal, else a plain line every
/// [`console::EVALUATIONS_PER_LINE`] evaluations (or every tenth of the run).
fn progress_bar(what: &str) -> Progress {
    Progress::new(
        what,
        &format!("{{spinner}} {what} {{bar:30}} {{percent}}% ({{eta}} left) {{msg}}"),
        PlainEvery::Evaluations(console::EVALUATIONS_PER_LINE),
    )
}

/// The last lines of a run: a failure's effect, then what happened and what to do next.
fn report(summary: &Summary, out: &Path, processes: Option<usize>) {
    let modules = Robot::load(&RunFile::Robot.path(out)).map_or(0, |r| r.len());
    match launch::fault_report::write(out, modules) {
        Ok(Some(f)) => println!(
            "fault: {} failed at {} s; speed before {:.4} m/s, right after {:.4} m/s{}{}; {}",
            f.first_failed,
            f.first_failure,
            f.speed_before,
            f.speed_right_after,
            f.speed_at_end
                .map_or(String::new(), |s| format!(", at the end {s:.4} m/s")),
            f.speed_after_adaptation
                .map_or(String::new(), |s| format!(", after adaptation {s:.4} m/s")),
            f.note
        ),
        Ok(None) => {}
        Err(e) => eprintln!("cannot write faults.toml: {e}"),
    }
    println!("{}", Outcome::read(out, summary.clone(), processes));
}

fn load(file: &Path, common: &ScenarioArgs, realtime: bool) -> Result<Scenario> {
    let overrides = Overrides {
        duration: common.duration,
        seed: common.seed,
        realtime,
    };
    let scenario = input::load(file, overrides)?;
    input::preflight(&scenario, file)?;
    Ok(scenario)
}

fn sim(args: SimArgs) -> Result<()> {
    let scenario = load(&args.file, &args.common, false)?;
    let out = default_out(&scenario, args.common.out);
    tracing::info!(robot = %scenario.robot.name, modules = scenario.robot.len(), out = %out.display(), "sim");
    let scenario_file = input::is_scenario(&args.file).then_some(args.file.as_path());
    let progress = progress_bar("sim");
    let summary = run_sim(&scenario, scenario_file, &out, progress.bar())
        .with_context(|| format!("yamor sim {}", args.file.display()))?;
    progress.finish();
    report(&summary, &out, None);
    Ok(())
}

fn optimize(args: SimArgs) -> Result<()> {
    let scenario = load(&args.file, &args.common, false)?;
    let master = master_node::setup::optimizing_master(&scenario)
        .with_context(|| format!("yamor optimize {}", args.file.display()))?;
    let out = default_out(&scenario, args.common.out);
    let progress = progress_bar("optimize");
    let (summary, _) = run_with_master(&scenario, Some(&args.file), &out, progress.bar(), master)
        .with_context(|| format!("yamor optimize {}", args.file.display()))?;
    progress.finish();
    report(&summary, &out, None);
    Ok(())
}

fn run(args: RunArgs) -> Result<()> {
    let scenario = load(&args.file, &args.common, args.realtime)?;
    let out = default_out(&scenario, args.common.out);
    tracing::info!(
        robot = %scenario.robot.name,
        processes = scenario.robot.len() + 2,
        out = %out.display(),
        "run"
    );
    let progress = progress_bar("run");
    let result = run_processes(&scenario, &args.file, &out, progress.bar())
        .with_context(|| format!("yamor run {}", args.file.display()))?;
    progress.finish();
    report(&result.summary, &out, Some(result.outcome.exits.len()));
    Ok(())
}

fn ps() -> Result<()> {
    let runs = list_runs(&registry::default_dir());
    // Run domains a killed supervisor left without a registry entry, found from their files.
    for (domain, n) in launch::supervisor::stale::sweep(&runs) {
        eprintln!(
            "removed the stale run domain {} ({n} entries)",
            domain.prefix
        );
    }
    if runs.is_empty() {
        println!("no live runs");
    } else {
        print!("{}", PsTable(&runs));
    }
    Ok(())
}

fn kill(args: InjectArgs) -> Result<()> {
    let run = inject::find_run(&args.run)?;
    let name = inject::process_name(&run, &args.module)?;
    let pid = inject::kill(&run, &name)?;
    println!("killed {name} (pid {pid}) of run {}", run.run_dir.display());
    Ok(())
}

fn restart(args: InjectArgs) -> Result<()> {
    let run = inject::find_run(&args.run)?;
    let name = inject::process_name(&run, &args.module)?;
    inject::restart(&run, &name, std::time::Duration::from_secs(10))?;
    println!(
        "the supervisor starts {name} again in run {}",
        run.run_dir.display()
    );
    Ok(())
}

fn check(args: CheckArgs) -> Result<()> {
    let mut bad = 0;
    for file in &args.files {
        // The same loading and checks as `yamor sim` and `yamor run` (input::preflight: the
        // physics server's assembly, the master's set-up), so that what passes here runs.
        let scenario = match input::load(file, Overrides::default())
            .and_then(|s| input::preflight(&s, file).map(|()| s))
        {
            Ok(s) => s,
            Err(e) => {
                println!("{e}");
                bad += 1;
                continue;
            }
        };
        if input::is_scenario(file) {
            let s = &scenario;
            println!(
                "{}: ok: scenario of robot '{}', {} s, seed {}, {:?}, {}",
                file.display(),
                s.robot.name,
                s.file.duration,
                s.file.seed,
                s.file.clock,
                match s.file.optimizer {
                    Some(o) => format!("online optimisation from a {:?} start", o.start),
                    None => format!("{} changes", s.file.changes.len()),
                }
            );
            continue;
        }
        let robot = &scenario.robot;
        let rigid = robot
            .modules
            .iter()
            .filter(|m| m.role == Role::Rigid)
            .count();
        let mirrored = robot.modules.iter().filter(|m| m.mirrored).count();
        println!(
            "{}: ok: robot '{}', {} modules ({} oscillating, {rigid} rigid, {mirrored} \
             mirrored)",
            file.display(),
            robot.name,
            robot.len(),
            robot.len() - rigid
        );
    }
    if bad > 0 {
        bail!("{bad} of {} files are not valid", args.files.len());
    }
    Ok(())
}

fn evolve(args: EvolveArgs) -> Result<()> {
    let mut spec = EvolveSpec::load(&args.spec)?;
    if let Some(threads) = args.threads {
        spec.threads = Some(threads);
    }
    let (out, resume) = match (args.resume, args.out) {
        (Some(dir), _) => (dir, true),
        (None, Some(dir)) => (dir, false),
        (None, None) => {
            let now = SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs());
            let dir = format!("evolve-seed{}-{now}", spec.evolution.seed);
            (PathBuf::from("runs").join(dir), false)
        }
    };
    tracing::info!(
        population = spec.evolution.population,
        generations = spec.evolution.generations,
        threads = spec.thread_count(),
        out = %out.display(),
        "evolve"
    );
    let progress = Progress::new(
        "evolve",
        "{spinner} {msg} {bar:30} {pos}/{len} genomes ({eta} left)",
        PlainEvery::Message,
    );
    let executor = Executor::choose(
        spec.executor,
        spec.slurm.as_ref(),
        args.executor.executor,
        &args.executor.slurm(),
        spec.thread_count(),
    )
    .with_context(|| format!("yamor evolve {}", args.spec.display()))?;
    let options = EvolveOptions {
        resume,
        stop_after: args.stop_after,
        executor: Some(executor),
    };
    let outcome = run_evolution(&spec, &args.spec, &out, &options, progress.bar())
        .with_context(|| format!("yamor evolve {}", args.spec.display()))?;
    progress.finish();
    for s in &outcome.history {
        println!(
            "generation {:3}: best {:+.4} m/s, mean {:+.4}, worst {:+.4} ({} modules, {} DOF)",
            s.generation, s.best, s.mean, s.worst, s.best_modules, s.best_dof
        );
    }
    println!(
        "{} evaluations in {:.1} s ({:.2} per second); best {:.4} m/s; {}; run directory {} \
         (best.toml, generations.csv, fitness.png)",
        outcome.evaluations,
        outcome.wall_seconds,
        outcome.evaluations as f64 / outcome.wall_seconds.max(1e-9),
        outcome.best,
        if outcome.finished {
            "finished".to_string()
        } else {
            format!("stopped: resume with --resume {}", out.display())
        },
        out.display()
    );
    Ok(())
}

fn bench_command(args: BenchArgs) -> Result<()> {
    if args.accuracy {
        return accuracy_command(&args);
    }
    if let Some(spec_file) = &args.evolve {
        let spec = EvolveSpec::load(spec_file)?;
        let report = bench::bench_evolve(&spec, args.repeat);
        println!("{report}");
        return Ok(());
    }
    let robot = Robot::load(&args.robot)?;
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        bail!("--seconds: {} is not a positive duration", args.seconds);
    }
    println!(
        "yamor bench: robot '{}' ({} modules)",
        robot.name,
        robot.len()
    );
    let report = bench::bench(&robot, args.seconds, args.repeat)?;
    println!("{report}");
    if args.processes {
        let scenario = Scenario::for_robot(robot.clone(), args.robot.clone(), args.seconds, 0)?;
        let report = bench::bench_processes(&scenario, &args.robot).map_err(anyhow::Error::msg)?;
        println!("{report}");
    }
    if args.optimize {
        let mut scenario = Scenario::for_robot(robot, args.robot.clone(), args.seconds, 0)?;
        scenario.file.optimizer = Some(OptimizerSpec {
            start: OptimizerStart::Random,
            symmetric: true,
            stop_when_converged: false,
        });
        let report = bench::bench_processes(&scenario, &args.robot).map_err(anyhow::Error::msg)?;
        println!("{}", bench::OptimizationBenchReport(report));
    }
    Ok(())
}

/// `yamor bench --accuracy`: today's physics and every `--physics` configuration against the
/// reference.
fn accuracy_command(args: &BenchArgs) -> Result<()> {
    let robots = args
        .robot
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_default();
    let today = physics_server::WorldConfig::default();
    // Today's physics with the friction 0.1 % higher: how far a trajectory drifts from a change
    // that should not matter (the chaos floor of each figure).
    let nudged = physics_server::WorldConfig {
        friction: today.friction * 1.001,
        ..today
    };
    let mut candidates = vec![
        ("today".to_string(), today),
        ("today mu+0.1%".to_string(), nudged),
    ];
    for text in &args.physics {
        candidates.push((text.clone(), launch::accuracy::parse_physics(text)?));
    }
    let seconds = launch::accuracy::DISPLACEMENT_TIME;
    let report = launch::accuracy::measure(&robots, &candidates, seconds, &|name| {
        eprintln!("measuring {name}")
    })?;
    println!("{report}");
    Ok(())
}

fn render(args: RenderArgs) -> Result<()> {
    if !(args.elevation > 0.0 && args.elevation < 90.0) {
        bail!("--elevation: {} degrees is not in (0, 90)", args.elevation);
    }
    let request = yamor_viewer::RenderRequest {
        from: args.from,
        to: args.to,
        snapshots: args.frames,
        fps: args.fps,
        view: yamor_viewer::View {
            width: args.width,
            height: args.height,
            azimuth: args.azimuth.to_radians(),
            elevation: args.elevation.to_radians(),
        },
        out_dir: args.out,
    };
    let progress = Progress::new(
        "render",
        "{spinner} render {bar:30} {percent}% ({eta} left)",
        PlainEvery::Tenth,
    );
    let bar = progress.bar();
    let rendered = yamor_viewer::render_run(&args.run_dir, &request, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .with_context(|| format!("yamor render {}", args.run_dir.display()))?;
    progress.finish();
    println!(
        "{} ({} frames at {} fps); {} (snapshots at {} s)",
        rendered.gif.display(),
        rendered.gif_frames,
        args.fps,
        rendered.strip.display(),
        rendered
            .snapshot_times
            .iter()
            .map(|t| format!("{t:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

fn view(args: ViewArgs) -> Result<()> {
    let page = yamor_viewer::write_page(&args.run_dir, args.out.as_deref())
        .with_context(|| format!("yamor view {}", args.run_dir.display()))?;
    println!(
        "{} (open it in a browser; it needs no network)",
        page.display()
    );
    Ok(())
}

fn export(args: ExportArgs) -> Result<()> {
    if !args.mcap {
        bail!("say which format: --mcap");
    }
    let (path, counts) = yamor_viewer::write_mcap(&args.run_dir, args.out.as_deref())
        .with_context(|| format!("yamor export {}", args.run_dir.display()))?;
    let topics: Vec<String> = counts
        .messages
        .iter()
        .map(|(topic, n)| format!("{topic} {n}"))
        .collect();
    println!("{}: {}", path.display(), topics.join(", "));
    Ok(())
}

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

fn runs_bar(what: &str) -> Progress {
    Progress::new(
        what,
        &format!("{{spinner}} {what} {{bar:30}} {{pos}}/{{len}} runs ({{elapsed}}, {{eta}} left)"),
        PlainEvery::Tenth,
    )
}

fn link_sweep(args: launch::cli::LinkSweepArgs) -> Result<()> {
    let context = || format!("yamor experiment link-sweep {}", args.file.display());
    let resume = args.resume.is_some();
    let out = args
        .resume
        .or(args.out)
        .unwrap_or_else(|| timestamped("link-sweep"));
    let jobs = jobs_or_cores(args.jobs)?;
    let file = launch::experiment::Sweep::load(&args.file)
        .with_context(context)?
        .file;
    let executor = Executor::choose(
        file.executor,
        file.slurm.as_ref(),
        args.executor.executor,
        &args.executor.slurm(),
        jobs,
    )
    .with_context(context)?;
    let progress = runs_bar("link sweep");
    let results =
        launch::experiment::link_sweep(&args.file, &out, &executor, resume, progress.bar())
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

fn table2(args: launch::cli::Table2Args) -> Result<()> {
    use launch::experiment::table2::{Table2, run_table2, table::markdown_table};
    let context = || format!("yamor experiment table2 {}", args.file.display());
    let mut table = Table2::load(&args.file)
        .and_then(|t| t.with(args.seeds, args.minutes))
        .with_context(context)?;
    table.file.keep_telemetry |= args.keep_telemetry;
    let resume = args.resume.is_some();
    let out = args
        .resume
        .or(args.out)
        .unwrap_or_else(|| timestamped("table2"));
    let jobs = jobs_or_cores(args.jobs)?;
    let executor = Executor::choose(
        table.file.executor,
        table.file.slurm.as_ref(),
        args.executor.executor,
        &args.executor.slurm(),
        jobs,
    )
    .with_context(context)?;
    let started = std::time::Instant::now();
    let progress = runs_bar("table2");
    let runs = run_table2(&table, &out, &executor, resume, progress.bar()).with_context(context)?;
    progress.finish();
    println!("{}", markdown_table(&runs));
    let wall = started.elapsed().as_secs_f64();
    let simulated: f64 = runs.iter().map(|r| r.summary.minutes).sum();
    let run_walls: f64 = runs.iter().map(|r| r.wall).sum();
    let on = match &executor {
        Executor::Local { jobs } => format!("on {jobs} threads"),
        Executor::Slurm(_) => "as Slurm tasks".to_string(),
    };
    println!(
        "{} runs {on} in {wall:.0} s wall: {simulated:.0} simulated minutes, \
         {:.2} wall s per simulated minute, {:.2}x parallel speed-up (sum of the runs' wall \
         times / wall); table2.md, table2.csv, runs.csv and the figures in {}",
        runs.len(),
        wall / simulated.max(1e-9),
        run_walls / wall.max(1e-9),
        out.display()
    );
    Ok(())
}

fn sensitivity(args: launch::cli::SensitivityArgs) -> Result<()> {
    use launch::experiment::sensitivity::{Sensitivity, run_sensitivity};
    let context = || format!("yamor experiment sensitivity {}", args.file.display());
    let grid = Sensitivity::load(&args.file)
        .and_then(|g| g.with(args.seeds, args.minutes))
        .with_context(context)?;
    let resume = args.resume.is_some();
    let out = (args.resume.or(args.out)).unwrap_or_else(|| timestamped("sensitivity"));
    let (kind, slurm) = (args.executor.executor, args.executor.slurm());
    let jobs = jobs_or_cores(args.jobs)?;
    let (file_kind, file_slurm) = (grid.file.executor, grid.file.slurm.as_ref());
    let executor =
        Executor::choose(file_kind, file_slurm, kind, &slurm, jobs).with_context(context)?;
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

/// `yamor task` (hidden): one task of an experiment, as a Slurm array task runs it.
fn task(args: launch::cli::TaskArgs) -> Result<()> {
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
