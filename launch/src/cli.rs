//! The `yamor` command line.

use crate::executor::task::TaskKind;
use crate::executor::{ExecutorKind, SlurmOptions};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// The YaMoR firmware simulator: modular robots that learn to walk.
#[derive(Debug, Parser)]
#[command(name = "yamor", version, about, after_help = EXAMPLES)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// `yamor --help`: the paper's tasks, one command each (README.md has the tour).
const EXAMPLES: &str = "\
Examples (the paper's tasks; README.md has the tour):
  yamor run scenarios/quickstart.toml --out runs/quickstart   learn to walk online (Powell), a process per module
  yamor view runs/quickstart                                  replay it in 3-D (runs/quickstart/view.html)
  yamor experiment table2 --seeds 2 --minutes 5               Table II and Fig. 4, 5, 6 (a quick look)
  yamor render runs/quickstart --from 10 --to 20 --frames 6   Fig. 7: a strip of snapshots and a GIF
  yamor run scenarios/fault-limb.toml                         the failure experiment: a limb's module dies
  yamor evolve scenarios/evolve-quick.toml --out runs/evolve  the GA: co-evolve robots and gaits

Every subcommand's --help shows an example.";

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario (or a robot file) in one process (lockstep, in-memory bus).
    #[command(after_help = "\
Examples:
  yamor sim robots/snake.toml --duration 20 --seed 3     the robot file's gait, 20 s
  yamor sim runs/quickstart/best-robot.toml              walk a learned gait again
  yamor sim scenarios/fault-limb.toml                    the failure experiment, in one process")]
    Sim(SimArgs),
    /// Run a scenario's online optimisation (its [optimizer] section) in one process.
    #[command(after_help = "\
Examples:
  yamor optimize scenarios/optimize-eleven.toml --out runs/eleven    11 DOF, random start, Powell
  yamor optimize scenarios/optimize-snake.toml --duration 60         a quick one
Ends with the speed learned, the best gait (RUN/best-robot.toml) and how to see it.")]
    Optimize(SimArgs),
    /// Run a scenario as processes: one per module, a master, a physics server, over iceoryx2.
    #[command(after_help = "\
Examples:
  yamor run scenarios/quickstart.toml --out runs/quickstart    the README's main job: learn to walk
  yamor run scenarios/fault-limb.toml                          a limb's first module dies at 60 s
  yamor run scenarios/gait-change.toml --realtime              paced to the wall clock
Processes' logs: RUN/logs/<process>.log; the supervisor's: RUN/logs/supervisor.log.")]
    Run(RunArgs),
    /// List live runs and their processes.
    #[command(after_help = "\
Example:
  yamor ps        run ids, directories and every process's pid and state")]
    Ps,
    /// Kill a module's (or the master's) process in a live run: SIGKILL, a real fault.
    #[command(after_help = "\
Examples (in a second terminal while `yamor run ... --out runs/quickstart` runs):
  yamor kill runs/quickstart shoulder     the left limb's first module dies
  yamor kill runs/quickstart master       the supervisor restarts it; it resumes its checkpoint")]
    Kill(InjectArgs),
    /// Start a killed module's (or the master's) process again in a live run.
    #[command(after_help = "\
Example:
  yamor restart runs/quickstart shoulder  a new process rejoins and locks again")]
    Restart(InjectArgs),
    /// Validate robot and scenario files and say what is wrong with them.
    #[command(after_help = "\
