//! The spec file of `yamor evolve` (TOML).
//!
//! ```toml
//! [evolution]            # coevolution::EvolutionConfig
//! population = 12
//! generations = 8
//! seed = 1
//! [evolution.limits]
//! max_modules = 8
//! max_dof = 6
//! [evolution.mutation]   # optional, every rate has a default
//! control = 0.2
//! [evolution.selection]  # optional
//! tournament = 3
//! elite = 2
//! crossover = 0.5
//! [evaluation]
//! time = 8.0             # simulated seconds per genome
//! physics = "paper"      # or "fast" (fewer solver iterations: smoke tests only)
//! executor = "local"     # top level, before the tables: or "slurm" (docs/cluster.md)
//! [slurm]                # optional: partition, account, genomes_per_task, ...
//! genomes_per_task = 4
//! ```

use crate::executor::{ExecutorError, ExecutorKind, SlurmOptions};
use coevolution::{ConfigError, EvolutionConfig};
use physics_server::WorldConfig;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Longest evaluation, s.
pub const MAX_EVALUATION_TIME: f64 = 600.0;

/// Which physics the genomes are evaluated with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Physics {
    /// The world every other command uses ([`WorldConfig::default`]).
    #[default]
    Paper,
    /// 2 solver substeps of 2 Gauss-Seidel sweeps instead of 5 of 6: about 3x faster and less
    /// accurate (a snake's crawl differs by a few percent). For tests and smoke runs.
    Fast,
}

impl Physics {
    /// The world configuration.
    pub fn world(self) -> WorldConfig {
        match self {
            Physics::Paper => WorldConfig::default(),
            Physics::Fast => WorldConfig {
                substeps: 2,
                solver_sweeps: 2,
                ..WorldConfig::default()
            },
        }
    }
}

/// How a genome's fitness is measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationSpec {
    /// Simulated time per genome, s, in (0.2, 600]. The fitness is the root's displacement along
    /// the world `x` axis (its initial heading) over the second half, divided by that half's
    /// duration, m/s: the first half lets the CPG lock and the gait settle.
    pub time: f64,
    /// Seed of the oscillators' random initial states; default the evolution's seed. Every
    /// genome is evaluated with the same seed, so a genome's fitness is a pure function of it.
    #[serde(default)]
    pub seed: Option<u64>,
    /// The physics.
    #[serde(default)]
    pub physics: Physics,
}

/// A `yamor evolve` spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvolveSpec {
    /// The genetic algorithm.
    pub evolution: EvolutionConfig,
    /// The fitness evaluation.
    pub evaluation: EvaluationSpec,
    /// Evaluation threads; default (or 0) all cores. Does not change any result.
    #[serde(default)]
    pub threads: Option<usize>,
    /// Where the genomes are evaluated (`--executor` overrides it); changes no result. (Not
    /// skipped when `None`: the checkpoint is postcard, which is not self-describing.)
    #[serde(default)]
    pub executor: Option<ExecutorKind>,
    /// The Slurm executor's options (docs/cluster.md).
    #[serde(default)]
    pub slurm: Option<SlurmOptions>,
    /// The physical world every genome is evaluated in, as a scenario's `[world]` section
    /// (absent: the defaults); `evaluation.physics = "fast"` still sets the solver. No changes
    /// during an evaluation.
    #[serde(default)]
    pub world: Option<protocol::scenario::WorldSection>,
}

/// A spec could not be loaded: names the file and the field.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("{file}: cannot read: {message}")]
    Read { file: PathBuf, message: String },
    #[error("{file}: not a valid evolve spec: {message}")]
    Syntax { file: PathBuf, message: String },
    #[error("{file}: {source}")]
    Field { file: PathBuf, source: ConfigError },
}

impl EvolveSpec {
    /// Parses and validates a spec's text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &Path) -> Result<EvolveSpec, SpecError> {
        let spec: EvolveSpec = toml::from_str(text).map_err(|e| SpecError::Syntax {
            file: file.to_path_buf(),
            message: protocol::quote::toml_error(&e, text),
        })?;
        spec.validate().map_err(|source| SpecError::Field {
            file: file.to_path_buf(),
            source,
        })?;
        Ok(spec)
    }

    /// Reads, parses and validates a spec file.
    pub fn load(path: &Path) -> Result<EvolveSpec, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|e| SpecError::Read {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        EvolveSpec::from_toml(&text, path)
    }

    /// Checks every setting; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.evolution.validate()?;
        if let Some(slurm) = &self.slurm {
            slurm.validate().map_err(|e| match e {
                ExecutorError::Option { field, problem } => ConfigError { field, problem },
                other => ConfigError {
                    field: "slurm",
                    problem: other.to_string(),
                },
            })?;
        }
        if let Some(world) = &self.world {
            if !world.changes.is_empty() {
                return Err(ConfigError {
                    field: "world.change",
                    problem: "a genome is evaluated in a fixed world: no changes during it".into(),
                });
            }
            world.validate(f64::INFINITY).map_err(|e| ConfigError {
                field: "world",
                problem: format!("{}: {}", e.field, e.problem),
            })?;
        }
        let t = self.evaluation.time;
        if !(t.is_finite() && t > 0.2 && t <= MAX_EVALUATION_TIME) {
            return Err(ConfigError {
                field: "evaluation.time",
                problem: format!("{t} s is outside (0.2, {MAX_EVALUATION_TIME}]"),
            });
        }
        Ok(())
    }

    /// The world the genomes are evaluated in: the `[world]` section, with the solver of
    /// `evaluation.physics`.
    pub fn world_config(&self) -> WorldConfig {
        let solver = self.evaluation.physics.world();
        WorldConfig {
            substeps: solver.substeps,
            solver_sweeps: solver.solver_sweeps,
            ..WorldConfig::from_section(&self.world.clone().unwrap_or_default())
        }
    }

    /// The seed of the oscillators' initial states.
    pub fn evaluation_seed(&self) -> u64 {
        self.evaluation.seed.unwrap_or(self.evolution.seed)
    }

    /// Evaluation threads: the spec's, or every core.
    pub fn thread_count(&self) -> usize {
        match self.threads {
            Some(n) if n > 0 => n,
            _ => std::thread::available_parallelism().map_or(1, usize::from),
        }
    }

    /// The spec as run: without where it ran (its executor), which changes no result.
    pub fn as_run(&self) -> EvolveSpec {
        EvolveSpec {
            executor: None,
            slurm: None,
            ..self.clone()
        }
    }

    /// The spec with everything a resumed run may change set aside (generations, threads,
    /// the executor).
    pub(crate) fn fixed_part(&self) -> EvolveSpec {
        let mut s = self.as_run();
        s.evolution.generations = 0;
        s.threads = None;
        s
    }
}
