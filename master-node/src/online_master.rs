//! The master running the online optimisation (paper Section V.C): it sets a gait, measures the
//! root's speed over whole CPG periods until the estimate settles, tells Powell, and sets the next
//! gait, without ever resetting the robot.
//!
//! It sees what the physics server publishes each tick (the root's position in the ground plane)
//! and answers with the parameter messages it sends, like the scripted [`crate::Master`].

use crate::optimize::{
    Candidate, Estimate, FitnessConfig, FitnessConfigError, FitnessEstimator, Gene, LearnerError,
    LearnerEvent, OnlineAsk, OnlineLearner, ParameterSpace, PowellTellError, PushError, SpaceError,
    without_modules,
};
use protocol::fault::FailedSet;
use protocol::message::{FitnessMessage, ParameterMessage, Tick};
use protocol::scenario::LearnerKind;
use serde::{Deserialize, Serialize};

/// One fitness evaluation, as the records keep it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaluationRecord {
    /// Evaluation number, from 0.
    pub index: usize,
    /// Tick at which its gait was sent.
    pub started: Tick,
    /// Tick at which its fitness was accepted.
    pub ended: Tick,
    /// Powell iteration it belongs to (0: the start gait's measurement).
    pub iteration: usize,
    /// Line of that iteration (`None` for the start gait and the extrapolated point).
    pub line: Option<usize>,
    /// The optimiser's vector.
    pub vector: Vec<f64>,
    /// Speed estimate of each period, m/s.
    pub estimates: Vec<f64>,
    /// Fitness: the mean of the last three estimates, m/s.
    pub fitness: f64,
    /// Whether the estimates agreed within the tolerance.
    pub settled: bool,
    /// Best fitness so far, m/s.
    pub best: f64,
}

/// One completed Powell iteration, as the records keep it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// The iteration, from 1.
    pub iteration: usize,
    /// Tick at which it ended.
    pub ended: Tick,
    /// Fitness evaluations so far.
    pub evaluations: usize,
    /// Speed of the current point at its start, m/s.
    pub speed_start: f64,
    /// Speed of the current point at its end, m/s.
    pub speed_end: f64,
    /// Best fitness so far, m/s.
    pub best: f64,
}

