//! The master a scenario asks for, and the summary of an optimisation: shared by the in-process
//! runner (`yamor optimize`) and the master process (`yamor run`), so both do the same.

use crate::checkpoint::{self, CheckpointError};
use crate::optimize::{
    FitnessConfig, GeneKind, LearnerError, OnlineLearner, ParameterSpace, SpaceError,
    genes_from_robot,
};
use crate::{Master, MasterLogic, OptimizingMaster, OptimizingMasterError, ParameterChange};
use protocol::Robot;
use protocol::scenario::{OptimizerSpec, OptimizerStart, Scenario};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The optimising master could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum OptimizerSetupError {
    #[error("the scenario has no [optimizer] section")]
    NoOptimizer,
    #[error("the robot's parameter space: {0}")]
    Space(#[from] SpaceError),
    #[error(transparent)]
    Learner(#[from] LearnerError),
    #[error(transparent)]
    Master(#[from] OptimizingMasterError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
}

/// The start gait: the robot file's, or random (E uniform in [0.05, pi/4], phi in [0, 2 pi)) for
/// every gene, drawn from `seed`.
fn start_gait(
    robot: &Robot,
    space: &ParameterSpace,
    spec: &OptimizerSpec,
    seed: u64,
) -> Vec<(f64, f64)> {
    let mut gait: Vec<(f64, f64)> = robot.modules.iter().map(|m| (m.energy, m.phase)).collect();
    if spec.start == OptimizerStart::Random {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x0971_7A2E);
        for gene in space.genes() {
            let value = match gene.kind {
                GeneKind::Energy => rng.random_range(0.05..=std::f64::consts::FRAC_PI_4),
                GeneKind::Phase => rng.random_range(0.0..std::f64::consts::TAU),
            };
            for &m in &gene.modules {
                if let Some(slot) = gait.get_mut(m) {
                    match gene.kind {
                        GeneKind::Energy => slot.0 = value,
                        GeneKind::Phase => slot.1 = value,
                    }
                }
            }
        }
    }
    gait
}

/// The master a scenario asks for: optimising with an `[optimizer]` section, else scripted.
pub fn master_for(scenario: &Scenario) -> Result<MasterLogic, OptimizerSetupError> {
    if scenario.file.optimizer.is_some() {
        return optimizing_master(scenario);
    }
    Ok(MasterLogic::Scripted(Master::new(scripted_changes(
        scenario,
    ))))
}

/// The scenario's scripted parameter changes (its `[[change]]` sections), at their ticks.
pub fn scripted_changes(scenario: &Scenario) -> Vec<ParameterChange> {
    scenario
        .parameter_changes()
        .into_iter()
        .map(|(tick, message)| ParameterChange { tick, message })
        .collect()
}

/// The optimising master a scenario asks for.
pub fn optimizing_master(scenario: &Scenario) -> Result<MasterLogic, OptimizerSetupError> {
    let spec = scenario
        .file
        .optimizer
        .ok_or(OptimizerSetupError::NoOptimizer)?;
    let robot = &scenario.robot;
    let space = ParameterSpace::new(genes_from_robot(robot, spec.symmetric))?;
    let gait = start_gait(robot, &space, &spec, scenario.file.seed);
    // The learner's own seed, apart from the start gait's.
    let seed = scenario.file.seed ^ 0x1EA2_4E25;
    let optimizer = OnlineLearner::new(space, gait, spec.learner_spec(), seed)?;
    let master = OptimizingMaster::new(optimizer, FitnessConfig::default())?
        .stop_when_finished(spec.stop_when_converged)
        .adapting_with(genes_from_robot(robot, false));
    Ok(MasterLogic::Optimizing(Box::new(master)))
}

/// The master of a run directory's scenario: resumed from the directory's checkpoint if there is
/// one (a master started again on its run), else new. Returns whether it was resumed.
pub fn master_in(
    scenario: &Scenario,
    dir: &Path,
) -> Result<(MasterLogic, bool), OptimizerSetupError> {
    if scenario.file.optimizer.is_some()
        && let Some(master) = checkpoint::load(dir, &scenario.robot)?
    {
        return Ok((MasterLogic::Optimizing(Box::new(master)), true));
    }
    Ok((master_for(scenario)?, false))
}

/// The result of an optimisation, in the columns of the paper's Table II.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizationSummary {
    /// Fitness of the start gait, m/s.
    pub initial_speed: f64,
    /// Fitness of the best gait at the end (the mean of its latest evaluations), m/s.
    pub speed_after_powell: f64,
    /// Simulated minutes until Powell stopped (or the run ended).
    pub minutes: f64,
    /// Fitness evaluations.
    pub fitness_evaluations: usize,
    /// Powell iterations completed.
    pub powell_iterations: usize,
    /// Whether Powell's method converged before the run ended.
    pub converged: bool,
    /// Number of free parameters.
    pub parameters: usize,
}

impl OptimizationSummary {
    /// The summary of the master's state after a run.
    pub fn of(master: &OptimizingMaster) -> Option<OptimizationSummary> {
        // After a failure, the optimisation of the damaged body is the one summarised.
        let start = master.segment_start();
        let records = master.records().get(start..)?;
        let first = records.first()?;
        let last = records.last()?;
        let optimizer = master.optimizer();
        let speed_after = optimizer.best().map_or(last.best, |(_, speed)| speed);
        Some(OptimizationSummary {
            initial_speed: first.fitness,
            speed_after_powell: speed_after,
            minutes: (last.ended - first.started) as f64 * protocol::units::TICK / 60.0,
            fitness_evaluations: records.len(),
            powell_iterations: master
                .iterations()
                .iter()
                .filter(|i| i.evaluations > start)
                .count(),
            converged: master.finished(),
            parameters: optimizer.space().len(),
        })
    }
}
