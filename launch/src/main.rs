//! `yamor`: the YaMoR simulator's command line. All logic lives in the `launch` library.

use anyhow::{Context, Result, bail};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use launch::cli::{BenchArgs, CheckArgs, Cli, Command, SimArgs};
use launch::sim::run_sim;
use launch::{SimConfig, bench};
use protocol::{Robot, Role};
use std::path::PathBuf;
use std::time::{SystemTime, UNIX_EPOCH};

fn main() -> std::process::ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("YAMOR_LOG")
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sim(args) => sim(args),
        Command::Check(args) => check(args),
        Command::Bench(args) => bench_command(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn sim(args: SimArgs) -> Result<()> {
    let robot = Robot::load(&args.robot)?;
    let out = args.out.unwrap_or_else(|| {
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        PathBuf::from("runs").join(format!("{}-seed{}-{now}", robot.name, args.seed))
    });
    let config = SimConfig {
        seed: args.seed,
        ..SimConfig::default()
    };
    let progress = ProgressBar::new(0).with_style(
        ProgressStyle::with_template("{spinner} sim {bar:30} {percent}% ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    tracing::info!(robot = %robot.name, modules = robot.len(), out = %out.display(), "sim");
    let summary = run_sim(robot, &args.robot, &config, args.duration, &out, &progress)
        .with_context(|| format!("yamor sim {}", args.robot.display()))?;
    println!(
        "mean forward speed {:.4} m/s (settled {:.4} m/s, ground-plane {:.4} m/s) over {} s; \
         {:.1}x real time; run directory {}",
        summary.mean_forward_speed,
        summary.settled_forward_speed,
        summary.ground_speed,
        summary.duration,
        summary.speed_up,
        out.display()
    );
    Ok(())
}

fn check(args: CheckArgs) -> Result<()> {
    let mut bad = 0;
    for file in &args.files {
        match Robot::load(file) {
            Ok(robot) => {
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
            Err(e) => {
                println!("{e}");
                bad += 1;
            }
        }
    }
    if bad > 0 {
        bail!("{bad} of {} files are not valid", args.files.len());
    }
    Ok(())
}

fn bench_command(args: BenchArgs) -> Result<()> {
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
    Ok(())
}
