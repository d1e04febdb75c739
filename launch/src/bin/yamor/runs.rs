//! The run commands: `yamor sim`, `optimize`, `run`, `ps`, `kill`, `restart` and `check`.

use anyhow::{Context, Result, bail};
use in_process::{run_sim, run_with_master};
use launch::cli::{CheckArgs, InjectArgs, RunArgs, ScenarioArgs, SimArgs};
use launch::console::{self, PlainEvery, Progress};
use launch::inject;
use launch::input::{self, Overrides};
use launch::outcome::Outcome;
use launch::run::run_processes;
use launch::supervisor::{PsTable, list_runs, registry};
use physics_server::summary::Summary;
use protocol::run_files::RunFile;
use protocol::scenario::Scenario;
use protocol::{Robot, Role};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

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
        engine: common.engine.engine,
    };
    let scenario = input::load(file, overrides)?;
    input::preflight(&scenario, file)?;
    Ok(scenario)
}

pub(crate) fn sim(args: SimArgs) -> Result<()> {
    let scenario = load(&args.file, &args.common, false)?;
    let out = default_out(&scenario, args.common.out);
    eprintln!(
        "sim: robot '{}' ({} modules) in one process, {} simulated s, into {}",
        scenario.robot.name,
        scenario.robot.len(),
        scenario.file.duration,
        out.display()
    );
    let scenario_file = input::is_scenario(&args.file).then_some(args.file.as_path());
    let progress = progress_bar("sim");
    let summary = run_sim(&scenario, scenario_file, &out, progress.bar())
        .with_context(|| format!("yamor sim {}", args.file.display()))?;
    progress.finish();
    launch::world_figure::write(&out)?;
    report(&summary, &out, None);
    Ok(())
}

pub(crate) fn optimize(args: SimArgs) -> Result<()> {
    let scenario = load(&args.file, &args.common, false)?;
    let master = master_node::setup::optimizing_master(&scenario)
        .with_context(|| format!("yamor optimize {}", args.file.display()))?;
    let out = default_out(&scenario, args.common.out);
    eprintln!(
        "optimize: robot '{}' ({} modules) in one process, at most {} simulated s, into {}",
        scenario.robot.name,
        scenario.robot.len(),
        scenario.file.duration,
        out.display()
    );
    let progress = progress_bar("optimize");
    let (summary, _) = run_with_master(&scenario, Some(&args.file), &out, progress.bar(), master)
        .with_context(|| format!("yamor optimize {}", args.file.display()))?;
    progress.finish();
    launch::world_figure::write(&out)?;
    report(&summary, &out, None);
    Ok(())
}

pub(crate) fn run(args: RunArgs) -> Result<()> {
    let scenario = load(&args.file, &args.common, args.realtime)?;
    let out = default_out(&scenario, args.common.out);
    eprintln!(
        "run: robot '{}' as {} processes (a module process each, the master, the physics \
         server), {} simulated s, into {}",
        scenario.robot.name,
        scenario.robot.len() + 2,
        scenario.file.duration,
        out.display()
    );
    let progress = progress_bar("run");
    let result = run_processes(&scenario, &args.file, &out, progress.bar())
        .with_context(|| format!("yamor run {}", args.file.display()))?;
    progress.finish();
    report(&result.summary, &out, Some(result.outcome.exits.len()));
    Ok(())
}

pub(crate) fn ps() -> Result<()> {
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

pub(crate) fn kill(args: InjectArgs) -> Result<()> {
    let run = inject::find_run(&args.run)?;
    let name = inject::process_name(&run, &args.module)?;
    let pid = inject::kill(&run, &name)?;
    println!("killed {name} (pid {pid}) of run {}", run.run_dir.display());
    Ok(())
}

pub(crate) fn restart(args: InjectArgs) -> Result<()> {
    let run = inject::find_run(&args.run)?;
    let name = inject::process_name(&run, &args.module)?;
    inject::restart(&run, &name, std::time::Duration::from_secs(10))?;
    println!(
        "the supervisor starts {name} again in run {}",
        run.run_dir.display()
    );
    Ok(())
}

pub(crate) fn check(args: CheckArgs) -> Result<()> {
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
