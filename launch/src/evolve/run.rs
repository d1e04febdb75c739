//! `yamor evolve`: the genetic algorithm with in-process evaluations, checkpoints and records.
//!
//! ```text
//! DIR/spec.toml               the spec as run (generations as extended by a resume)
//! DIR/checkpoint.postcard     the whole GA state after the last finished generation
//! DIR/generations.csv         best, mean and worst fitness of every generation
//! DIR/fitness.png, .svg       those over the generations
//! DIR/best.toml               the best robot so far (genotype, mirror sections kept)
//! DIR/best/generation-NNN.toml  the best robot of each generation
//! DIR/optimize-best.toml      a scenario: yamor optimize of best.toml from its evolved gait
//! DIR/slurm/generation-NNN/   with the Slurm executor: the generation's batch, shards and logs
//! ```
//!
//! Every file is rewritten from the GA state after each generation, so a run resumed from its
//! checkpoint leaves exactly the files an uninterrupted run leaves.

use super::evaluate::can_assemble;
use super::generation::evaluate_generation;
use super::spec::EvolveSpec;
use crate::executor::{Executor, ExecutorError};
use crate::plot::{Plot, PlotError, Series};
use coevolution::{Evolution, EvolutionAsk, EvolutionTellError, GenerationStats, Genome};
use indicatif::ProgressBar;
use protocol::Robot;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The checkpoint file's name.
pub const CHECKPOINT: &str = "checkpoint.postcard";

/// What a checkpoint holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The spec the run uses.
    pub spec: EvolveSpec,
    /// The GA state after the last finished generation.
    pub evolution: Evolution,
}

