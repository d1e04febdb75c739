//! Settings of the genetic algorithm, and their validation.
//!
//! Every struct reads from TOML with unknown fields refused; [`EvolutionConfig::validate`] names
//! the offending field (as spelled in the file, dotted from `evolution`) in its error.

use protocol::robot::MAX_MODULES;
use serde::{Deserialize, Serialize};

/// How big an evolved robot may be.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Largest number of modules of the phenotype (mirror copies included), 1 to 128.
    pub max_modules: usize,
    /// Largest number of oscillating modules of the phenotype (mirror copies included), >= 1.
    pub max_dof: usize,
    /// Exact number of oscillating modules of the phenotype (mirror copies included), 1 to
    /// `max_dof` and at most `max_modules`; absent: any number up to `max_dof`. The paper's
    /// Fig. 2 robot has 11.
    #[serde(default)]
    pub dof: Option<usize>,
    /// Whether every robot must be symmetric about its spine: every module docked off the plane
    /// of symmetry of the spine starts a mirrored limb (the symmetric mapping throughout, as the
    /// paper's Fig. 2 robot). False: unmirrored side limbs are allowed too.
    #[serde(default)]
    pub symmetric: bool,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            max_modules: 8,
            max_dof: 6,
            dof: None,
            symmetric: false,
        }
    }
}

impl Limits {
    /// These limits without the exact number of oscillating modules (at most `dof` instead):
    /// what a genome growing towards `dof` must fit on the way.
    pub fn growing(&self) -> Limits {
        Limits {
            max_dof: self.dof.map_or(self.max_dof, |d| d.min(self.max_dof)),
            dof: None,
            ..*self
        }
    }
}

/// Mutation rates and step sizes (paper Section IV: "standard mutation").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MutationConfig {
    /// Probability, per control gene (E, phi, mirror phi), of a Gaussian perturbation.
    pub control: f64,
    /// Standard deviation of an energy perturbation, rad^2.
    pub energy_sigma: f64,
    /// Standard deviation of a phase perturbation, rad.
    pub phase_sigma: f64,
    /// Probability, per structural gene (face, rotation, angle, role, mirror), of a change.
    pub structure: f64,
    /// Standard deviation of an initial-angle perturbation, rad.
    pub angle_sigma: f64,
    /// Probability, per genome, of adding a module on a free face.
    pub add_module: f64,
    /// Probability, per genome, of removing a subtree (never the root).
    pub remove_module: f64,
}

impl Default for MutationConfig {
    fn default() -> MutationConfig {
        MutationConfig {
            control: 0.2,
            energy_sigma: 0.1,
            phase_sigma: 0.6,
            structure: 0.05,
            angle_sigma: 0.4,
            add_module: 0.2,
            remove_module: 0.1,
        }
    }
}

/// Selection and replacement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SelectionConfig {
    /// Tournament size: a parent is the fittest of this many individuals drawn at random, >= 1.
    pub tournament: usize,
    /// Elitist replacement: the fittest `elite` individuals survive unchanged (fewer than the
    /// population).
    pub elite: usize,
    /// Probability that two parents exchange subtrees (crossover) before mutation.
    pub crossover: f64,
}

impl Default for SelectionConfig {
    fn default() -> SelectionConfig {
        SelectionConfig {
            tournament: 3,
            elite: 2,
            crossover: 0.5,
        }
    }
}

/// Everything the genetic algorithm needs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvolutionConfig {
    /// Individuals per generation, >= 2.
    pub population: usize,
    /// Generations to evaluate (generation 0 is the random start), >= 1.
    pub generations: usize,
    /// Seed of every random choice: the same config gives the same evolution.
    pub seed: u64,
    /// Largest genotype of the random start, in nodes (>= 1); each random genome gets between 1
    /// and this many.
    #[serde(default = "default_initial_nodes")]
    pub initial_nodes: usize,
    /// Probability that a new limb on a mirrorable site is mirrored (symmetric mapping).
    #[serde(default = "default_symmetry")]
    pub symmetry: f64,
    /// Size limits.
    #[serde(default)]
    pub limits: Limits,
    /// Mutation.
    #[serde(default)]
    pub mutation: MutationConfig,
    /// Selection, crossover and replacement.
    #[serde(default)]
    pub selection: SelectionConfig,
}

