//! The online learners behind one interface (docs/learners.md): Powell's method (the paper's, the
//! default), CMA-ES, SPSA, and the master's side of the distributed learner.
//!
//! A [`Learner`] is an ask/tell state machine over the optimiser's vector that maximises a speed:
//! it asks a point ([`Learner::ask`]), is told the speed measured there ([`Learner::tell`]), and
//! keeps a noise-aware incumbent, the point it would walk now with the mean of its latest k = 4
//! evaluations as its value. It draws random numbers only from its seed, and its whole state
//! serialises: a learner restored from a checkpoint asks exactly what the uninterrupted one would.
//!
//! [`OnlineLearner`] is the learner the master runs: one of them, over a [`ParameterSpace`],
//! asking gaits ([`OnlineAsk`]).

pub mod cmaes;
pub mod coordinates;
pub mod distributed;
pub mod incumbent;
pub mod spsa;

pub use cmaes::Cmaes;
pub use coordinates::Coordinates;
pub use distributed::Distributed;
pub use incumbent::Incumbent;
pub use spsa::Spsa;

use super::online::{Candidate, OnlineAsk, OnlinePowell, OnlinePowellError, paper_config};
use super::powell::{Powell, PowellAsk, PowellError, PowellEvent, PowellTellError};
use super::space::{ParameterSpace, ToVectorError};
use protocol::scenario::{LearnerKind, LearnerSpec};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// What a learner wants next.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum LearnerAsk {
    /// Measure the speed of this vector and tell it.
    Evaluate(Vec<f64>),
    /// The learner has stopped.
    Done {
        /// The incumbent.
        point: Vec<f64>,
        /// Its speed, m/s (a mean of its latest evaluations).
        value: f64,
        /// False when it stopped at its iteration limit.
        converged: bool,
    },
}

/// What a told speed caused, for the records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum LearnerEvent {
    /// An iteration (Powell), generation (CMA-ES) or iteration (SPSA) ended.
    IterationEnd {
        /// Its number, from 1.
        iteration: usize,
        /// The incumbent's speed when it began, m/s.
        value_start: f64,
        /// The incumbent's speed when it ended, m/s.
        value_end: f64,
    },
}

/// An online learner maximising a speed. See the [module docs](self) and docs/learners.md.
pub trait Learner {
    /// The next question: a vector to measure, or the result.
    fn ask(&self) -> LearnerAsk;
    /// Tells the speed, m/s, measured for the vector [`ask`](Self::ask) asked for.
    fn tell(&mut self, speed: f64) -> Result<Vec<LearnerEvent>, PowellTellError>;
    /// The incumbent and its speed, m/s, once the start vector has been measured.
    fn best(&self) -> Option<(Vec<f64>, f64)>;
    /// The iteration under way, from 1 (0 while the start vector is measured).
    fn iteration(&self) -> usize;
    /// The line under way, for learners that search along lines.
    fn line(&self) -> Option<usize> {
        None
    }
}

impl Learner for Powell {
    fn ask(&self) -> LearnerAsk {
        match self.next() {
            PowellAsk::Evaluate(point) => LearnerAsk::Evaluate(point),
            PowellAsk::Done {
                point,
                value,
                converged,
                ..
            } => LearnerAsk::Done {
                point,
                value,
                converged,
            },
        }
    }

    fn tell(&mut self, speed: f64) -> Result<Vec<LearnerEvent>, PowellTellError> {
        let events = Powell::tell(self, speed)?;
        Ok(events
            .into_iter()
            .filter_map(|e| match e {
                PowellEvent::IterationEnd {
                    iteration,
                    value_start,
                    value_end,
                    ..
                } => Some(LearnerEvent::IterationEnd {
                    iteration,
                    value_start,
                    value_end,
                }),
                _ => None,
            })
            .collect())
    }

    fn best(&self) -> Option<(Vec<f64>, f64)> {
        Some((self.point().to_vec(), self.value()?))
    }

    fn iteration(&self) -> usize {
        Powell::iteration(self)
    }

    fn line(&self) -> Option<usize> {
        Powell::line(self)
    }
}

/// One of the learners (what a checkpoint holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum AnyLearner {
    /// Powell's method.
    Powell(Powell),
    /// CMA-ES.
    Cmaes(Cmaes),
    /// SPSA.
    Spsa(Spsa),
    /// The distributed learner's records (the learning happens in the modules).
    Distributed(Distributed),
}

impl AnyLearner {
    fn inner(&self) -> &dyn Learner {
        match self {
            AnyLearner::Powell(l) => l,
            AnyLearner::Cmaes(l) => l,
            AnyLearner::Spsa(l) => l,
            AnyLearner::Distributed(l) => l,
        }
    }

    fn inner_mut(&mut self) -> &mut dyn Learner {
        match self {
            AnyLearner::Powell(l) => l,
            AnyLearner::Cmaes(l) => l,
            AnyLearner::Spsa(l) => l,
            AnyLearner::Distributed(l) => l,
        }
    }
}

/// Why a learner could not be set up.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LearnerError {
    /// The space or the start gait does not fit.
    #[error(transparent)]
    Start(#[from] OnlinePowellError),
}

