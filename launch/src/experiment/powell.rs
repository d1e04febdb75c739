//! The link sweep's optimisation metric: Powell's method run online under a link, from the robot
//! file's gait and from a random start, for a few simulated minutes. It reports the speed before
//! and after and the phases phi chosen, against the run with no latency, so that one sees whether
//! Powell compensates the latency's lag by shifting phi (docs/links.md).
//!
//! ```toml
//! [powell]
//! minutes = 10.0                  # simulated minutes per optimisation
//! latency = [0.0, 150.0]          # ms on every link (0: the reference)
//! starts = ["robot", "random"]    # where Powell starts
//! seeds = [1]                     # random initial states, random starts and link streams
//! loss = 0.0                      # independent loss on every link
//! ```
//!
//! Every run has each of the sweep's `policies` and its first `clock_ppm`.

pub use super::powell_spec::PowellSpec;
use super::sweep::{Sweep, SweepError};
use crate::executor::{Executor, RunFailure, Work};
use in_process::{SimConfig, Simulation};
use indicatif::ProgressBar;
use master_node::optimize::GeneKind;
use master_node::setup::{OptimizationSummary, master_for};
use protocol::clock::ParentState;
use protocol::scenario::{
    ClockMode, ClocksSection, FirmwareSection, LinkSection, OptimizerSpec, OptimizerStart,
    Scenario, ScenarioFile,
};
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// One optimisation run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PowellRun {
    /// Parent-state policy.
    pub policy: ParentState,
    /// Index into the spec's latencies.
    pub latency: usize,
    /// Where Powell starts.
    pub start: OptimizerStart,
    /// Seed.
    pub seed: u64,
}

/// What one optimisation run measured (its shard).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PowellResult {
    /// Policy.
    pub policy: ParentState,
    /// Latency, ms.
    pub latency: f64,
    /// Start, "robot" or "random".
    pub start: String,
    /// Seed.
    pub seed: u64,
    /// Speed of the start gait, m/s.
    pub initial_speed: f64,
    /// Speed of the best gait at the end, m/s.
    pub speed_after: f64,
    /// The best gait's phi of every phase gene, rad, in gene order.
    pub phases: Vec<f64>,
    /// Fitness evaluations that ended within the run.
    pub evaluations: usize,
    /// Powell iterations completed within the run (each searches every direction once).
    pub iterations: usize,
}

/// The runs of a sweep's `[powell]` section: policy by policy, latency by latency, start by
/// start, seed by seed.
pub fn runs(sweep: &Sweep) -> Vec<PowellRun> {
    let Some(spec) = &sweep.file.powell else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for &policy in &sweep.file.policies {
        for latency in 0..spec.latency.len() {
            for &start in &spec.starts {
                for &seed in &spec.seeds {
                    out.push(PowellRun {
                        policy,
                        latency,
                        start,
                        seed,
                    });
                }
            }
        }
    }
    out
}

pub(super) fn start_name(start: OptimizerStart) -> &'static str {
    match start {
        OptimizerStart::Robot => "robot",
        OptimizerStart::Random => "random",
    }
}

/// The phase genes of the robot's symmetric parameter vector, by the first module each drives.
pub fn phase_genes(sweep: &Sweep) -> Vec<String> {
    master_node::optimize::genes_from_robot(&sweep.robot, true)
        .iter()
        .filter(|g| g.kind == GeneKind::Phase)
        .map(|g| {
            g.modules
                .first()
                .and_then(|&i| sweep.robot.modules.get(i))
                .map_or("?".to_string(), |m| m.id.clone())
        })
        .collect()
}

