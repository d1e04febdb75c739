//! The `yamor` command line.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// The YaMoR firmware simulator: modular robots that learn to walk.
#[derive(Debug, Parser)]
#[command(name = "yamor", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a robot in one process (lockstep, in-memory bus) and write a run directory.
    Sim(SimArgs),
    /// Validate a robot file and say what is wrong with it.
    Check(CheckArgs),
    /// Measure simulation speed: physics alone against the full in-process sim.
    Bench(BenchArgs),
}

/// `yamor sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// The robot file (TOML).
    pub robot: PathBuf,
    /// Simulated duration, s.
    #[arg(long, default_value_t = 20.0)]
    pub duration: f64,
    /// Seed of the oscillators' random initial states.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run directory to write; default runs/<robot>-seed<N>-<unix time>.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `yamor check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Robot files to validate.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

/// `yamor bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// The robot to measure.
    #[arg(long, default_value = "robots/eleven.toml")]
    pub robot: PathBuf,
    /// Simulated seconds per measurement.
    #[arg(long, default_value_t = 30.0)]
    pub seconds: f64,
    /// Repetitions of each measurement; the best is reported.
    #[arg(long, default_value_t = 3)]
    pub repeat: u32,
}