impl From<ToVectorError> for LearnerError {
    fn from(e: ToVectorError) -> LearnerError {
        LearnerError::Start(e.into())
    }
}

impl From<PowellError> for LearnerError {
    fn from(e: PowellError) -> LearnerError {
        LearnerError::Start(e.into())
    }
}

/// The learner the master runs over a parameter space, maximising the speed of gaits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OnlineLearner {
    space: ParameterSpace,
    /// The gait the learner started from: values of modules without genes come from it.
    base: Vec<(f64, f64)>,
    learner: AnyLearner,
    spec: LearnerSpec,
    seed: u64,
}

impl OnlineLearner {
    /// `spec`'s learner starting from the current gait, `(E rad^2, phi rad)` per module index,
    /// drawing its random numbers from `seed`. Powell's method runs with the paper's settings
    /// ([`paper_config`]).
    pub fn new(
        space: ParameterSpace,
        current: Vec<(f64, f64)>,
        spec: LearnerSpec,
        seed: u64,
    ) -> Result<OnlineLearner, LearnerError> {
        let powell = OnlinePowell::new(space, current, paper_config())?;
        let (space, base, powell) = powell.into_parts();
        let start = powell.point().to_vec();
        let bounds = space.bounds();
        let learner = match spec.learner {
            LearnerKind::Powell => AnyLearner::Powell(powell),
            LearnerKind::Cmaes => AnyLearner::Cmaes(Cmaes::new(
                start,
                bounds,
                &spec.cmaes.unwrap_or_default(),
                seed,
            )),
            LearnerKind::Spsa => AnyLearner::Spsa(Spsa::new(
                start,
                bounds,
                &spec.spsa.unwrap_or_default(),
                seed,
            )),
            LearnerKind::Distributed => AnyLearner::Distributed(Distributed::new(
                start,
                spec.distributed.unwrap_or_default().reevaluation,
            )),
        };
        Ok(OnlineLearner {
            space,
            base,
            learner,
            spec,
            seed,
        })
    }

    /// The same learner with the same settings, started afresh on `space` from `current` (the
    /// damaged body after a failure); `restart` counts the restarts and varies the seed.
    pub fn restarted(
        &self,
        space: ParameterSpace,
        current: Vec<(f64, f64)>,
        restart: u64,
    ) -> Result<OnlineLearner, LearnerError> {
        if let AnyLearner::Powell(powell) = &self.learner {
            let config = *powell.config();
            let (space, base, powell) = OnlinePowell::new(space, current, config)?.into_parts();
            return Ok(OnlineLearner {
                space,
                base,
                learner: AnyLearner::Powell(powell),
                spec: self.spec,
                seed: self.seed,
            });
        }
        let seed = self.seed ^ restart.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut learner = OnlineLearner::new(space, current, self.spec, seed)?;
        learner.seed = self.seed;
        Ok(learner)
    }

    /// The next question: a gait to run, or the result.
    pub fn next(&self) -> OnlineAsk {
        match self.learner.inner().ask() {
            LearnerAsk::Evaluate(vector) => OnlineAsk::Evaluate(self.candidate(vector)),
            LearnerAsk::Done {
                point,
                value,
                converged,
            } => OnlineAsk::Done {
                best: self.candidate(point),
                speed: value,
                converged,
            },
        }
    }

    /// Reports the speed, m/s, measured for the gait [`next`](Self::next) asked for.
    pub fn tell(&mut self, speed: f64) -> Result<Vec<LearnerEvent>, PowellTellError> {
        self.learner.inner_mut().tell(speed)
    }

    /// The incumbent gait and its speed, m/s, once the start gait has been measured.
    pub fn best(&self) -> Option<(Candidate, f64)> {
        let (point, speed) = self.learner.inner().best()?;
        Some((self.candidate(point), speed))
    }

    /// The iteration (Powell, SPSA) or generation (CMA-ES) under way, from 1.
    pub fn iteration(&self) -> usize {
        self.learner.inner().iteration()
    }

    /// The line under way (Powell only).
    pub fn line(&self) -> Option<usize> {
        self.learner.inner().line()
    }

    /// Which learner it is.
    pub fn kind(&self) -> LearnerKind {
        self.spec.learner
    }

    /// The learner itself.
    pub fn learner(&self) -> &AnyLearner {
        &self.learner
    }

    /// The parameter space.
    pub fn space(&self) -> &ParameterSpace {
        &self.space
    }

    fn candidate(&self, vector: Vec<f64>) -> Candidate {
        let gait = self.space.apply_checked(&vector, &self.base);
        Candidate { vector, gait }
    }
}

impl From<OnlinePowell> for OnlineLearner {
    /// Powell's method as it was set up (its settings kept); seed 0 (it draws nothing).
    fn from(powell: OnlinePowell) -> OnlineLearner {
        let (space, base, powell) = powell.into_parts();
        OnlineLearner {
            space,
            base,
            learner: AnyLearner::Powell(powell),
            spec: LearnerSpec::default(),
            seed: 0,
        }
    }
}