Example:
  yamor check robots/*.toml scenarios/*.toml runs/evolve/best.toml")]
    Check(CheckArgs),
    /// Measure simulation speed: physics alone against the full in-process sim.
    #[command(after_help = "\
Examples:
  yamor bench                                      physics alone against the in-process sim
  yamor bench --processes --optimize               also yamor run, and online optimisation
  yamor bench --physics 1,10,6 --repeat 6          physics alone under other solver settings
  yamor bench --accuracy --engine mujoco --physics mujoco:step=1ms   a MuJoCo candidate's errors
  yamor bench --evolve scenarios/evolve-quick.toml genome evaluations per second")]
    Bench(BenchArgs),
    /// Co-evolve robots and their gaits with a genetic algorithm (in process, all cores).
    #[command(after_help = "\
Examples (the paper's Section IV):
  yamor evolve scenarios/evolve-quick.toml --out runs/evolve
  yamor evolve scenarios/evolve-quick.toml --resume runs/evolve     go on from the checkpoint
  yamor optimize runs/evolve/optimize-best.toml                     then optimise the best online")]
    Evolve(EvolveArgs),
    /// Render a run: an animated GIF (run.gif) and a strip of snapshots (strip.png, as the
    /// paper's Fig. 7) from its recorded poses.
    #[command(after_help = "\
Example (the paper's Fig. 7):
  yamor render runs/quickstart --from 10 --to 20 --frames 6    runs/quickstart/strip.png, run.gif")]
    Render(RenderArgs),
    /// Write a self-contained HTML page (view.html) that replays a run in 3-D.
    #[command(after_help = "\
Example:
  yamor view runs/quickstart     then open runs/quickstart/view.html (view.html#t=8: paused at 8 s)")]
    View(ViewArgs),
    /// Export for other tools: a run as an MCAP file (run.mcap) with telemetry, evaluations,
    /// faults and the robot as a 3-D scene; or a robot as MJCF, MuJoCo's model format.
    #[command(after_help = "\
Examples:
  yamor export runs/quickstart --mcap    runs/quickstart/run.mcap, for Foxglove and MCAP tools
  yamor export robots/eleven.toml --mjcf    eleven.xml, for MuJoCo's viewer (python -m mujoco.viewer)")]
    Export(ExportArgs),
    /// Experiments over many in-process runs.
    #[command(
        subcommand,
        after_help = "\
Examples:
  yamor experiment table2 --seeds 2 --minutes 5                 Table II, Fig. 4-6: a quick look
  yamor experiment link-sweep experiments/tiny-sweep.toml       Bluetooth latency x loss, 2 x 2
  yamor experiment sensitivity --seeds 1 --minutes 2            Table II over stall torque x friction
  yamor experiment learners --seeds 1 --minutes 2               Powell, CMA-ES and SPSA compared"
    )]
    Experiment(ExperimentCommand),
    /// One task of an experiment in this process, as a Slurm array task runs it
    /// (docs/cluster.md).
    #[command(
        hide = true,
        after_help = "\
Example (what a Slurm array task of `yamor experiment table2 --executor slurm` runs):
  yamor task table2 runs/table2 --index 3"
    )]
    Task(TaskArgs),
}

/// `yamor task` (hidden): what a Slurm array task runs.
#[derive(Debug, Args)]
pub struct TaskArgs {
    /// What the driver submitted.
    #[arg(value_enum)]
    pub kind: TaskKind,
    /// The experiment's output directory (shared with the driver).
    pub out: PathBuf,
    /// The task's number (the driver passes $SLURM_ARRAY_TASK_ID).
    #[arg(long)]
    pub index: usize,
    /// `evolve`: the generation.
    #[arg(long)]
    pub generation: Option<usize>,
}

/// Where an experiment's runs are executed (docs/cluster.md); each flag overrides the file's.
#[derive(Debug, Clone, Default, Args)]
pub struct ExecutorArgs {
    /// `local`: threads on this machine; `slurm`: Slurm job arrays (default: the file's
    /// `executor`, else local).
    #[arg(long, value_enum)]
    pub executor: Option<ExecutorKind>,
    /// Slurm: the partition (sbatch --partition).
    #[arg(long)]
    pub partition: Option<String>,
    /// Slurm: the account (sbatch --account).
    #[arg(long)]
    pub account: Option<String>,
    /// Slurm: the time limit of one task (sbatch --time, e.g. 1:30:00).
    #[arg(long)]
    pub time_limit: Option<String>,
    /// Slurm: CPUs per task (sbatch --cpus-per-task; default 1).
    #[arg(long)]
    pub cpus_per_task: Option<u32>,
    /// Slurm: one more sbatch argument, e.g. --sbatch-arg=--qos=long (repeatable).
    #[arg(long = "sbatch-arg", allow_hyphen_values = true)]
    pub sbatch_args: Vec<String>,
    /// Slurm: how often a task that died is submitted again before giving up (default 2).
    #[arg(long)]
    pub max_resubmissions: Option<u32>,
}

impl ExecutorArgs {
    /// The Slurm options these flags set.
    pub fn slurm(&self) -> SlurmOptions {
        SlurmOptions {
            partition: self.partition.clone(),
            account: self.account.clone(),
            time_limit: self.time_limit.clone(),
            cpus_per_task: self.cpus_per_task,
            sbatch_args: self.sbatch_args.clone(),
            max_resubmissions: self.max_resubmissions,
            ..SlurmOptions::default()
        }
    }
}

/// The physics engine of a command that takes a scenario (docs/model.md, "The engines").
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct EngineArgs {
    /// The physics engine, over the file's `[world] engine`: rapier (the default), mujoco or ode
    /// (a binary built with --features mujoco or --features ode).
    #[arg(long, value_name = "rapier|mujoco|ode")]
    pub engine: Option<physics_server::EngineKind>,
}

/// `yamor evolve`.
#[derive(Debug, Args)]
pub struct EvolveArgs {
    /// The evolve spec (TOML: [evolution] and [evaluation]).
    pub spec: PathBuf,
    /// Run directory to write; default runs/evolve-seed<N>-<unix time>.
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Resume the run in this directory from its checkpoint (the spec may raise generations).
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Evaluation threads (default: the spec's, else all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Stop after this many generations (resume later with --resume).
    #[arg(long)]
    pub stop_after: Option<usize>,
    #[command(flatten)]
    pub engine: EngineArgs,
    #[command(flatten)]
    pub executor: ExecutorArgs,
}

/// `yamor render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The run directory.
    pub run_dir: PathBuf,
    /// First time shown, s (default: the start of the recording).
    #[arg(long)]
    pub from: Option<f64>,
    /// Last time shown, s (default: the end of the recording, at most 30 s after --from).
    #[arg(long)]
    pub to: Option<f64>,
    /// Snapshots in the strip, evenly spaced from --from to --to.
    #[arg(long, default_value_t = 6)]
    pub frames: usize,
    /// Frames per second of the GIF (25 = the default pose rate: real time).
    #[arg(long, default_value_t = 25.0)]
    pub fps: f64,
    /// Width of a frame (and of each strip panel), px.
    #[arg(long, default_value_t = 480)]
    pub width: u32,
    /// Height of a frame, px.
    #[arg(long, default_value_t = 320)]
    pub height: u32,
    /// Camera azimuth, degrees (-90: from the robot's right side, its start heading to the right).
    #[arg(long, default_value_t = -70.0, allow_negative_numbers = true)]
    pub azimuth: f64,
    /// Camera elevation, degrees, in (0, 90).
    #[arg(long, default_value_t = 28.0)]
    pub elevation: f64,
    /// Folder for run.gif and strip.png (default: the run directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `yamor view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// The run directory.
    pub run_dir: PathBuf,
    /// The page to write (default: RUN_DIR/view.html).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `yamor export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The run directory (--mcap), or a robot or scenario file (--mjcf).
    pub input: PathBuf,
    /// Write a run as an MCAP file.
    #[arg(long, required_unless_present = "mjcf", conflicts_with = "mjcf")]
    pub mcap: bool,
    /// Write the assembled robot in its initial pose on the scenario's ground as MJCF: bodies,
    /// hinges, the servos as actuators, friction, gravity, the 2 ms step of the MuJoCo engine.
    #[arg(long)]
    pub mjcf: bool,
    /// The file to write (default: RUN_DIR/run.mcap; for --mjcf the input's name with .xml, in
    /// the current directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `yamor experiment ...`.
#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// Sweep emulated link latency x loss (independent and bursty): phase-lock error, time to
    /// lock and speed of the robot file's gait; writes results.csv, plots and report.md.
    #[command(after_help = "\
Examples:
  yamor experiment link-sweep experiments/tiny-sweep.toml --out runs/tiny    a 2 x 2 grid, seconds
  yamor experiment link-sweep experiments/link-sweep.toml --jobs 2          the full grid")]
    LinkSweep(LinkSweepArgs),
    /// The paper's Table II: online optimisation from a random start, from the evolved gait and
    /// from the evolved gait with a limb's first module failed, several seeds each; writes
    /// table2.md and table2.csv beside the paper's numbers, runs.csv, Fig. 4, 5 and 6.
    #[command(after_help = "\
Examples:
  yamor experiment table2 --seeds 2 --minutes 5 --out runs/table2-quick    a quick look
  yamor experiment table2 --out runs/table2                                3 x 10 runs of 60 min")]
    Table2(Table2Args),
    /// Rows of Table II (random start and failure) over a grid of world parameters (stall
    /// torque x friction by default), few seeds and minutes each: which physical parameter
    /// moves the speeds towards the paper's; writes runs.csv, cells.csv, report.md, heatmaps.
    #[command(after_help = "\
Examples:
  yamor experiment sensitivity --out runs/sensitivity                 4 x 3 cells, 2 seeds, 10 min
  yamor experiment sensitivity --seeds 1 --minutes 2 --jobs 2         a quick look
  yamor experiment sensitivity --resume runs/sensitivity              go on where it stopped
  yamor experiment sensitivity --resume runs/sensitivity --report-only   the outputs so far
Axes: any numeric field of [world] (friction, gravity, body_mass_fraction, contact_hz,
servo.stall_torque, servo.no_load_speed, servo.stiffness, servo.damping).")]
    Sensitivity(SensitivityArgs),
    /// Table II's rows on some robots for every online learner (Powell, CMA-ES, SPSA), the same
    /// simulated minutes each; writes learners.md, learners.csv, runs.csv and a Fig. 5 per
    /// learner (docs/learners.md).
    #[command(after_help = "\
Examples:
  yamor experiment learners --out runs/learners                   2 robots x 3 learners x 3 rows
  yamor experiment learners --seeds 1 --minutes 2 --jobs 2        a quick look
  yamor experiment learners --resume runs/learners                go on where it stopped
  yamor experiment learners --resume runs/learners --report-only  the outputs so far")]
    Learners(LearnersArgs),
}

/// `yamor experiment learners`.
#[derive(Debug, Args)]
pub struct LearnersArgs {
    /// The learners file (seeds, minutes, rows, learners, robots).
    #[arg(default_value = "experiments/learners.toml")]
    pub file: PathBuf,
    /// Runs per robot, learner and row (seeds 1 to N), instead of the file's.
    #[arg(long)]
    pub seeds: Option<u64>,
    /// Simulated minutes per run at most, instead of the file's.
    #[arg(long)]
    pub minutes: Option<f64>,
    /// Output directory; default runs/learners-<unix time>.
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Go on with the comparison in this directory: the runs whose directories are complete
    /// stay.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// With --resume: run nothing, write the CSVs, report and plots from the runs complete so
    /// far.
    #[arg(long, requires = "resume")]
    pub report_only: bool,
    /// Simulations run in parallel; default the number of cores.
    #[arg(long)]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub executor: ExecutorArgs,
}

/// `yamor experiment sensitivity`.
#[derive(Debug, Args)]
pub struct SensitivityArgs {
    /// The sensitivity file (robot, rows, seeds, minutes, the grid's axes).
    #[arg(default_value = "experiments/sensitivity.toml")]
    pub file: PathBuf,
    /// Runs per row and cell (seeds 1 to N), instead of the file's.
    #[arg(long)]
    pub seeds: Option<u64>,
    /// Simulated minutes per run at most, instead of the file's.
    #[arg(long)]
    pub minutes: Option<f64>,
    /// Output directory; default runs/sensitivity-<unix time>.
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Go on with the grid in this directory: the runs whose directories are complete stay.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// With --resume: run nothing, write the CSVs, report and heatmaps from the runs complete
    /// so far (of a grid still running or stopped).
    #[arg(long, requires = "resume")]
    pub report_only: bool,
    /// Simulations run in parallel; default the number of cores.
    #[arg(long)]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub engine: EngineArgs,
    #[command(flatten)]
    pub executor: ExecutorArgs,
}

/// `yamor experiment table2`.
#[derive(Debug, Args)]
pub struct Table2Args {
    /// The table2 file (robot, seeds, minutes, the failed module).
    #[arg(default_value = "experiments/table2.toml")]
    pub file: PathBuf,
    /// Runs per scenario (seeds 1 to N), instead of the file's.
    #[arg(long)]
    pub seeds: Option<u64>,
    /// Simulated minutes per run at most, instead of the file's.
    #[arg(long)]
    pub minutes: Option<f64>,
    /// Keep every run's telemetry.csv and poses.csv (about 80 kB per simulated second), not
    /// only the first seed's.
    #[arg(long)]
    pub keep_telemetry: bool,
    /// Output directory; default runs/table2-<unix time>.
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Go on with the table in this directory: the runs whose directories are complete stay.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Simulations run in parallel; default the number of cores.
    #[arg(long)]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub engine: EngineArgs,
    #[command(flatten)]
    pub executor: ExecutorArgs,
}

/// `yamor experiment link-sweep`.
#[derive(Debug, Args)]
pub struct LinkSweepArgs {
    /// The sweep file (see experiments/link-sweep.toml).
    pub file: PathBuf,
    /// Output directory; default runs/link-sweep-<unix time>.
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Go on with the sweep in this directory: the runs whose directories are complete stay.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Simulations run in parallel; default the number of cores.
    #[arg(long)]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub engine: EngineArgs,
    #[command(flatten)]
    pub executor: ExecutorArgs,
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
    /// Simulated duration, s (overrides the scenario's). Every timed entry the shorter run
    /// does not reach ([[world.change]], [[change]], [faults] deaths, restarts and kill_master
    /// at or after it) is left out, with one warning that says how many.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Seed of the oscillators' random initial states (overrides the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run directory to write; default runs/<robot>-seed<N>-<unix time>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub engine: EngineArgs,
}

/// `yamor kill` and `yamor restart`.
#[derive(Debug, Args)]
pub struct InjectArgs {
    /// The run: its directory, its directory's name, or its run id (see `yamor ps`).
    pub run: String,
    /// The module id (as in the robot file), or `master`.
    pub module: String,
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
    /// Simulated seconds per measurement (default 30; with --accuracy the displacements' time,
    /// default 20).
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Repetitions of each measurement: the best is reported, except for --processes, whose
    /// sim/run pairs are reported as median and spread.
    #[arg(long, default_value_t = 3)]
    pub repeat: u32,
    /// Also measure `yamor run` (one process per module) against `yamor sim`, in --repeat pairs
    /// taking turns.
    #[arg(long)]
    pub processes: bool,
    /// Also measure online optimisation (random start): wall seconds per simulated minute, in
    /// one process and as processes.
    #[arg(long)]
    pub optimize: bool,
    /// Measure genome evaluations per second of `yamor evolve` instead (this evolve spec's
    /// evaluation; random genomes of its GA), on one thread and on all cores.
    #[arg(long, value_name = "SPEC")]
    pub evolve: Option<PathBuf>,
    /// Measure accuracy instead: the 20 s displacement of the library robots' gaits and of three
    /// random gaits, and the servo's step and tracking, against each engine's fine reference
    /// (rapier: 8 sweeps, 0.125 ms substeps; MuJoCo: 0.25 ms steps), for today's physics and
    /// every --physics configuration.
    #[arg(long)]
    pub accuracy: bool,
    /// A physics configuration to measure beside today's: rapier's STEPS_PER_TICK,SUBSTEPS,SWEEPS[,w]
    /// (e.g. 1,10,6) or MuJoCo's mujoco:[step=DURATION][,contact=DURATION][,integrator=NAME]
    /// (e.g. mujoco:step=1ms,contact=4ms; integrators implicitfast, euler, rk4, implicit).
    /// Repeatable. With --accuracy: its errors against its engine's reference; without: the
    /// physics alone replaying the sim's setpoints, its wall time over its engine's today in
    /// --repeat rounds.
    #[arg(long = "physics", value_name = "CONFIG")]
    pub physics: Vec<String>,
    /// Measure `yamor run` against `yamor sim` on chains of these lengths instead (e.g.
    /// 4,8,16,32,64): wall times, the bus's cost per process per tick, and the run's memory (PSS
    /// of its processes, files in /dev/shm). --seconds sets the simulated time of each run.
    #[arg(long, value_name = "N,N,...", value_delimiter = ',')]
    pub chain: Vec<usize>,
    /// Measure this engine only (default: every engine built in, side by side; --evolve and
    /// --optimize: the file's engine, else rapier).
    #[arg(long, value_name = "rapier|mujoco|ode")]
    pub engine: Option<physics_server::EngineKind>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// Every command with its path, e.g. "yamor experiment table2".
    fn commands(c: &clap::Command, path: &str, all: &mut Vec<(String, clap::Command)>) {
        all.push((path.to_string(), c.clone()));
        for sub in c.get_subcommands() {
            commands(sub, &format!("{path} {}", sub.get_name()), all);
        }
    }

    #[test]
    fn yamor_help_and_every_subcommands_help_show_an_example() {
        let mut all = Vec::new();
        commands(&Cli::command(), "yamor", &mut all);
        assert!(all.len() > 15, "{} commands", all.len());
        for (path, mut command) in all {
            let help = command.render_help().to_string();
            let example = help
                .lines()
                .skip_while(|l| !l.starts_with("Example"))
                .nth(1)
                .unwrap_or_default();
            assert!(
                example.trim_start().starts_with(&path),
                "`{path} --help` shows no example of `{path}`:\n{help}"
            );
        }
    }
}
