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
    /// Run a scenario (or a robot file) in one process (lockstep, in-memory bus).
    Sim(SimArgs),
    /// Run a scenario's online optimisation (its [optimizer] section) in one process.
    Optimize(SimArgs),
    /// Run a scenario as processes: one per module, a master, a physics server, over iceoryx2.
    Run(RunArgs),
    /// List live runs and their processes.
    Ps,
    /// Validate robot and scenario files and say what is wrong with them.
    Check(CheckArgs),
    /// Measure simulation speed: physics alone against the full in-process sim.
    Bench(BenchArgs),
    /// Experiments over many in-process runs.
    #[command(subcommand)]
    Experiment(ExperimentCommand),
}

/// `yamor experiment ...`.
#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// Sweep emulated link latency x loss (independent and bursty): phase-lock error, time to
    /// lock and speed of the robot file's gait; writes results.csv, plots and report.md.
    LinkSweep(LinkSweepArgs),
}

/// `yamor experiment link-sweep`.
#[derive(Debug, Args)]
pub struct LinkSweepArgs {
    /// The sweep file (see experiments/link-sweep.toml).
    pub file: PathBuf,
    /// Output directory; default runs/link-sweep-<unix time>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Simulations run in parallel; default the number of cores.
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// `yamor sim` and `yamor optimize`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// A scenario file, or a robot file (run for 20 s with seed 0 unless told otherwise).
    pub file: PathBuf,
    #[command(flatten)]
    pub common: ScenarioArgs,
}

/// `yamor run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario file (or a robot file).
    pub file: PathBuf,
    #[command(flatten)]
    pub common: ScenarioArgs,
    /// Pace ticks to the wall clock (10 ms) instead of lockstep.
    #[arg(long)]
    pub realtime: bool,
}

/// What every run command may override in a scenario, and where it writes.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// Simulated duration, s (overrides the scenario's).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Seed of the oscillators' random initial states (overrides the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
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
    /// Also measure `yamor run` (one process per module) against `yamor sim`.
    #[arg(long)]
    pub processes: bool,
    /// Also measure online optimisation (random start): wall seconds per simulated minute, in
    /// one process and as processes.
    #[arg(long)]
    pub optimize: bool,
}
