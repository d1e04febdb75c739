//! The link sweep: a grid of parent-state policy x clock error x loss model (independent, bursty
//! with each burst length) x loss x latency, several seeds per cell, each an in-process simulation
//! of the robot file's gait, run in parallel; and, with a `[powell]` section, online optimisation
//! under some of those links ([`super::powell`]).
//!
//! ```toml
//! robot = "../robots/snake.toml"  # relative to the sweep file
//! duration = 30.0                 # simulated s per run
//! seeds = [1, 2, 3]               # random initial states (and link streams) per cell
//! latency = [0.0, 50.0, 100.0, 200.0]  # ms, on every link
//! loss = [0.0, 0.1, 0.3, 0.5]     # long-run loss rate per message
//! jitter = 0.0                    # ms, mean of the exponential latency tail (every cell)
//! variants = ["independent", "bursty"]
//! burst_length = [2.0, 8.0]       # bursty: mean burst lengths, messages (one number or a list)
//! policies = ["hold", "extrapolate-synced"]   # [firmware] parent_state (default ["hold"])
//! clock_ppm = [0.0, 100.0]        # [clocks] ppm: rate errors drawn per module (default [0])
//! lock_threshold = 0.1            # rad: locked once every child's error stays below it
//! window = 10.0                   # s: the phase error is averaged over the run's last window
//! executor = "local"              # or "slurm": every run a Slurm array task (docs/cluster.md)
//! engine = "rapier"               # the physics engine of every run (or "mujoco", "ode"; --engine)
//! [slurm]                         # optional: partition, account, time_limit, cpus_per_task, ...
//! [powell]                        # optional: online optimisation under the link (powell.rs)
//! ```
//!
//! The bursty variant has the same long-run loss as the independent one, from a Gilbert-Elliott
//! chain that loses every message in the bad state: r = 1 / burst_length and
//! p = loss * r / (1 - loss).

pub use super::cell::{Cell, cell_spec};
use super::metrics::PhaseLock;
use crate::executor::{Executor, ExecutorError, ExecutorKind, RunFailure, SlurmOptions, Work};
use in_process::{SimConfig, Simulation};
use indicatif::ProgressBar;
use physics_server::summary::{Summary, TrackRecorder};
use protocol::Robot;
use protocol::clock::{FirmwareTiming, ParentState};
use protocol::link::LinkPlan;
use protocol::scenario::ClocksSection;
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// How the loss of a cell is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// Every message lost independently.
    Independent,
    /// Losses in bursts (Gilbert-Elliott), the same long-run rate.
    Bursty,
}

impl Variant {
    /// Its name in files.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Independent => "independent",
            Variant::Bursty => "bursty",
        }
    }
}

/// A sweep file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The robot file, relative to the sweep file.
    pub robot: PathBuf,
    /// Simulated duration of each run, s.
    pub duration: f64,
    /// Seeds per cell.
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    /// Latencies, ms.
    pub latency: Vec<f64>,
    /// Loss rates, in [0, 1).
    pub loss: Vec<f64>,
    /// Mean of the exponential latency tail, ms.
    #[serde(default)]
    pub jitter: f64,
    /// Loss models.
    #[serde(default = "default_variants")]
    pub variants: Vec<Variant>,
    /// Mean burst lengths of the bursty variant, messages (>= 1): one number or a list.
    #[serde(default = "default_burst", deserialize_with = "one_or_many")]
    pub burst_length: Vec<f64>,
    /// Parent-state policies (the scenario's `[firmware] parent_state`).
    #[serde(default = "default_policies")]
    pub policies: Vec<ParentState>,
    /// Clock errors: every module's rate error drawn uniformly in [-ppm, +ppm] (the scenario's
    /// `[clocks] ppm`), ppm.
    #[serde(default = "default_ppm")]
    pub clock_ppm: Vec<f64>,
    /// Locked once every child's |phase error| stays below this, rad.
    #[serde(default = "default_threshold")]
    pub lock_threshold: f64,
    /// The phase error is averaged over the last `window` s of each run.
    #[serde(default = "default_window")]
    pub window: f64,
    /// Where the runs are executed (`--executor` overrides it); not part of the sweep as run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub executor: Option<ExecutorKind>,
    /// The Slurm executor's options (docs/cluster.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm: Option<SlurmOptions>,
    /// Online optimisation under some of the links ([`super::powell`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub powell: Option<super::powell_spec::PowellSpec>,
    /// The physics engine of every run (absent: rapier; `--engine` overrides it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine: Option<physics_server::EngineKind>,
}

