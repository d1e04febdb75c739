//! The offline commands: `yamor evolve` (the GA) and `yamor bench`.

use anyhow::{Context, Result, bail};
use launch::bench;
use launch::cli::{BenchArgs, EvolveArgs};
use launch::console::{PlainEvery, Progress};
use launch::evolve::{EvolveOptions, EvolveSpec, run_evolution};
use launch::executor::Executor;
use protocol::Robot;
use protocol::scenario::{OptimizerSpec, OptimizerStart, Scenario};
use std::path::PathBuf;
use std::time::{SystemTime, UNIX_EPOCH};

pub(crate) fn evolve(args: EvolveArgs) -> Result<()> {
    let mut spec = EvolveSpec::load(&args.spec)?;
    if let Some(threads) = args.threads {
        spec.threads = Some(threads);
    }
    if let Some(engine) = args.engine.engine {
        spec.world.get_or_insert_default().engine = Some(engine);
    }
    physics_server::check_built_in(spec.world_config().engine)?;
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

pub(crate) fn bench_command(args: BenchArgs) -> Result<()> {
    if args.accuracy {
        return accuracy(&args);
    }
    if let Some(spec_file) = &args.evolve {
        let mut spec = EvolveSpec::load(spec_file)?;
        if let Some(engine) = args.engine {
            spec.world.get_or_insert_default().engine = Some(engine);
        }
        physics_server::check_built_in(spec.world_config().engine)?;
        let report = bench::bench_evolve(&spec, args.repeat);
        println!("{report}");
        return Ok(());
    }
    let seconds = positive_seconds(args.seconds.unwrap_or(BENCH_SECONDS))?;
    if !args.chain.is_empty() {
        let scratch =
            std::env::temp_dir().join(format!("yamor-bench-chain-{}", std::process::id()));
        for engine in bench_engines(args.engine)? {
            let report = bench::bench_chains(&args.chain, seconds, engine, &scratch);
            let _ = std::fs::remove_dir_all(&scratch);
            println!("{}", report?);
        }
        return Ok(());
    }
    let robot = Robot::load(&args.robot)?;
    println!(
        "yamor bench: robot '{}' ({} modules)",
        robot.name,
        robot.len()
    );
    if !args.physics.is_empty() {
        let candidates = args
            .physics
            .iter()
            .map(|text| Ok((text.clone(), launch::accuracy::parse_physics(text)?)))
            .collect::<Result<Vec<_>>>()?;
        let report = bench::bench_physics_against(&robot, seconds, args.repeat, &candidates)?;
        println!("{report}");
        return Ok(());
    }
    let mut side_by_side = bench::EnginesBenchReport {
        robot: robot.name.clone(),
        engines: Vec::new(),
    };
    for engine in bench_engines(args.engine)? {
        let world = physics_server::WorldConfig {
            engine,
            ..physics_server::WorldConfig::default()
        };
        let physics = bench::bench(&robot, &world, seconds, args.repeat)?;
        println!("{physics}");
        let mut processes = None;
        if args.processes {
            let mut scenario = Scenario::for_robot(robot.clone(), args.robot.clone(), seconds, 0)?;
            scenario.file.world = Some(protocol::scenario::WorldSection {
                engine: Some(engine),
                ..Default::default()
            });
            let report = bench::bench_processes_paired(&scenario, &args.robot, args.repeat)?;
            println!("{engine}: {report}");
            processes = Some(report);
        }
        side_by_side.engines.push(bench::EngineBench {
            engine,
            physics,
            processes,
        });
    }
    if side_by_side.engines.len() > 1 {
        println!("{side_by_side}");
    }
    if args.optimize {
        let mut scenario = Scenario::for_robot(robot, args.robot.clone(), seconds, 0)?;
        scenario.file.optimizer = Some(OptimizerSpec {
            start: OptimizerStart::Random,
            symmetric: true,
            stop_when_converged: false,
            ..OptimizerSpec::default()
        });
        scenario.file.world = args.engine.map(|engine| protocol::scenario::WorldSection {
            engine: Some(engine),
            ..Default::default()
        });
        let report = bench::bench_processes(&scenario, &args.robot)?;
        println!("{}", bench::OptimizationBenchReport(report));
    }
    Ok(())
}

/// `yamor bench --accuracy`: every engine built in (or `--engine`'s) against its own and the
/// other's fine reference, and every `--physics` configuration.
fn accuracy(args: &BenchArgs) -> Result<()> {
    let robots = args
        .robot
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_default();
    let engines = bench_engines(args.engine)?;
    let mut candidates = Vec::new();
    for text in &args.physics {
        candidates.push((text.clone(), launch::accuracy::parse_physics(text)?));
    }
    let seconds = positive_seconds(args.seconds.unwrap_or(launch::accuracy::DISPLACEMENT_TIME))?;
    let report = launch::accuracy::measure(&robots, &engines, &candidates, seconds, &|name| {
        eprintln!("measuring {name}")
    })?;
    println!("{report}");
    Ok(())
}

/// Simulated seconds of a `yamor bench` measurement without `--seconds`.
const BENCH_SECONDS: f64 = 30.0;

/// `--seconds`, if it is a positive duration.
fn positive_seconds(seconds: f64) -> Result<f64> {
    if !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seconds: {seconds} is not a positive duration");
    }
    Ok(seconds)
}

/// The engines `yamor bench` measures: `--engine`'s, else every engine built in.
fn bench_engines(
    engine: Option<physics_server::EngineKind>,
) -> Result<Vec<physics_server::EngineKind>> {
    match engine {
        Some(engine) => {
            physics_server::check_built_in(engine)?;
            Ok(vec![engine])
        }
        None => Ok(physics_server::engines_built_in().to_vec()),
    }
}
