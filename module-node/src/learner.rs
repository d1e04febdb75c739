//! The distributed learner (`learner = "distributed"`, docs/learners.md): every oscillating module
//! runs its own (1+1) hill climber on its own genes and hears only the fitness the master
//! broadcasts after each evaluation (through its master link, so loss and latency act on it), as
//! in Christensen, Sproewitz & Ijspeert's distributed online learning of CPGs (2010).
//!
//! - **Genes**: a module's energy E (rad^2) and, unless it is the root, its phase phi (rad): the
//!   genes the symmetric mapping gives it. Mirrored modules that share a gene run twin
//!   learners: each draws that gene's perturbation from the seed of the gene's *owner* (the
//!   lowest module index expressing it), so twins that heard the same fitnesses hold the same
//!   value, and the search space is the one Powell, CMA-ES and SPSA search (12 genes for
//!   eleven), with no message between modules.
//! - **Rounds**: evaluation n measures the gait every module set after hearing the fitness of
//!   n - 1. Every module judges with the same [`SharedReward`] rule, on the fitness alone: the
//!   start gait is measured first; a candidate (the incumbent, each gene perturbed by a Gaussian
//!   step of [`DistributedSettings::step_at`] scales) replaces the incumbent if its single
//!   evaluation beats the incumbent's value, the mean of its latest k evaluations; otherwise
//!   the next evaluation measures the incumbent again (the noise-aware incumbent of the other
//!   learners).
//! - **Loss**: a module that missed fitnesses (the next one it hears is for a later evaluation)
//!   skips its update: it cannot tell which gait the missed fitness measured. It goes back to its
//!   incumbent, measured again in the evaluation after the one it heard. Duplicates and stale
//!   fitnesses are ignored.
//! - **Failures**: a fitness of a new optimisation (its `segment` changed: the master started
//!   again on the damaged body) starts the learner again from the genes in force, each gene its
//!   own now (the asymmetric vector of the paper's failure experiment).
//! - **Checkpoint**: its whole state serialises; a restarted module resumes it
//!   ([`crate::checkpoint`]).

use protocol::message::FitnessMessage;
use protocol::scenario::{DistributedSettings, LearnerKind, Scenario};
use protocol::units::{MAX_ENERGY, MIN_ENERGY};
use protocol::{ModuleIndex, Robot, Role};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// What the next evaluation measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Turn {
    /// The gait in force, whose value is not known yet (the start, or after a skip).
    Start,
    /// A perturbation of the incumbent.
    Candidate,
    /// The incumbent again.
    Reevaluation,
}

/// What a fitness decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The start gait was measured: it is the incumbent.
    Started,
    /// The candidate beat the incumbent and replaced it.
    Accepted,
    /// The candidate did not: the incumbent is measured again next.
    Rejected,
    /// The incumbent's value now averages one more evaluation.
    Reevaluated,
}

/// The rule every module (and the master, for its records) applies to the broadcast fitness:
/// the incumbent's value and what the next evaluation measures. It sees speeds only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SharedReward {
    /// The incumbent's latest evaluations, m/s, oldest first, at most `window`.
    history: Vec<f64>,
    /// k.
    window: usize,
    turn: Turn,
}

impl SharedReward {
    /// Nothing measured yet; the incumbent's value averages at most `window` evaluations.
    pub fn new(window: usize) -> SharedReward {
        SharedReward {
            history: Vec::new(),
            window: window.max(1),
            turn: Turn::Start,
        }
    }

    /// The incumbent's value, m/s: the mean of its latest evaluations (`None` before any).
    pub fn value(&self) -> Option<f64> {
        (!self.history.is_empty())
            .then(|| self.history.iter().sum::<f64>() / self.history.len() as f64)
    }

    /// What the next evaluation measures.
    pub fn turn(&self) -> Turn {
        self.turn
    }