/// The scenario of one optimisation run.
fn scenario(sweep: &Sweep, spec: &PowellSpec, run: &PowellRun) -> Result<Scenario, PowellRunError> {
    let file = ScenarioFile {
        robot: PathBuf::from("robot.toml"),
        duration: spec.minutes * 60.0,
        seed: run.seed,
        clock: ClockMode::Lockstep,
        deadline: 2.0,
        pose_rate: 25.0,
        changes: Vec::new(),
        optimizer: Some(OptimizerSpec {
            start: run.start,
            symmetric: true,
            stop_when_converged: false,
            ..OptimizerSpec::default()
        }),
        faults: None,
        link: Some(LinkSection {
            latency: spec.latency[run.latency],
            jitter: sweep.file.jitter,
            loss: spec.loss,
            ..LinkSection::default()
        }),
        world: sweep
            .file
            .engine
            .map(|engine| protocol::scenario::WorldSection {
                engine: Some(engine),
                ..Default::default()
            }),
        firmware: Some(FirmwareSection {
            parent_state: run.policy,
        }),
        clocks: Some(ClocksSection {
            ppm: sweep.file.clock_ppm[0],
            ..ClocksSection::default()
        }),
    };
    Scenario::new(
        file,
        PathBuf::from("robot.toml"),
        sweep.robot.clone(),
        Path::new("powell"),
    )
    .map_err(PowellRunError::Scenario)
}

