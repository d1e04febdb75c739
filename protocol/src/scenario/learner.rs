//! Which online learner the master runs (`[optimizer] learner`), and the settings of each
//! (`[optimizer.cmaes]`, `[optimizer.spsa]`, `[optimizer.distributed]`); docs/learners.md describes them.
//!
//! ```toml
//! [optimizer]
//! start = "random"
//! learner = "cmaes"        # "powell" (default, the paper's), "cmaes", "spsa" or "distributed"
//! [optimizer.cmaes]        # optional: every field has a default
//! population = 8
//! sigma = 0.3
//! ```

use serde::{Deserialize, Serialize};

/// The online learner of the master.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LearnerKind {
    /// Powell's direction-set method with Brent line searches (the paper's).
    #[default]
    Powell,
    /// The covariance matrix adaptation evolution strategy.
    Cmaes,
    /// Simultaneous perturbation stochastic approximation.
    Spsa,
    /// A learner in every module on its own genes, hearing only the fitness the master
    /// broadcasts (`module_node::ModuleLearner`).
    Distributed,
}

impl LearnerKind {
    /// Every learner, in the order of docs/learners.md.
    pub const ALL: [LearnerKind; 4] = [
        LearnerKind::Powell,
        LearnerKind::Cmaes,
        LearnerKind::Spsa,
        LearnerKind::Distributed,
    ];

    /// Its name in files (`learner = "..."`).
    pub fn name(self) -> &'static str {
        match self {
            LearnerKind::Powell => "powell",
            LearnerKind::Cmaes => "cmaes",
            LearnerKind::Spsa => "spsa",
            LearnerKind::Distributed => "distributed",
        }
    }

    /// Whether it is Powell's method (the default, not written out).
    pub fn is_powell(&self) -> bool {
        *self == LearnerKind::Powell
    }
}

/// Most evaluations a re-evaluated point's value averages.
pub const MAX_REEVALUATION: usize = 20;

/// Settings of CMA-ES (`[optimizer.cmaes]`). Coordinates are measured in units of their scale:
/// the width of an energy's interval (rad^2), pi for a phase (rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmaesSettings {
    /// Candidates per generation, lambda, in [4, 200]; 0 (default): 4 + floor(3 ln n).
    #[serde(default)]
    pub population: usize,
    /// Initial step size sigma_0, in scales, in (0, 1] (default 0.3).
    #[serde(default = "default_sigma")]
    pub sigma: f64,
    /// The incumbent's value is the mean of its latest this many evaluations, in [1, 20]
    /// (default 4, the paper's k).
    #[serde(default = "default_reevaluation")]
    pub reevaluation: usize,
    /// Generations before the learner stops, in [1, 100000] (default 1000).
    #[serde(default = "default_generations")]
    pub max_generations: usize,
}

impl Default for CmaesSettings {
    fn default() -> CmaesSettings {
        CmaesSettings {
            population: 0,
            sigma: default_sigma(),
            reevaluation: default_reevaluation(),
            max_generations: default_generations(),
        }
    }
}

/// Settings of SPSA (`[optimizer.spsa]`): the gains `a_k = gain / (k + 1 + stability)^0.602`,
/// `c_k = perturbation / (k + 1)^0.101` (Spall's exponents), in scales as for CMA-ES.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpsaSettings {
    /// `a`: the step gain, scales^2 per m/s, in (0, 100] (default 2).
    #[serde(default = "default_gain")]
    pub gain: f64,
    /// `c`: the perturbation, in scales, in (0, 1] (default 0.1).
    #[serde(default = "default_perturbation")]
    pub perturbation: f64,
    /// `A`: the stability constant of the step gain, in [0, 1000] (default 5).
    #[serde(default = "default_stability")]
    pub stability: f64,
    /// Largest move of one coordinate in one iteration, in scales, in (0, 1] (default 0.2).
    #[serde(default = "default_max_step")]
    pub max_step: f64,
    /// As [`CmaesSettings::reevaluation`] (default 4).
    #[serde(default = "default_reevaluation")]
    pub reevaluation: usize,
    /// Iterations (two evaluations each, and a re-evaluation when nothing improved) before the
    /// learner stops, in [1, 100000] (default 1000).
    #[serde(default = "default_generations")]
    pub max_iterations: usize,
}

impl Default for SpsaSettings {
    fn default() -> SpsaSettings {
        SpsaSettings {
            gain: default_gain(),
            perturbation: default_perturbation(),
            stability: default_stability(),
            max_step: default_max_step(),
            reevaluation: default_reevaluation(),
            max_iterations: default_generations(),
        }
    }
}

/// Settings of the distributed learner (`[optimizer.distributed]`): every module's (1+1)
/// hill climber on its own genes. Its step in evaluation n of an optimisation is
/// `max(step * decay^n, min_step)` scales (as for CMA-ES: an energy's interval, pi for a phase),
/// the standard deviation of each gene's Gaussian perturbation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistributedSettings {
    /// The first step, in scales, in (0, 1] (default 0.1).
    #[serde(default = "default_step")]
    pub step: f64,
    /// The step's factor per evaluation, in (0, 1] (default 0.995; 1: a constant step).
    #[serde(default = "default_decay")]
    pub decay: f64,
    /// The smallest step, in scales, in (0, step] (default 0.02).
    #[serde(default = "default_min_step")]
    pub min_step: f64,
    /// As [`CmaesSettings::reevaluation`] (default 4).
    #[serde(default = "default_reevaluation")]
    pub reevaluation: usize,
}