/// A number or a list of numbers, as a list.
fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        One(f64),
        Many(Vec<f64>),
    }
    Ok(match OneOrMany::deserialize(d)? {
        OneOrMany::One(x) => vec![x],
        OneOrMany::Many(v) => v,
    })
}

fn default_seeds() -> Vec<u64> {
    vec![1, 2, 3]
}
fn default_variants() -> Vec<Variant> {
    vec![Variant::Independent, Variant::Bursty]
}
fn default_burst() -> Vec<f64> {
    vec![4.0]
}
fn default_policies() -> Vec<ParentState> {
    vec![ParentState::Hold]
}
fn default_ppm() -> Vec<f64> {
    vec![0.0]
}
fn default_threshold() -> f64 {
    0.1
}
fn default_window() -> f64 {
    10.0
}

/// A sweep could not be loaded or run.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("{}: cannot read: {message}", file.display())]
    Read { file: PathBuf, message: String },
    #[error("{}: not a valid sweep file: {message}", file.display())]
    Syntax { file: PathBuf, message: String },
    #[error("{}: field 'robot': {source}", file.display())]
    Robot {
        file: PathBuf,
        source: Box<protocol::RobotError>,
    },
    #[error("{}: field '{field}': {problem}", file.display())]
    Field {
        file: PathBuf,
        field: &'static str,
        problem: String,
    },
    #[error("cannot build the robot's world: {0}")]
    Build(#[from] physics_server::BuildError),
    #[error("cannot write {}: {message}", path.display())]
    Write { path: PathBuf, message: String },
    #[error("{}: {source}", file.display())]
    Executor {
        file: PathBuf,
        source: ExecutorError,
    },
    #[error(transparent)]
    Execution(#[from] ExecutorError),
    #[error("{}: {message}", dir.display())]
    Output { dir: PathBuf, message: String },
    #[error("run of cell {cell} seed {seed}: {message}")]
    Run {
        cell: usize,
        seed: u64,
        message: String,
    },
}

/// A validated sweep with its robot.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The file as written.
    pub file: SweepFile,
    /// The robot.
    pub robot: Robot,
    /// Every cell: policy by policy, clock error by clock error, loss model by loss model (the
    /// bursty one burst length by burst length), loss by loss, latency by latency.
    pub cells: Vec<Cell>,
}

impl Sweep {
    /// Loads and validates a sweep file.
    pub fn load(path: &Path) -> Result<Sweep, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|e| SweepError::Read {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let file: SweepFile = toml::from_str(&text).map_err(|e| SweepError::Syntax {
            file: path.to_path_buf(),
            message: protocol::quote::toml_error(&e, &text),
        })?;
        let robot_path = path.parent().unwrap_or(Path::new(".")).join(&file.robot);
        let robot = Robot::load(&robot_path).map_err(|e| SweepError::Robot {
            file: path.to_path_buf(),
            source: Box::new(e),
        })?;
        Sweep::new(file, robot, path)
    }