/// One optimisation run of the sweep could not run.
#[derive(Debug, thiserror::Error)]
pub enum PowellRunError {
    /// The sweep file has no `[powell]` section.
    #[error("the sweep has no [powell]")]
    NoPowell,
    /// The run's scenario is not valid.
    #[error("the optimisation run's scenario: {0}")]
    Scenario(#[source] protocol::scenario::ScenarioError),
    /// The optimising master could not be set up.
    #[error(transparent)]
    Master(#[from] master_node::setup::OptimizerSetupError),
    /// The robot's world could not be built.
    #[error("cannot build the robot's world: {0}")]
    Build(#[from] physics_server::BuildError),
    /// The master did not optimise, or no evaluation ended within the run.
    #[error("{0}")]
    NoResult(&'static str),
}

/// Runs one optimisation in memory.
pub fn run_one(sweep: &Sweep, run: &PowellRun) -> Result<PowellResult, PowellRunError> {
    let spec = sweep.file.powell.as_ref().ok_or(PowellRunError::NoPowell)?;
    let scenario = scenario(sweep, spec, run)?;
    let master = master_for(&scenario)?;
    let config = SimConfig::from_scenario(&scenario);
    let mut sim = Simulation::with_master(scenario.robot.clone(), &config, master)?;
    for _ in 0..scenario.ticks() {
        sim.step();
    }
    let optimizer = sim
        .master()
        .optimizer()
        .ok_or(PowellRunError::NoResult("the master did not optimise"))?;
    let summary = OptimizationSummary::of(optimizer).ok_or(PowellRunError::NoResult(
        "no fitness evaluation ended within the run",
    ))?;
    let online = optimizer.optimizer();
    let phases = match online.best() {
        Some((best, _)) => online
            .space()
            .genes()
            .iter()
            .filter(|g| g.kind == GeneKind::Phase)
            .filter_map(|g| {
                let &m = g.modules.first()?;
                best.gait.iter().find(|mg| mg.module == m)
            })
            .map(|g| g.phase)
            .collect(),
        None => Vec::new(),
    };
    Ok(PowellResult {
        policy: run.policy,
        latency: spec.latency[run.latency],
        start: start_name(run.start).into(),
        seed: run.seed,
        initial_speed: summary.initial_speed,
        speed_after: summary.speed_after_powell,
        phases,
        evaluations: summary.fitness_evaluations,
        iterations: summary.powell_iterations,
    })
}

/// The optimisation runs as an executor's work; each shard in
/// `<out>/powell/<policy>-latency<ms>ms-<start>/seed-<n>/result.postcard`.
#[derive(Debug, Clone)]
pub struct PowellWork<'a> {
    sweep: &'a Sweep,
    out: PathBuf,
    runs: Vec<PowellRun>,
}

impl<'a> PowellWork<'a> {
    /// The `[powell]` runs of `sweep`, their shards under `out`.
    pub fn new(sweep: &'a Sweep, out: &Path) -> PowellWork<'a> {
        PowellWork {
            sweep,
            out: out.to_path_buf(),
            runs: runs(sweep),
        }
    }

    fn latency(&self, run: &PowellRun) -> f64 {
        self.sweep
            .file
            .powell
            .as_ref()
            .map_or(0.0, |s| s.latency[run.latency])
    }
}

impl Work for PowellWork<'_> {
    type Output = PowellResult;

    fn name(&self) -> String {
        "link-sweep powell".into()
    }

    fn len(&self) -> usize {
        self.runs.len()
    }

    fn describe(&self, index: usize) -> String {
        let r = &self.runs[index];
        format!(
            "powell {} latency {} ms from {} seed {}",
            r.policy,
            self.latency(r),
            start_name(r.start),
            r.seed
        )
    }

    fn shard(&self, index: usize) -> PathBuf {
        let r = &self.runs[index];
        self.out
            .join("powell")
            .join(format!(
                "{}-latency{}ms-{}",
                r.policy,
                self.latency(r),
                start_name(r.start)
            ))
            .join(format!("seed-{}", r.seed))
            .join("result.postcard")
    }

    fn run(&self, index: usize) -> Result<PowellResult, RunFailure> {
        run_one(self.sweep, &self.runs[index]).map_err(|e| RunFailure::of(&e))
    }

    fn task_args(&self) -> Vec<OsString> {
        let out = std::path::absolute(&self.out).unwrap_or(self.out.clone());
        vec![
            "task".into(),
            "link-sweep-powell".into(),
            out.into_os_string(),
        ]
    }

    fn slurm_dir(&self) -> PathBuf {
        self.out.join("slurm-powell")
    }
}

/// Runs the `[powell]` runs with `executor`, the shards under `out`; results in run order.
pub fn run_powell(
    sweep: &Sweep,
    out: &Path,
    executor: &Executor,
    progress: &ProgressBar,
) -> Result<Vec<PowellResult>, SweepError> {
    let work = PowellWork::new(sweep, out);
    if work.is_empty() {
        return Ok(Vec::new());
    }
    progress.reset();
    let all = executor.run(&work, progress)?;
    progress.finish_and_clear();
    all.into_iter()
        .zip(&work.runs)
        .map(|(result, run)| {
            result.map_err(|failure| SweepError::Run {
                cell: run.latency,
                seed: run.seed,
                message: failure.message,
            })
        })
        .collect()
}

/// Writes `powell.csv` (one row per run, a column per phase gene) into `dir`.
pub fn write_csv(sweep: &Sweep, results: &[PowellResult], dir: &Path) -> Result<(), SweepError> {
    let path = dir.join("powell.csv");
    let error = |e: csv::Error| SweepError::Write {
        path: path.clone(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_path(&path).map_err(error)?;
    let mut header: Vec<String> = [
        "policy",
        "latency_ms",
        "start",
        "seed",
        "initial_speed_m_s",
        "speed_after_m_s",
        "evaluations",
        "iterations",
    ]
    .map(String::from)
    .to_vec();
    header.extend(phase_genes(sweep).iter().map(|g| format!("phi_{g}_rad")));
    w.write_record(&header).map_err(error)?;
    for r in results {
        let mut row = vec![
            r.policy.to_string(),
            r.latency.to_string(),
            r.start.clone(),
            r.seed.to_string(),
            r.initial_speed.to_string(),
            r.speed_after.to_string(),
            r.evaluations.to_string(),
            r.iterations.to_string(),
        ];
        row.extend(r.phases.iter().map(f64::to_string));
        w.write_record(&row).map_err(error)?;
    }
    w.flush().map_err(|e| SweepError::Write {
        path: path.clone(),
        message: e.to_string(),
    })
}