    /// The speed, m/s, the evaluation [`Self::turn`] asked for measured.
    pub fn tell(&mut self, speed: f64) -> Verdict {
        let verdict = match (self.turn, self.value()) {
            (Turn::Start, _) | (_, None) => {
                self.history = vec![speed];
                Verdict::Started
            }
            (Turn::Candidate, Some(value)) if speed > value => {
                self.history = vec![speed];
                Verdict::Accepted
            }
            (Turn::Candidate, Some(_)) => Verdict::Rejected,
            (Turn::Reevaluation, Some(_)) => {
                self.history.push(speed);
                let excess = self.history.len().saturating_sub(self.window);
                self.history.drain(..excess);
                Verdict::Reevaluated
            }
        };
        self.turn = if verdict == Verdict::Rejected {
            Turn::Reevaluation
        } else {
            Turn::Candidate
        };
        verdict
    }

    /// Fitnesses were missed: the next evaluation measures the incumbent again (or the gait in
    /// force, if nothing was measured yet).
    pub fn skip(&mut self) {
        self.turn = if self.history.is_empty() {
            Turn::Start
        } else {
            Turn::Reevaluation
        };
    }
}

/// Energy or phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
enum Kind {
    Energy,
    Phase,
}

/// How every module's learner of a run is set up: from the scenario's `[optimizer]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistributedSetup {
    /// `[optimizer.distributed]`, or the defaults.
    pub settings: DistributedSettings,
    /// Mirrored modules share genes (`[optimizer] symmetric`).
    pub symmetric: bool,
    /// The run's seed.
    pub seed: u64,
}

impl DistributedSetup {
    /// The setup `scenario` asks for: `None` unless its learner is `"distributed"`.
    pub fn of(scenario: &Scenario) -> Option<DistributedSetup> {
        let spec = scenario.file.optimizer?;
        (spec.learner == LearnerKind::Distributed).then(|| DistributedSetup {
            settings: spec.distributed.unwrap_or_default(),
            symmetric: spec.symmetric,
            seed: scenario.file.seed,
        })
    }

    /// Module `me`'s learner: `None` for a module without genes (a rigid one).
    pub fn learner(&self, robot: &Robot, me: ModuleIndex) -> Option<ModuleLearner> {
        let m = robot.modules.get(me)?;
        if m.role != Role::Oscillating {
            return None;
        }
        let owner = |kind| match kind {
            _ if !self.symmetric => me,
            Kind::Energy => first(robot, |j, o| o.gene == m.gene && j <= me),
            Kind::Phase if robot.is_limb_start(me) => me,
            Kind::Phase => first(robot, |j, o| {
                o.gene == m.gene && o.parent().is_some() && !robot.is_limb_start(j) && j <= me
            }),
        };
        Some(ModuleLearner {
            settings: self.settings,
            seed: self.seed,
            energy_owner: owner(Kind::Energy),
            phase_owner: m.parent().map(|_| owner(Kind::Phase)),
            me,
            segment: None,
            expecting: 0,
            incumbent: (m.energy, m.phase),
            in_force: None,
            reward: SharedReward::new(self.settings.reevaluation),
            told: 0,
            skipped: 0,
        })
    }
}

/// The lowest oscillating module index for which `pred` holds.
fn first(robot: &Robot, pred: impl Fn(usize, &protocol::Module) -> bool) -> ModuleIndex {
    robot
        .modules
        .iter()
        .enumerate()
        .position(|(j, o)| o.role == Role::Oscillating && pred(j, o))
        .unwrap_or_default()
}

/// One module's learner. See the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModuleLearner {
    settings: DistributedSettings,
    seed: u64,
    me: ModuleIndex,
    /// The module whose seed draws this module's energy perturbations.
    energy_owner: ModuleIndex,
    /// The same for its phase (`None`: the root, which has no phase gene).
    phase_owner: Option<ModuleIndex>,
    /// The first evaluation of the optimisation it learns in (`None`: no fitness heard yet).
    segment: Option<u64>,
    /// The evaluation whose fitness judges the genes in force.
    expecting: u64,
    /// The incumbent (E rad^2, phi rad).
    incumbent: (f64, f64),
    /// The genes this learner set (`None`: it set none yet; the firmware runs the master's).
    in_force: Option<(f64, f64)>,
    reward: SharedReward,
    /// Fitnesses told, and evaluations skipped because their fitness was missed.
    told: u64,
    skipped: u64,
}