    /// Validates a sweep for a loaded robot; `path` names the file in errors.
    pub fn new(file: SweepFile, robot: Robot, path: &Path) -> Result<Sweep, SweepError> {
        let field = |field: &'static str, problem: String| SweepError::Field {
            file: path.to_path_buf(),
            field,
            problem,
        };
        let max = protocol::scenario::MAX_DURATION;
        if !(file.duration.is_finite() && file.duration > 0.0 && file.duration <= max) {
            return Err(field(
                "duration",
                format!("{} s is not in (0, {max}]", file.duration),
            ));
        }
        if file.seeds.is_empty() {
            return Err(field("seeds", "needs at least one seed".into()));
        }
        for (which, empty) in [
            ("latency", file.latency.is_empty()),
            ("loss", file.loss.is_empty()),
            ("variants", file.variants.is_empty()),
            ("burst_length", file.burst_length.is_empty()),
            ("policies", file.policies.is_empty()),
            ("clock_ppm", file.clock_ppm.is_empty()),
        ] {
            if empty {
                return Err(field(which, "needs at least one value".into()));
            }
        }
        let max_ppm = protocol::scenario::MAX_PPM;
        if let Some(p) = file
            .clock_ppm
            .iter()
            .find(|p| !(p.is_finite() && (0.0..=max_ppm).contains(*p)))
        {
            return Err(field(
                "clock_ppm",
                format!("{p} is not a rate error bound in [0, {max_ppm}] ppm"),
            ));
        }
        if let Some(l) = file.loss.iter().find(|l| !(0.0..1.0).contains(*l)) {
            return Err(field("loss", format!("{l} is not a loss rate in [0, 1)")));
        }
        if let Some(b) = file
            .burst_length
            .iter()
            .find(|b| !(b.is_finite() && **b >= 1.0))
        {
            return Err(field(
                "burst_length",
                format!("{b} is not a length >= 1 message"),
            ));
        }
        if let Some(powell) = &file.powell {
            powell
                .validate(file.jitter)
                .map_err(|(name, problem)| field(name, problem))?;
        }
        if !(file.lock_threshold.is_finite() && file.lock_threshold > 0.0) {
            return Err(field(
                "lock_threshold",
                format!("{} rad is not positive", file.lock_threshold),
            ));
        }
        if !(file.window.is_finite() && file.window > 0.0 && file.window <= file.duration) {
            return Err(field(
                "window",
                format!("{} s is not in (0, duration]", file.window),
            ));
        }
        if let Some(slurm) = &file.slurm {
            slurm.validate().map_err(|source| SweepError::Executor {
                file: path.to_path_buf(),
                source,
            })?;
        }
        let mut cells = Vec::new();
        let models: Vec<(Variant, f64)> = file
            .variants
            .iter()
            .flat_map(|&v| match v {
                Variant::Independent => vec![(v, 1.0)],
                Variant::Bursty => file.burst_length.iter().map(|&b| (v, b)).collect(),
            })
            .collect();
        for &policy in &file.policies {
            for &ppm in &file.clock_ppm {
                for &(variant, burst_length) in &models {
                    for &loss in &file.loss {
                        for &latency in &file.latency {
                            let spec = cell_spec(variant, latency, file.jitter, loss, burst_length);
                            spec.validate().map_err(|e| {
                                let name = match e.field {
                                    "latency" => "latency",
                                    "jitter" => "jitter",
                                    _ => "loss",
                                };
                                field(name, e.to_string())
                            })?;
                            cells.push(Cell {
                                policy,
                                ppm,
                                variant,
                                burst_length,
                                latency,
                                loss,
                                spec,
                            });
                        }
                    }
                }
            }
        }
        Ok(Sweep { file, robot, cells })
    }
}

/// What one run (one cell, one seed) measured (its shard, [`crate::executor::shard`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Index of the cell.
    pub cell: usize,
    /// The seed.
    pub seed: u64,
    /// Mean |phase-lock error| over the children and the last window, rad.
    pub phase_error: f64,
    /// Largest |phase-lock error| over the last window, rad.
    pub worst_error: f64,
    /// Time to lock, s (`None`: not locked at the end).
    pub lock_time: Option<f64>,
    /// Forward speed over the second half of the run, m/s.
    pub speed: f64,
    /// Fraction of the state messages lost on the robot's links.
    pub state_loss: f64,
    /// Parameter vectors the master had to resend.
    pub resends: u64,
}

/// One cell's runs.
#[derive(Debug, Clone, PartialEq)]
pub struct CellResult {
    /// The cell.
    pub cell: Cell,
    /// Its runs, by seed.
    pub runs: Vec<RunResult>,
}

impl CellResult {
    /// Mean of `f` over the runs.
    pub fn mean(&self, f: impl Fn(&RunResult) -> f64) -> f64 {
        self.runs.iter().map(f).sum::<f64>() / self.runs.len().max(1) as f64
    }

    /// Mean time to lock over the runs that locked, s, and how many did.
    pub fn lock(&self) -> (Option<f64>, usize) {
        let locked: Vec<f64> = self.runs.iter().filter_map(|r| r.lock_time).collect();
        let n = locked.len();
        ((n > 0).then(|| locked.iter().sum::<f64>() / n as f64), n)
    }
}