/// The optimising master failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimizingMasterError {
    #[error(transparent)]
    Optimizer(#[from] LearnerError),
    #[error(transparent)]
    Fitness(#[from] FitnessConfigError),
    #[error(transparent)]
    Tell(#[from] PowellTellError),
    #[error(transparent)]
    Position(#[from] PushError),
    #[error("the damaged robot's parameter space: {0}")]
    Space(#[from] SpaceError),
}

/// The gait being evaluated.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Running {
    candidate: Candidate,
    started: Tick,
    estimator: FitnessEstimator,
}

/// The master's optimisation loop, tick by tick.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct OptimizingMaster {
    optimizer: OnlineLearner,
    fitness: FitnessConfig,
    running: Option<Running>,
    records: Vec<EvaluationRecord>,
    iterations: Vec<IterationRecord>,
    best: Option<f64>,
    finished: bool,
    /// End the run once Powell has stopped.
    stop_when_finished: bool,
    /// The asymmetric genes of the robot, to optimise the damaged body after a failure.
    asymmetric: Option<Vec<Gene>>,
    /// Index of the first evaluation of the current optimisation (after the latest failure).
    segment_start: usize,
    /// The failed modules the current optimisation is for.
    failed: FailedSet,
}

impl OptimizingMaster {
    /// Optimises from `optimizer`'s start gait with the fitness settings `fitness`.
    pub fn new(
        optimizer: impl Into<OnlineLearner>,
        fitness: FitnessConfig,
    ) -> Result<OptimizingMaster, OptimizingMasterError> {
        FitnessEstimator::new(fitness)?;
        Ok(OptimizingMaster {
            optimizer: optimizer.into(),
            fitness,
            running: None,
            records: Vec::new(),
            iterations: Vec::new(),
            best: None,
            finished: false,
            stop_when_finished: false,
            asymmetric: None,
            segment_start: 0,
            failed: FailedSet::NONE,
        })
    }

    /// After a module failure, optimise the asymmetric vector of `genes` (the robot's genes
    /// without mirror sharing) without the failed modules' genes.
    pub fn adapting_with(mut self, genes: Vec<Gene>) -> OptimizingMaster {
        self.asymmetric = Some(genes);
        self
    }

    /// Index of the first evaluation of the current optimisation: 0, or the first after the
    /// latest change of the failed modules.
    pub fn segment_start(&self) -> usize {
        self.segment_start
    }

    /// The failed modules changed to `failed` at tick `tick`: the evaluation under way is
    /// dropped (it measured another body), and the learner starts again on the asymmetric
    /// vector of the live modules, from the gait in force (the paper's failure experiment). A
    /// master without asymmetric genes goes on as it was.
    pub fn adapt(&mut self, tick: Tick, failed: FailedSet) -> Result<(), OptimizingMasterError> {
        // A master resumed from its checkpoint hears of the same failures again.
        if failed == self.failed {
            return Ok(());
        }
        self.failed = failed;
        let Some(genes) = self.asymmetric.clone() else {
            return Ok(());
        };
        let Some(current) = self.current() else {
            return Ok(());
        };
        let removed: Vec<usize> = failed.iter().collect();
        let space = ParameterSpace::new(without_modules(genes, &removed))?;
        let gait: Vec<(f64, f64)> = current.gait.iter().map(|g| (g.energy, g.phase)).collect();
        let restart = self.records.len() as u64;
        self.optimizer = self.optimizer.restarted(space, gait, restart)?;
        self.running = None;
        self.finished = false;
        self.segment_start = self.records.len();
        tracing::warn!(
            tick,
            failed = removed.len(),
            parameters = self.optimizer.space().len(),
            "the body changed: optimising the asymmetric vector from the current gait"
        );
        Ok(())
    }

    /// Asks to end the run once Powell's method has stopped (see [`Self::wants_stop`]).
    pub fn stop_when_finished(mut self, stop: bool) -> OptimizingMaster {
        self.stop_when_finished = stop;
        self
    }

    /// Whether the run should end after this tick: Powell has stopped and the master was asked
    /// to end the run then.
    pub fn wants_stop(&self) -> bool {
        self.finished && self.stop_when_finished
    }

    /// The evaluations so far.
    pub fn records(&self) -> &[EvaluationRecord] {
        &self.records
    }

    /// The completed Powell iterations.
    pub fn iterations(&self) -> &[IterationRecord] {
        &self.iterations
    }

    /// The gait in force: the one being evaluated, or the best once Powell has stopped (`None`
    /// before the first tick).
    pub fn current(&self) -> Option<Candidate> {
        match (&self.running, self.optimizer.next()) {
            (Some(running), _) => Some(running.candidate.clone()),
            (None, OnlineAsk::Done { best, .. }) if self.finished => Some(best),
            (None, _) => None,
        }
    }

    /// Takes over again after a restart at tick `tick` (a master resumed from its checkpoint):
    /// the evaluation that was running when the master died starts its measurement again from
    /// here, as no period of it was recorded, and the gait in force is sent again (the robot kept
    /// walking with it, but the message announcing it may have been lost with the master).
    /// Nothing recorded is repeated or lost.
    pub fn resume(
        &mut self,
        tick: Tick,
        out: &mut Vec<ParameterMessage>,
    ) -> Result<(), OptimizingMasterError> {
        if let Some(running) = self.running.as_mut() {
            running.started = tick;
            running.estimator = FitnessEstimator::new(self.fitness)?;
        }
        if let Some(candidate) = self.current().filter(|_| self.sets_gaits()) {
            send(&candidate, out);
        }
        Ok(())
    }

    /// Whether the modules learn themselves (`learner = "distributed"`): the master then sets
    /// only the start gait and broadcasts every evaluation's fitness instead.
    pub fn modules_learn(&self) -> bool {
        self.optimizer.kind() == LearnerKind::Distributed
    }

    /// Whether the master sends the gaits it evaluates: always, but when the modules learn, only
    /// the start gait (before the first evaluation has ended).
    fn sets_gaits(&self) -> bool {
        !self.modules_learn() || self.records.is_empty()
    }

    /// What the master broadcasts to the modules' learners after `record` ended (`None` unless
    /// the modules learn).
    pub fn fitness_message(&self, record: &EvaluationRecord) -> Option<FitnessMessage> {
        self.modules_learn().then_some(FitnessMessage {
            evaluation: record.index as u64,
            segment: self.segment_start as u64,
            fitness: record.fitness,
        })
    }

    /// Whether Powell's method has stopped (the best gait is then running).
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// The optimiser.
    pub fn optimizer(&self) -> &OnlineLearner {
        &self.optimizer
    }

    /// Handles tick `tick`, the root at `root` (x, y in m) at its start. Appends the parameter
    /// messages to send to `out`; returns the evaluation that ended at this tick, if any.
    pub fn on_tick(
        &mut self,
        tick: Tick,
        root: [f64; 2],
        out: &mut Vec<ParameterMessage>,
    ) -> Result<Option<EvaluationRecord>, OptimizingMasterError> {
        if self.finished {
            return Ok(None);
        }
        let mut ended = None;
        if let Some(running) = self.running.as_mut() {
            let Some(estimate) = running.estimator.push(root[0], root[1])? else {
                return Ok(None);
            };
            if let Some(running) = self.running.take() {
                ended = Some(self.record(tick, running, estimate)?);
            }
        }
        // Nothing runs yet, or an evaluation just ended: set the next gait, measured from here.
        self.start_next(tick, out)?;
        if let Some(running) = self.running.as_mut() {
            running.estimator.push(root[0], root[1])?;
        }
        Ok(ended)
    }

    fn record(
        &mut self,
        tick: Tick,
        running: Running,
        estimate: Estimate,
    ) -> Result<EvaluationRecord, OptimizingMasterError> {
        let iteration = self.optimizer.iteration();
        let line = self.optimizer.line();
        let events = self.optimizer.tell(estimate.fitness)?;
        let best = self
            .best
            .map_or(estimate.fitness, |b| b.max(estimate.fitness));
        self.best = Some(best);
        for event in &events {
            let LearnerEvent::IterationEnd {
                iteration,
                value_start,
                value_end,
            } = event;
            tracing::info!(iteration, best, "learner iteration done");
            self.iterations.push(IterationRecord {
                iteration: *iteration,
                ended: tick,
                evaluations: self.records.len() + 1,
                speed_start: *value_start,
                speed_end: *value_end,
                best,
            });
        }
        let record = EvaluationRecord {
            index: self.records.len(),
            started: running.started,
            ended: tick,
            iteration,
            line,
            vector: running.candidate.vector,
            estimates: estimate.estimates,
            fitness: estimate.fitness,
            settled: estimate.settled,
            best,
        };
        self.records.push(record.clone());
        Ok(record)
    }

    /// Asks Powell for the next gait and sends it (or the best gait when Powell is done).
    fn start_next(
        &mut self,
        tick: Tick,
        out: &mut Vec<ParameterMessage>,
    ) -> Result<(), OptimizingMasterError> {
        match self.optimizer.next() {
            OnlineAsk::Evaluate(candidate) => {
                if self.sets_gaits() {
                    send(&candidate, out);
                }
                self.running = Some(Running {
                    candidate,
                    started: tick,
                    estimator: FitnessEstimator::new(self.fitness)?,
                });
            }
            OnlineAsk::Done { best, .. } => {
                send(&best, out);
                self.finished = true;
            }
        }
        Ok(())
    }
}

fn send(candidate: &Candidate, out: &mut Vec<ParameterMessage>) {
    out.extend(candidate.gait.iter().map(|g| ParameterMessage {
        module: g.module as u32,
        energy: g.energy,
        phase: g.phase,
    }));
}

#[cfg(test)]
mod tests;
