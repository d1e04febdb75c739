//! The master's side of the distributed learner (`learner = "distributed"`, docs/learners.md):
//! the learning happens in the modules (`module_node::ModuleLearner`), which hear the fitness
//! the master broadcasts. The master only times the evaluations, measures the fitness and keeps
//! the records: it follows the incumbent's value with the same [`SharedReward`] rule the modules
//! apply, which needs the fitnesses only. It never learns the modules' genes, so the point it
//! asks and reports is the start gait's vector throughout.

use super::{Learner, LearnerAsk, LearnerEvent};
use crate::optimize::powell::PowellTellError;
use module_node::SharedReward;
use serde::{Deserialize, Serialize};

/// What the master knows of the modules' learners: the fitnesses, judged as they judge them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Distributed {
    /// The start gait's vector (the only gait the master sets).
    start: Vec<f64>,
    reward: SharedReward,
    /// Evaluations told after the start's.
    rounds: usize,
}

impl Distributed {
    /// From the start gait's vector `start`; the incumbent's value averages at most
    /// `reevaluation` evaluations (k).
    pub fn new(start: Vec<f64>, reevaluation: usize) -> Distributed {
        Distributed {
            start,
            reward: SharedReward::new(reevaluation),
            rounds: 0,
        }
    }
}

impl Learner for Distributed {
    fn ask(&self) -> LearnerAsk {
        LearnerAsk::Evaluate(self.start.clone())
    }

    /// Every evaluation after the start's is one iteration (one round of every module's learner).
    fn tell(&mut self, speed: f64) -> Result<Vec<LearnerEvent>, PowellTellError> {
        let before = self.reward.value();
        self.reward.tell(speed);
        let Some(value_start) = before else {
            return Ok(Vec::new());
        };
        self.rounds += 1;
        Ok(vec![LearnerEvent::IterationEnd {
            iteration: self.rounds,
            value_start,
            value_end: self.reward.value().unwrap_or(speed),
        }])
    }

    fn best(&self) -> Option<(Vec<f64>, f64)> {
        Some((self.start.clone(), self.reward.value()?))
    }

    fn iteration(&self) -> usize {
        if self.reward.value().is_some() {
            self.rounds + 1
        } else {
            0
        }
    }
}