/// Runs one cell with one seed.
pub fn run_one(sweep: &Sweep, cell: usize, seed: u64) -> Result<RunResult, SweepError> {
    let c = sweep.cells[cell];
    let clocks = ClocksSection {
        ppm: c.ppm,
        ..ClocksSection::default()
    }
    .plan(&sweep.robot, seed)
    .map_err(|e| SweepError::Run {
        cell,
        seed,
        message: e.to_string(),
    })?;
    let config = SimConfig {
        seed,
        world: physics_server::WorldConfig {
            engine: sweep.file.engine.unwrap_or_default(),
            ..physics_server::WorldConfig::default()
        },
        links: LinkPlan::uniform(c.spec, seed),
        timing: FirmwareTiming {
            parent_state: c.policy,
            clocks,
        },
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(sweep.robot.clone(), &config)?;
    let ticks = ((sweep.file.duration / protocol::units::TICK).round() as u64).max(1);
    let mut lock = PhaseLock::new(&sweep.robot);
    let mut track = TrackRecorder::default();
    for _ in 0..ticks {
        let row = sim.step();
        lock.push(row);
        track.push(row.root.position);
    }
    let end = sim.world().root_pose().position;
    let summary = Summary::new(&sweep.robot.name, seed, ticks, track.track(end), 0.0);
    let (sent, lost) = sim
        .cpg()
        .inboxes()
        .iter()
        .filter_map(|i| i.state_counts())
        .fold((0, 0), |(s, l), c| (s + c.sent, l + c.lost));
    Ok(RunResult {
        cell,
        seed,
        phase_error: lock.error(sweep.file.window),
        worst_error: lock.worst_error(sweep.file.window),
        lock_time: lock.lock_time(sweep.file.lock_threshold),
        speed: summary.settled_forward_speed,
        state_loss: if sent > 0 {
            lost as f64 / sent as f64
        } else {
            0.0
        },
        resends: sim.broadcast().resends,
    })
}

/// The sweep's runs as an executor's [`Work`]: cell by cell, seed by seed. With an output
/// directory, each run's shard goes to its run directory
/// `runs/<variant>-latency<ms>-loss<rate>/seed-<n>/result.postcard`, written last: a directory
/// holding it is complete. Without one, the runs stay in memory (local executor only).
#[derive(Debug, Clone)]
pub struct SweepWork<'a> {
    sweep: &'a Sweep,
    out: Option<PathBuf>,
    runs: Vec<(usize, u64)>,
}

impl<'a> SweepWork<'a> {
    /// The runs of `sweep`, their shards under `out` if given.
    pub fn new(sweep: &'a Sweep, out: Option<&Path>) -> SweepWork<'a> {
        let runs = (0..sweep.cells.len())
            .flat_map(|c| sweep.file.seeds.iter().map(move |&s| (c, s)))
            .collect();
        SweepWork {
            sweep,
            out: out.map(Path::to_path_buf),
            runs,
        }
    }

    /// The run directory of cell `cell` with `seed` under `out`.
    pub fn run_dir(&self, out: &Path, cell: usize, seed: u64) -> PathBuf {
        let c = &self.sweep.cells[cell];
        out.join("runs").join(c.name()).join(format!("seed-{seed}"))
    }
}

impl Work for SweepWork<'_> {
    type Output = RunResult;

    fn name(&self) -> String {
        "link-sweep".into()
    }

    fn len(&self) -> usize {
        self.runs.len()
    }

    fn describe(&self, index: usize) -> String {
        let (cell, seed) = self.runs[index];
        let c = &self.sweep.cells[cell];
        format!("{} seed {seed}", c.name())
    }

    fn shard(&self, index: usize) -> PathBuf {
        let (cell, seed) = self.runs[index];
        let out = self.out.as_deref().unwrap_or(Path::new("."));
        self.run_dir(out, cell, seed).join("result.postcard")
    }

    fn run(&self, index: usize) -> Result<RunResult, RunFailure> {
        let (cell, seed) = self.runs[index];
        run_one(self.sweep, cell, seed).map_err(|e| RunFailure::of(&e))
    }

    fn local_shards(&self) -> bool {
        self.out.is_some()
    }

    fn task_args(&self) -> Vec<OsString> {
        let out = self.out.clone().unwrap_or_default();
        let out = std::path::absolute(&out).unwrap_or(out);
        vec!["task".into(), "link-sweep".into(), out.into_os_string()]
    }

    fn slurm_dir(&self) -> PathBuf {
        self.out.clone().unwrap_or_default().join("slurm")
    }
}

/// Runs every cell with every seed on `jobs` threads, in memory; `progress` counts the runs.
/// Results come back by cell, runs by seed, whatever order they finished in.
pub fn run_sweep(
    sweep: &Sweep,
    jobs: usize,
    progress: &ProgressBar,
) -> Result<Vec<CellResult>, SweepError> {
    run_sweep_with(sweep, None, &Executor::local(jobs), progress)
}

/// Runs every cell with every seed with `executor`, the shards under `out` (which the Slurm
/// executor needs); results by cell, runs by seed.
pub fn run_sweep_with(
    sweep: &Sweep,
    out: Option<&Path>,
    executor: &Executor,
    progress: &ProgressBar,
) -> Result<Vec<CellResult>, SweepError> {
    let work = SweepWork::new(sweep, out);
    let all = executor.run(&work, progress)?;
    progress.finish_and_clear();
    let mut cells: Vec<CellResult> = sweep
        .cells
        .iter()
        .map(|&cell| CellResult {
            cell,
            runs: Vec::new(),
        })
        .collect();
    for (result, &(cell, seed)) in all.into_iter().zip(&work.runs) {
        let run = result.map_err(|failure| SweepError::Run {
            cell,
            seed,
            message: failure.message,
        })?;
        cells[run.cell].runs.push(run);
    }
    Ok(cells)
}