impl ModuleLearner {
    /// Hears a fitness broadcast; `running` is what the firmware runs now (E, phi). Returns the
    /// genes to run from now on, if they change hands (a stale or duplicate fitness changes
    /// nothing).
    pub fn hear(&mut self, f: FitnessMessage, running: (f64, f64)) -> Option<(f64, f64)> {
        if f.check().is_err() || self.segment.is_some_and(|s| f.segment < s) {
            return None;
        }
        if self.segment != Some(f.segment) {
            if self.segment.is_some() {
                // The master started again on the damaged body: every gene is this module's.
                self.energy_owner = self.me;
                self.phase_owner = self.phase_owner.map(|_| self.me);
            }
            self.segment = Some(f.segment);
            self.reward = SharedReward::new(self.settings.reevaluation);
            self.incumbent = running;
            self.expecting = f.segment;
        }
        if f.evaluation < self.expecting {
            return None;
        }
        if f.evaluation > self.expecting {
            self.skipped += f.evaluation - self.expecting;
            self.reward.skip();
        } else {
            self.told += 1;
            if matches!(
                self.reward.tell(f.fitness),
                Verdict::Started | Verdict::Accepted
            ) {
                self.incumbent = running;
            }
        }
        let next = f.evaluation + 1;
        self.expecting = next;
        let genes = match self.reward.turn() {
            Turn::Candidate => self.perturbed(next - f.segment),
            Turn::Start | Turn::Reevaluation => self.incumbent,
        };
        self.in_force = Some(genes);
        Some(genes)
    }

    /// The incumbent with each gene moved by a Gaussian step of round `round`'s size, drawn from
    /// its owner's generator for that round.
    fn perturbed(&self, round: u64) -> (f64, f64) {
        let sigma = self.settings.step_at(round);
        let (e, phi) = self.incumbent;
        let draw = |owner, kind| gaussian(self.seed, owner, kind, self.expecting);
        let energy =
            (e + sigma * (MAX_ENERGY - MIN_ENERGY) * draw(self.energy_owner, Kind::Energy))
                .clamp(MIN_ENERGY, MAX_ENERGY);
        let phase = match self.phase_owner {
            Some(owner) => (phi + sigma * PI * draw(owner, Kind::Phase)).rem_euclid(TAU),
            None => phi,
        };
        (energy, phase)
    }

    /// The genes it set (`None` before its first fitness): what a restarted module runs again.
    pub fn in_force(&self) -> Option<(f64, f64)> {
        self.in_force
    }

    /// The incumbent (E rad^2, phi rad) and its value, m/s, once measured.
    pub fn incumbent(&self) -> ((f64, f64), Option<f64>) {
        (self.incumbent, self.reward.value())
    }

    /// Fitnesses told so far.
    pub fn told(&self) -> u64 {
        self.told
    }

    /// Evaluations skipped because their fitness was missed.
    pub fn skipped(&self) -> u64 {
        self.skipped
    }

    /// The evaluation whose fitness it waits for.
    pub fn expecting(&self) -> u64 {
        self.expecting
    }
}

/// A standard normal draw for gene `(owner, kind)` in evaluation `evaluation`, from `seed`
/// alone (Box-Muller on two uniforms of its own generator).
fn gaussian(seed: u64, owner: ModuleIndex, kind: Kind, evaluation: u64) -> f64 {
    let stream = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((owner as u64).wrapping_mul(0xD1B5_4A32_D192_ED03))
        .wrapping_add(evaluation.wrapping_mul(0x94D0_49BB_1331_11EB))
        ^ match kind {
            Kind::Energy => 0x0E4E_26F0,
            Kind::Phase => 0x0FA5_E000,
        };
    let mut rng = ChaCha8Rng::seed_from_u64(stream);
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

#[cfg(test)]
mod tests;