impl Default for DistributedSettings {
    fn default() -> DistributedSettings {
        DistributedSettings {
            step: default_step(),
            decay: default_decay(),
            min_step: default_min_step(),
            reevaluation: default_reevaluation(),
        }
    }
}

impl DistributedSettings {
    /// The step of evaluation `n` of an optimisation, in scales.
    pub fn step_at(&self, n: u64) -> f64 {
        let n = i32::try_from(n).unwrap_or(i32::MAX);
        (self.step * self.decay.powi(n)).max(self.min_step)
    }
}

fn default_step() -> f64 {
    0.1
}
fn default_decay() -> f64 {
    0.995
}
fn default_min_step() -> f64 {
    0.02
}
fn default_sigma() -> f64 {
    0.3
}
fn default_reevaluation() -> usize {
    4
}
fn default_generations() -> usize {
    1000
}
fn default_gain() -> f64 {
    2.0
}
fn default_perturbation() -> f64 {
    0.1
}
fn default_stability() -> f64 {
    5.0
}
fn default_max_step() -> f64 {
    0.2
}

/// The learner part of an `[optimizer]` section: which learner, and its settings.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerSpec {
    /// The learner.
    #[serde(default)]
    pub learner: LearnerKind,
    /// CMA-ES's settings (only with `learner = "cmaes"`; absent: the defaults).
    // No `skip_serializing_if`: checkpoints hold it in postcard, which needs every field.
    #[serde(default)]
    pub cmaes: Option<CmaesSettings>,
    /// SPSA's settings (only with `learner = "spsa"`; absent: the defaults).
    #[serde(default)]
    pub spsa: Option<SpsaSettings>,
    /// The distributed learner's settings (only with `learner = "distributed"`).
    #[serde(default)]
    pub distributed: Option<DistributedSettings>,
}

/// A learner setting out of range: the field (as `optimizer.<field>`) and the problem.
pub type LearnerSettingError = (&'static str, String);

fn within<T: PartialOrd + std::fmt::Display + Copy>(
    field: &'static str,
    value: T,
    ok: bool,
    range: &str,
) -> Result<(), LearnerSettingError> {
    if ok {
        Ok(())
    } else {
        Err((field, format!("{value} is not in {range}")))
    }
}

impl LearnerSpec {
    /// Checks the learner and its settings; the error names the field.
    pub fn validate(&self) -> Result<(), LearnerSettingError> {
        if self.cmaes.is_some() && self.learner != LearnerKind::Cmaes {
            return Err((
                "optimizer.cmaes",
                format!("set, but the learner is '{}'", self.learner.name()),
            ));
        }
        if self.spsa.is_some() && self.learner != LearnerKind::Spsa {
            return Err((
                "optimizer.spsa",
                format!("set, but the learner is '{}'", self.learner.name()),
            ));
        }
        if self.distributed.is_some() && self.learner != LearnerKind::Distributed {
            return Err((
                "optimizer.distributed",
                format!("set, but the learner is '{}'", self.learner.name()),
            ));
        }
        let k = |field, k: usize| within(field, k, (1..=MAX_REEVALUATION).contains(&k), "[1, 20]");
        let count = |field, n: usize| within(field, n, (1..=100_000).contains(&n), "[1, 100000]");
        let fraction = |field, x: f64| within(field, x, x > 0.0 && x <= 1.0, "(0, 1]");
        if let Some(c) = &self.cmaes {
            let p = c.population;
            within(
                "optimizer.cmaes.population",
                p,
                p == 0 || (4..=200).contains(&p),
                "[4, 200] (or 0: the default 4 + floor(3 ln n))",
            )?;
            fraction("optimizer.cmaes.sigma", c.sigma)?;
            k("optimizer.cmaes.reevaluation", c.reevaluation)?;
            count("optimizer.cmaes.max_generations", c.max_generations)?;
        }
        if let Some(s) = &self.spsa {
            within(
                "optimizer.spsa.gain",
                s.gain,
                s.gain > 0.0 && s.gain <= 100.0,
                "(0, 100]",
            )?;
            fraction("optimizer.spsa.perturbation", s.perturbation)?;
            within(
                "optimizer.spsa.stability",
                s.stability,
                (0.0..=1000.0).contains(&s.stability),
                "[0, 1000]",
            )?;
            fraction("optimizer.spsa.max_step", s.max_step)?;
            k("optimizer.spsa.reevaluation", s.reevaluation)?;
            count("optimizer.spsa.max_iterations", s.max_iterations)?;
        }
        if let Some(d) = &self.distributed {
            fraction("optimizer.distributed.step", d.step)?;
            fraction("optimizer.distributed.decay", d.decay)?;
            within(
                "optimizer.distributed.min_step",
                d.min_step,
                d.min_step > 0.0 && d.min_step <= d.step,
                "(0, step]",
            )?;
            k("optimizer.distributed.reevaluation", d.reevaluation)?;
        }
        Ok(())
    }
}