/// `yamor evolve` failed.
#[derive(Debug, thiserror::Error)]
pub enum EvolveError {
    #[error(
        "{0} already holds an evolution ({CHECKPOINT}); resume it with --resume or choose another --out"
    )]
    AlreadyUsed(PathBuf),
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    #[error("{path}: not a checkpoint of this version of yamor: {message}")]
    Checkpoint { path: PathBuf, message: String },
    #[error(
        "{spec} differs from the spec the run in {dir} started with (only evolution.generations and threads may change on resume)"
    )]
    SpecChanged { spec: PathBuf, dir: PathBuf },
    #[error("{0}")]
    Config(#[from] coevolution::ConfigError),
    #[error(transparent)]
    Tell(#[from] EvolutionTellError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Executor(#[from] ExecutorError),
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> EvolveError + '_ {
    move |e| EvolveError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// How an evolution ended.
#[derive(Debug, Clone, PartialEq)]
pub struct EvolveOutcome {
    /// Statistics of every generation.
    pub history: Vec<GenerationStats>,
    /// Best fitness so far, m/s.
    pub best: f64,
    /// Whether every generation has been evaluated (false after `stop_after`).
    pub finished: bool,
    /// Evaluations made by this call.
    pub evaluations: usize,
    /// Wall time of this call, s.
    pub wall_seconds: f64,
}

/// Options of one `yamor evolve` call.
#[derive(Debug, Clone, Default)]
pub struct EvolveOptions {
    /// Continue the run in the output directory from its checkpoint.
    pub resume: bool,
    /// Stop after this many generations of this call (tests, and interrupting on purpose).
    pub stop_after: Option<usize>,
    /// Where the genomes are evaluated; default the spec's threads on this machine.
    pub executor: Option<Executor>,
}

/// Runs (or resumes) the evolution of `spec` in `dir`.
pub fn run_evolution(
    spec: &EvolveSpec,
    spec_file: &Path,
    dir: &Path,
    options: &EvolveOptions,
    progress: &ProgressBar,
) -> Result<EvolveOutcome, EvolveError> {
    let world = spec.world_config();
    let assembly = move |r: &Robot| can_assemble(r, &world);
    let checkpoint_path = dir.join(CHECKPOINT);
    let mut evolution = if options.resume {
        let bytes = std::fs::read(&checkpoint_path).map_err(io(&checkpoint_path))?;
        let checkpoint: Checkpoint =
            postcard::from_bytes(&bytes).map_err(|e| EvolveError::Checkpoint {
                path: checkpoint_path.clone(),
                message: e.to_string(),
            })?;
        if checkpoint.spec.fixed_part() != spec.fixed_part() {
            return Err(EvolveError::SpecChanged {
                spec: spec_file.to_path_buf(),
                dir: dir.to_path_buf(),
            });
        }
        let mut evolution = checkpoint.evolution;
        evolution.extend(spec.evolution.generations, &assembly);
        tracing::info!(
            generation = evolution.history().len(),
            dir = %dir.display(),
            "resuming"
        );
        evolution
    } else {
        if checkpoint_path.exists() {
            return Err(EvolveError::AlreadyUsed(dir.to_path_buf()));
        }
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        Evolution::new(spec.evolution, &assembly)?
    };
    write_spec(spec, dir)?;
    let started = Instant::now();
    let executor = options
        .executor
        .clone()
        .unwrap_or_else(|| Executor::local(spec.thread_count()));
    let mut evaluations = 0;
    let mut generations_run = 0;
    while let EvolutionAsk::Evaluate {
        generation,
        genomes,
    } = evolution.next()
    {
        if options.stop_after.is_some_and(|n| generations_run >= n) {
            break;
        }
        progress.reset();
        progress.set_length(genomes.len() as u64);
        progress.set_message(format!(
            "generation {}/{}",
            generation + 1,
            evolution.config().generations
        ));
        let count = genomes.len();
        let fitness = evaluate_generation(&executor, spec, dir, generation, genomes, progress)?;
        evaluations += count;
        let stats = evolution.tell(&fitness, &assembly)?;
        tracing::info!(
            generation,
            best = stats.best,
            mean = stats.mean,
            worst = stats.worst,
            modules = stats.best_modules,
            dof = stats.best_dof,
            "generation evaluated"
        );
        write_records(&evolution, spec, dir)?;
        generations_run += 1;
    }
    progress.finish_and_clear();
    Ok(EvolveOutcome {
        history: evolution.history().to_vec(),
        best: evolution.best().map_or(f64::NAN, |(_, f)| f),
        finished: evolution.is_finished(),
        evaluations,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}

fn write_text(path: &Path, text: &str) -> Result<(), EvolveError> {
    // Write beside and rename, so a killed run never leaves half a file.
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

fn toml_text<T: Serialize>(value: &T, path: &Path) -> Result<String, EvolveError> {
    toml::to_string_pretty(value).map_err(|e| EvolveError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn write_spec(spec: &EvolveSpec, dir: &Path) -> Result<(), EvolveError> {
    let path = dir.join("spec.toml");
    write_text(&path, &toml_text(&spec.as_run(), &path)?)
}

/// The robot file of a genome, as text.
pub fn robot_text(genome: &Genome, name: &str, path: &Path) -> Result<String, EvolveError> {
    toml_text(&genome.to_robot_file(name), path)
}

fn write_records(evolution: &Evolution, spec: &EvolveSpec, dir: &Path) -> Result<(), EvolveError> {
    let history = evolution.history();
    let best_dir = dir.join("best");
    std::fs::create_dir_all(&best_dir).map_err(io(&best_dir))?;
    for s in history {
        let path = best_dir.join(format!("generation-{:03}.toml", s.generation));
        let name = format!("evolved-generation-{}", s.generation);
        write_text(&path, &robot_text(&s.best_genome, &name, &path)?)?;
    }
    if let Some((genome, fitness)) = evolution.best() {
        let path = dir.join("best.toml");
        let text = format!(
            "# The fittest robot of `yamor evolve` so far: {fitness:.4} m/s forward over the second \
             half of {} s.\n{}",
            spec.evaluation.time,
            robot_text(genome, "evolved", &path)?
        );
        write_text(&path, &text)?;
        let scenario = format!(
            "# Online optimisation of the evolved robot, from its evolved gait (yamor optimize).\n\
             robot = \"best.toml\"\nduration = 600.0\nseed = {}\n\n[optimizer]\nstart = \
             \"robot\"\nsymmetric = true\n",
            spec.evaluation_seed()
        );
        write_text(&dir.join("optimize-best.toml"), &scenario)?;
    }
    let mut csv = String::from("generation,best,mean,worst,evaluations,best_modules,best_dof\n");
    for s in history {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{}",
            s.generation, s.best, s.mean, s.worst, s.evaluations, s.best_modules, s.best_dof
        );
    }
    write_text(&dir.join("generations.csv"), &csv)?;
    fitness_plot(history).write(dir, "fitness")?;
    let checkpoint = Checkpoint {
        spec: spec.as_run(),
        evolution: evolution.clone(),
    };
    let path = dir.join(CHECKPOINT);
    let bytes = postcard::to_allocvec(&checkpoint).map_err(|e| EvolveError::Io {
        path: path.clone(),
        message: e.to_string(),
    })?;
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(io(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(io(&path))
}

/// Best (blue), mean (green) and worst (red) fitness over the generations.
pub fn fitness_plot(history: &[GenerationStats]) -> Plot {
    let line = |name: &str, color, width, f: fn(&GenerationStats) -> f64| Series {
        name: name.to_string(),
        color,
        width,
        points: history
            .iter()
            .map(|s| (s.generation as f64, f(s)))
            .collect(),
    };
    Plot {
        title: "yamor evolve: fitness over generations".into(),
        x: "generation".into(),
        y: "forward speed (m/s)".into(),
        series: vec![
            line("best", (31, 90, 200), 3, |s| s.best),
            line("mean", (40, 150, 60), 2, |s| s.mean),
            line("worst", (200, 50, 40), 1, |s| s.worst),
        ],
        references: vec![(0.0, (150, 150, 150))],
    }
}