fn default_initial_nodes() -> usize {
    4
}

fn default_symmetry() -> f64 {
    0.7
}

impl Default for EvolutionConfig {
    fn default() -> EvolutionConfig {
        EvolutionConfig {
            population: 20,
            generations: 10,
            seed: 0,
            initial_nodes: default_initial_nodes(),
            symmetry: default_symmetry(),
            limits: Limits::default(),
            mutation: MutationConfig::default(),
            selection: SelectionConfig::default(),
        }
    }
}

/// A setting is out of range: names the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("field '{field}': {problem}")]
pub struct ConfigError {
    /// The field, dotted as in the spec file (`evolution.selection.elite`).
    pub field: &'static str,
    /// What is wrong.
    pub problem: String,
}

fn bad(field: &'static str, problem: impl Into<String>) -> ConfigError {
    ConfigError {
        field,
        problem: problem.into(),
    }
}

fn probability(field: &'static str, p: f64) -> Result<(), ConfigError> {
    if p.is_finite() && (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(bad(field, format!("{p} is not a probability in [0, 1]")))
    }
}

fn sigma(field: &'static str, s: f64) -> Result<(), ConfigError> {
    if s.is_finite() && s >= 0.0 {
        Ok(())
    } else {
        Err(bad(
            field,
            format!("{s} is not a finite standard deviation >= 0"),
        ))
    }
}

impl EvolutionConfig {
    /// Checks every setting; the error names the first bad field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.population < 2 {
            return Err(bad(
                "evolution.population",
                format!("{} is fewer than 2 individuals", self.population),
            ));
        }
        if self.generations < 1 {
            return Err(bad("evolution.generations", "must be at least 1"));
        }
        if self.initial_nodes < 1 {
            return Err(bad("evolution.initial_nodes", "must be at least 1"));
        }
        probability("evolution.symmetry", self.symmetry)?;
        let l = self.limits;
        if !(1..=MAX_MODULES).contains(&l.max_modules) {
            return Err(bad(
                "evolution.limits.max_modules",
                format!("{} is outside 1 to {MAX_MODULES}", l.max_modules),
            ));
        }
        if l.max_dof < 1 {
            return Err(bad(
                "evolution.limits.max_dof",
                "must be at least 1 (the root oscillates)",
            ));
        }
        if let Some(dof) = l.dof {
            let problem = if dof < 1 {
                Some("must be at least 1 (the root oscillates)".to_string())
            } else if dof > l.max_dof {
                Some(format!(
                    "{dof} oscillating modules exceed evolution.limits.max_dof = {}",
                    l.max_dof
                ))
            } else if dof > l.max_modules {
                Some(format!(
                    "{dof} oscillating modules exceed evolution.limits.max_modules = {}",
                    l.max_modules
                ))
            } else {
                None
            };
            if let Some(problem) = problem {
                return Err(bad("evolution.limits.dof", problem));
            }
        }
        let m = self.mutation;
        probability("evolution.mutation.control", m.control)?;
        probability("evolution.mutation.structure", m.structure)?;
        probability("evolution.mutation.add_module", m.add_module)?;
        probability("evolution.mutation.remove_module", m.remove_module)?;
        sigma("evolution.mutation.energy_sigma", m.energy_sigma)?;
        sigma("evolution.mutation.phase_sigma", m.phase_sigma)?;
        sigma("evolution.mutation.angle_sigma", m.angle_sigma)?;
        let s = self.selection;
        if s.tournament < 1 {
            return Err(bad("evolution.selection.tournament", "must be at least 1"));
        }
        if s.elite >= self.population {
            return Err(bad(
                "evolution.selection.elite",
                format!(
                    "{} elites leave no room for offspring in a population of {}",
                    s.elite, self.population
                ),
            ));
        }
        probability("evolution.selection.crossover", s.crossover)?;
        Ok(())
    }
}
