//! SPSA, simultaneous perturbation stochastic approximation (Spall 1998, "Implementation of the
//! simultaneous perturbation algorithm for stochastic optimization"), as an ask/tell state
//! machine maximising a speed.
//!
//! Iteration `k` (from 0) perturbs every coordinate of `theta` at once by `+- c_k` (signs
//! `Delta_k`, +1 or -1 with equal chance, drawn from the seeded generator of `(seed, k)`),
//! evaluates `theta + c_k Delta_k` and `theta - c_k Delta_k`, and steps
//! `theta_j += a_k (f+ - f-) / (2 c_k Delta_kj)`, each coordinate's step bounded by `max_step`;
//! `a_k = a / (k + 1 + A)^0.602`, `c_k = c / (k + 1)^0.101`. All of it in the scaled coordinates
//! of [`Coordinates`]; energies are clamped into their interval.
//!
//! `theta` itself is never evaluated: the gait walked at the end is the [`Incumbent`], the best
//! evaluated point, re-evaluated when an iteration found nothing better (one extra evaluation).
//! The first question is the start point (`theta_0`).

use super::coordinates::{Coordinates, round_rng};
use super::incumbent::Incumbent;
use super::{Learner, LearnerAsk, LearnerEvent};
use crate::optimize::bounds::Bound;
use crate::optimize::powell::PowellTellError;
use protocol::scenario::SpsaSettings;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Spall's exponent of the step gain.
const ALPHA: f64 = 0.602;
/// Spall's exponent of the perturbation.
const GAMMA: f64 = 0.101;

/// Where the state machine is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Phase {
    Start,
    Plus,
    Minus { plus: f64 },
    Reevaluate,
    Finished,
}

/// SPSA maximising a speed. See the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spsa {
    coordinates: Coordinates,
    settings: SpsaSettings,
    seed: u64,
    start: Vec<f64>,
    /// The current estimate, scaled.
    theta: Vec<f64>,
    /// Iterations completed.
    k: usize,
    /// This iteration's signs and perturbation.
    delta: Vec<f64>,
    c_k: f64,
    value_at_start: f64,
    incumbent: Option<Incumbent>,
    phase: Phase,
}

impl Spsa {
    /// Starts from `start` (a vector obeying `bounds`) with `settings`, drawing from `seed`.
    pub fn new(start: Vec<f64>, bounds: Vec<Bound>, settings: &SpsaSettings, seed: u64) -> Spsa {
        let coordinates = Coordinates::new(bounds);
        Spsa {
            theta: coordinates.repaired(&coordinates.scaled(&start)),
            coordinates,
            settings: *settings,
            seed,
            start,
            k: 0,
            delta: Vec::new(),
            c_k: 0.0,
            value_at_start: f64::NAN,
            incumbent: None,
            phase: Phase::Start,
        }
    }

    /// The current estimate theta, as a vector.
    pub fn theta(&self) -> Vec<f64> {
        self.coordinates.vector(&self.theta)
    }

    fn begin_iteration(&mut self) {
        let mut rng = round_rng(self.seed, self.k);
        self.delta = (0..self.theta.len())
            .map(|_| if rng.random::<bool>() { 1.0 } else { -1.0 })
            .collect();
        self.c_k = self.settings.perturbation / ((self.k + 1) as f64).powf(GAMMA);
        self.value_at_start = self.incumbent.as_ref().map_or(f64::NAN, Incumbent::value);
        self.phase = Phase::Plus;
    }

    /// `theta + sign c_k Delta`, repaired.
    fn perturbed(&self, sign: f64) -> Vec<f64> {
        let y: Vec<f64> = self
            .theta
            .iter()
            .zip(&self.delta)
            .map(|(t, d)| t + sign * self.c_k * d)
            .collect();
        self.coordinates.repaired(&y)
    }

    fn step(&mut self, plus: f64, minus: f64) {
        let a_k = self.settings.gain / ((self.k + 1) as f64 + self.settings.stability).powf(ALPHA);
        let max = self.settings.max_step;
        let moved: Vec<f64> = self
            .theta
            .iter()
            .zip(&self.delta)
            .map(|(t, d)| t + (a_k * (plus - minus) / (2.0 * self.c_k * d)).clamp(-max, max))
            .collect();
        self.theta = self.coordinates.repaired(&moved);
    }

    fn end_iteration(&mut self, events: &mut Vec<LearnerEvent>) {
        self.k += 1;
        events.push(LearnerEvent::IterationEnd {
            iteration: self.k,
            value_start: self.value_at_start,
            value_end: self.incumbent.as_ref().map_or(f64::NAN, Incumbent::value),
        });
        if self.k >= self.settings.max_iterations {
            self.phase = Phase::Finished;
        } else {
            self.begin_iteration();
        }
    }
}

impl Learner for Spsa {
    fn ask(&self) -> LearnerAsk {
        let incumbent = self.incumbent.as_ref();
        match (&self.phase, incumbent) {
            (Phase::Start, _) | (_, None) => LearnerAsk::Evaluate(self.start.clone()),
            (Phase::Plus, _) => LearnerAsk::Evaluate(self.coordinates.vector(&self.perturbed(1.0))),
            (Phase::Minus { .. }, _) => {
                LearnerAsk::Evaluate(self.coordinates.vector(&self.perturbed(-1.0)))
            }
            (Phase::Reevaluate, Some(best)) => LearnerAsk::Evaluate(best.point.clone()),
            (Phase::Finished, Some(best)) => LearnerAsk::Done {
                point: best.point.clone(),
                value: best.value(),
                converged: false,
            },
        }
    }

    fn tell(&mut self, speed: f64) -> Result<Vec<LearnerEvent>, PowellTellError> {
        if !speed.is_finite() {
            return Err(PowellTellError::NotFinite(speed));
        }
        let mut events = Vec::new();
        match self.phase.clone() {
            Phase::Finished => return Err(PowellTellError::Finished),
            Phase::Start => {
                let window = self.settings.reevaluation;
                self.incumbent = Some(Incumbent::new(self.start.clone(), speed, window));
                self.begin_iteration();
            }
            Phase::Plus => self.phase = Phase::Minus { plus: speed },
            Phase::Minus { plus } => {
                let (sign, value) = if plus >= speed {
                    (1.0, plus)
                } else {
                    (-1.0, speed)
                };
                let point = self.coordinates.vector(&self.perturbed(sign));
                self.step(plus, speed);
                let replaced = self
                    .incumbent
                    .as_mut()
                    .is_none_or(|incumbent| incumbent.challenge(&point, value));
                if replaced {
                    self.end_iteration(&mut events);
                } else {
                    self.phase = Phase::Reevaluate;
                }
            }
            Phase::Reevaluate => {
                if let Some(incumbent) = self.incumbent.as_mut() {
                    incumbent.reevaluated(speed);
                }
                self.end_iteration(&mut events);
            }
        }
        Ok(events)
    }

    fn best(&self) -> Option<(Vec<f64>, f64)> {
        self.incumbent
            .as_ref()
            .map(|i| (i.point.clone(), i.value()))
    }

    fn iteration(&self) -> usize {
        if self.incumbent.is_none() {
            0
        } else {
            self.k + 1
        }
    }
}
