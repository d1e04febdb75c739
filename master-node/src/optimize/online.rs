//! Online optimisation of a gait (paper Section V.C): Powell's method over a [`ParameterSpace`],
//! maximising the measured speed, with re-evaluation of an optimum a line did not move.
//!
//! The caller asks for the next gait ([`OnlinePowell::next`]), runs it until the
//! [`FitnessEstimator`](super::FitnessEstimator) accepts a fitness, and tells that speed
//! ([`OnlinePowell::tell`]). The whole state is serialisable: checkpoint after every `tell`, and a
//! resumed optimiser asks exactly what the uninterrupted one would have.

use super::bounds::Bound;
use super::line::LineConfig;
use super::powell::{
    Goal, Powell, PowellAsk, PowellConfig, PowellError, PowellEvent, PowellTellError, Reevaluation,
};
use super::space::{ModuleGait, ParameterSpace, ToVectorError};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The paper's settings for online optimisation.
///
/// - Line searches: tolerance 0.1 (rad for phases, rad^2 for energies; the paper's Brent
///   precision), first step 1.0, at most 20 evaluations per line (a line normally takes 5-12).
/// - Re-evaluation: mean of the latest k = 4 evaluations of an optimum a line did not move.
/// - Convergence: `ftol = 0.05`, i.e. stop when an iteration improves a speed of about 0.4 m/s
///   by less than about 0.02 m/s, the resolution of the fitness estimate; at most 20 iterations.
/// - Maximising.
pub fn paper_config() -> PowellConfig {
    PowellConfig {
        line: LineConfig {
            initial_step: 1.0,
            tolerance: 0.1,
            max_evaluations: 20,
        },
        ftol: 0.05,
        ftol_abs: 1e-25,
        max_iterations: 20,
        reevaluation: Reevaluation::Mean { window: 4 },
        goal: Goal::Maximise,
    }
}

/// A gait to run: the optimiser's vector and what it means for every module.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// The optimiser's vector (one value per gene).
    pub vector: Vec<f64>,
    /// E and phi of every module, in index order.
    pub gait: Vec<ModuleGait>,
}

/// What the online optimiser wants next.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum OnlineAsk {
    /// Run this gait and tell its speed.
    Evaluate(Candidate),
    /// Powell's method has stopped.
    Done {
        /// The best gait.
        best: Candidate,
        /// Its speed, m/s (a mean of its latest evaluations).
        speed: f64,
        /// False when it stopped at the iteration limit.
        converged: bool,
    },
}

/// Why an online optimiser could not be set up.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OnlinePowellError {
    /// The space has no free parameter.
    #[error("the parameter space has no genes")]
    NoGenes,
    /// The current gait does not fit the space.
    #[error("the current gait does not fit the parameter space: {0}")]
    Gait(#[from] ToVectorError),
    /// The current gait has fewer modules than the space uses.
    #[error("the current gait has {len} modules, the parameter space uses {needed}")]
    GaitLength {
        /// Modules in the gait.
        len: usize,
        /// Modules the space needs.
        needed: usize,
    },
    /// Powell's method rejected the settings.
    #[error(transparent)]
    Powell(#[from] PowellError),
}

/// Powell's method maximising the speed of gaits over a parameter space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OnlinePowell {
    space: ParameterSpace,
    /// The gait optimisation started from: values of modules without genes come from it.
    base: Vec<(f64, f64)>,
    powell: Powell,
}

impl OnlinePowell {
    /// Starts from the current gait, `(E rad^2, phi rad)` per module index. The first question is
    /// the current gait itself (its speed is measured first). `config.goal` is forced to
    /// [`Goal::Maximise`].
    pub fn new(
        space: ParameterSpace,
        current: Vec<(f64, f64)>,
        mut config: PowellConfig,
    ) -> Result<OnlinePowell, OnlinePowellError> {
        if space.is_empty() {
            return Err(OnlinePowellError::NoGenes);
        }
        if current.len() < space.modules_needed() {
            return Err(OnlinePowellError::GaitLength {
                len: current.len(),
                needed: space.modules_needed(),
            });
        }
        let start = space.to_vector(&current)?;
        config.goal = Goal::Maximise;
        let powell = Powell::bounded(start, space.bounds(), config)?;
        Ok(OnlinePowell {
            space,
            base: current,
            powell,
        })
    }

    /// The next question: a gait to run, or the result.
    pub fn next(&self) -> OnlineAsk {
        match self.powell.next() {
            PowellAsk::Evaluate(vector) => OnlineAsk::Evaluate(self.candidate(vector)),
            PowellAsk::Done {
                point,
                value,
                converged,
                ..
            } => OnlineAsk::Done {
                best: self.candidate(point),
                speed: value,
                converged,
            },
        }
    }

    /// Reports the speed, m/s, measured for the gait [`next`](Self::next) asked for.
    pub fn tell(&mut self, speed: f64) -> Result<Vec<PowellEvent>, PowellTellError> {
        self.powell.tell(speed)
    }

    /// The best gait so far and its speed, m/s, once the start gait has been measured.
    pub fn best(&self) -> Option<(Candidate, f64)> {
        let speed = self.powell.value()?;
        Some((self.candidate(self.powell.point().to_vec()), speed))
    }

    /// The underlying Powell state (iteration, line, directions).
    pub fn powell(&self) -> &Powell {
        &self.powell
    }

    /// The parameter space.
    pub fn space(&self) -> &ParameterSpace {
        &self.space
    }

    /// The line-search bounds of the coordinates.
    pub fn bounds(&self) -> &[Bound] {
        self.powell.bounds()
    }

    /// The space, the start gait and Powell's state ([`super::OnlineLearner`] runs them).
    pub fn into_parts(self) -> (ParameterSpace, Vec<(f64, f64)>, Powell) {
        (self.space, self.base, self.powell)
    }

    fn candidate(&self, vector: Vec<f64>) -> Candidate {
        let gait = self.space.apply_checked(&vector, &self.base);
        Candidate { vector, gait }
    }
}
