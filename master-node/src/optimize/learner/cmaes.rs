//! CMA-ES, the covariance matrix adaptation evolution strategy (Hansen's tutorial, "The CMA
//! Evolution Strategy", 2016: the (mu/mu_w, lambda) strategy with cumulative step-size
//! adaptation, rank-one and rank-mu updates), as an ask/tell state machine maximising a speed.
//!
//! Written here rather than taken from the `cmaes` crate (0.2): that crate's `CMAES` owns the
//! objective function and calls it itself for a whole generation (no ask/tell), and its state
//! does not serialise, so it can be neither driven tick by tick nor checkpointed.
//!
//! - It searches the scaled coordinates of [`Coordinates`]: sigma is in scales, C starts as the
//!   identity. Candidates are repaired (energies clamped) before they are evaluated, and the
//!   repaired points update the distribution.
//! - Generation `g` draws its candidates from the seeded generator of `(seed, g)`, at the start
//!   of the generation; the state holds them, so a resumed learner asks the same.
//! - The first question is the start point (the current gait, whose speed is measured first);
//!   it is the first mean and the first incumbent ([`Incumbent`], re-evaluated as Powell does).
//! - It stops after `max_generations`, or (converged) when sigma times the largest standard
//!   deviation of C is below 1e-3 scales.

use super::coordinates::{Coordinates, normal, round_rng};
use super::incumbent::Incumbent;
use super::{Learner, LearnerAsk, LearnerEvent};
use crate::optimize::bounds::Bound;
use crate::optimize::powell::PowellTellError;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use protocol::scenario::CmaesSettings;
use serde::{Deserialize, Serialize};

/// sigma times the largest standard deviation below which the search has converged, scales.
const CONVERGED: f64 = 1e-3;

/// The strategy parameters of dimension `n` and population `lambda` (Hansen's defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Parameters {
    lambda: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
}

impl Parameters {
    fn new(n: usize, lambda: usize) -> Parameters {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| (mu as f64 + 0.5).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Parameters {
            lambda,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

/// Where the state machine is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Phase {
    /// Waiting for the start point's value.
    Start,
    /// Waiting for candidate `index` of the generation.
    Sample { index: usize },
    /// Waiting for a re-evaluation of the incumbent.
    Reevaluate,
    /// Stopped.
    Finished { converged: bool },
}

/// CMA-ES maximising a speed. See the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cmaes {
    coordinates: Coordinates,
    parameters: Parameters,
    max_generations: usize,
    seed: u64,
    /// The start point (the first question), as a vector.
    start: Vec<f64>,
    /// The distribution's mean, scaled.
    mean: Vec<f64>,
    /// Its step size, scales.
    sigma: f64,
    /// Its covariance, row-major n x n.
    covariance: Vec<f64>,
    /// The evolution paths of sigma and of C.
    path_sigma: Vec<f64>,
    path_c: Vec<f64>,
    /// The generation under way, from 1 (0 while the start point is measured).
    generation: usize,
    /// This generation's candidates (scaled, repaired) and the speeds told so far, m/s.
    candidates: Vec<Vec<f64>>,
    speeds: Vec<f64>,
    /// The incumbent's value when the generation began, m/s.
    value_at_start: f64,
    incumbent: Option<Incumbent>,
    reevaluation: usize,
    phase: Phase,
}

impl Cmaes {
    /// Starts from `start` (a vector obeying `bounds`) with `settings`, drawing from `seed`.
    pub fn new(start: Vec<f64>, bounds: Vec<Bound>, settings: &CmaesSettings, seed: u64) -> Cmaes {
        let coordinates = Coordinates::new(bounds);
        let n = start.len().max(1);
        let lambda = if settings.population == 0 {
            4 + (3.0 * (n as f64).ln()).floor() as usize
        } else {
            settings.population
        };
        let identity = (0..n * n)
            .map(|k| if k / n == k % n { 1.0 } else { 0.0 })
            .collect();
        Cmaes {
            parameters: Parameters::new(n, lambda),
            max_generations: settings.max_generations.max(1),
            seed,
            mean: coordinates.repaired(&coordinates.scaled(&start)),
            coordinates,
            start,
            sigma: settings.sigma,
            covariance: identity,
            path_sigma: vec![0.0; n],
            path_c: vec![0.0; n],
            generation: 0,
            candidates: Vec::new(),
            speeds: Vec::new(),
            value_at_start: f64::NAN,
            incumbent: None,
            reevaluation: settings.reevaluation,
            phase: Phase::Start,
        }
    }

    /// The step size, scales.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Candidates per generation.
    pub fn population(&self) -> usize {
        self.parameters.lambda
    }

    fn n(&self) -> usize {
        self.mean.len()
    }

    fn matrix(&self) -> DMatrix<f64> {
        let n = self.n();
        DMatrix::from_row_slice(n, n, &self.covariance)
    }

    /// C = B D^2 B^T: B and D (the standard deviations along B's columns).
    fn eigen(&self) -> (DMatrix<f64>, DVector<f64>) {
        let e = SymmetricEigen::new(self.matrix());
        let d = e.eigenvalues.map(|v| v.max(1e-20).sqrt());
        (e.eigenvectors, d)
    }

    /// Draws generation `generation`'s candidates.
    fn begin_generation(&mut self) {
        self.generation += 1;
        self.value_at_start = self.incumbent.as_ref().map_or(f64::NAN, Incumbent::value);
        let (b, d) = self.eigen();
        let (n, mean) = (self.n(), DVector::from_column_slice(&self.mean));
        let mut rng = round_rng(self.seed, self.generation);
        self.candidates = (0..self.parameters.lambda)
            .map(|_| {
                let z = DVector::from_fn(n, |_, _| normal(&mut rng));
                let y = &mean + (&b * d.component_mul(&z)) * self.sigma;
                self.coordinates.repaired(y.as_slice())
            })
            .collect();
        self.speeds.clear();
        self.phase = Phase::Sample { index: 0 };
    }

    /// Hansen's update from the generation's candidates and their speeds.
    fn update(&mut self) {
        let (n, p) = (self.n(), self.parameters.clone());
        let mut order: Vec<usize> = (0..self.candidates.len()).collect();
        // Fastest first.
        order.sort_by(|&a, &b| self.speeds[b].total_cmp(&self.speeds[a]));
        let old = DVector::from_column_slice(&self.mean);
        let steps: Vec<DVector<f64>> = order
            .iter()
            .take(p.weights.len())
            .map(|&i| (DVector::from_column_slice(&self.candidates[i]) - &old) / self.sigma)
            .collect();
        let y_w = steps
            .iter()
            .zip(&p.weights)
            .fold(DVector::zeros(n), |acc, (y, w)| acc + y * *w);
        let mean = &old + &y_w * self.sigma;
        let (b, d) = self.eigen();
        let inverse_root = &b * DMatrix::from_diagonal(&d.map(|v| 1.0 / v)) * b.transpose();
        let ps = DVector::from_column_slice(&self.path_sigma) * (1.0 - p.c_sigma)
            + inverse_root * &y_w * (p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff).sqrt();
        let decay = 1.0 - (1.0 - p.c_sigma).powi(2 * self.generation as i32);
        let h_sigma = ps.norm() / decay.sqrt() < (1.4 + 2.0 / (n as f64 + 1.0)) * p.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        let pc = DVector::from_column_slice(&self.path_c) * (1.0 - p.c_c)
            + &y_w * (h * (p.c_c * (2.0 - p.c_c) * p.mu_eff).sqrt());
        let rank_mu = steps
            .iter()
            .zip(&p.weights)
            .fold(DMatrix::zeros(n, n), |acc, (y, w)| {
                acc + y * y.transpose() * *w
            });
        let c = self.matrix() * (1.0 - p.c_1 - p.c_mu)
            + (&pc * pc.transpose() + self.matrix() * ((1.0 - h) * p.c_c * (2.0 - p.c_c))) * p.c_1
            + rank_mu * p.c_mu;
        let c = (&c + c.transpose()) * 0.5;
        self.sigma *= ((p.c_sigma / p.d_sigma) * (ps.norm() / p.chi_n - 1.0)).exp();
        // A step larger than a few scales only wraps phases around; it is noise, not search.
        self.sigma = self.sigma.min(2.0);
        self.mean = self.coordinates.repaired(mean.as_slice());
        self.path_sigma = ps.as_slice().to_vec();
        self.path_c = pc.as_slice().to_vec();
        self.covariance = c.transpose().as_slice().to_vec();
    }

    /// Ends the generation (after the incumbent's challenge or re-evaluation).
    fn end_generation(&mut self, events: &mut Vec<LearnerEvent>) {
        let value = self.incumbent.as_ref().map_or(f64::NAN, Incumbent::value);
        events.push(LearnerEvent::IterationEnd {
            iteration: self.generation,
            value_start: self.value_at_start,
            value_end: value,
        });
        let (_, d) = self.eigen();
        let spread = self.sigma * d.max();
        if spread < CONVERGED {
            self.phase = Phase::Finished { converged: true };
        } else if self.generation >= self.max_generations {
            self.phase = Phase::Finished { converged: false };
        } else {
            self.begin_generation();
        }
    }
}

impl Learner for Cmaes {
    fn ask(&self) -> LearnerAsk {
        match (&self.phase, &self.incumbent) {
            (Phase::Start, _) => LearnerAsk::Evaluate(self.start.clone()),
            (Phase::Sample { index }, _) => match self.candidates.get(*index) {
                Some(y) => LearnerAsk::Evaluate(self.coordinates.vector(y)),
                None => LearnerAsk::Evaluate(self.coordinates.vector(&self.mean)),
            },
            (Phase::Reevaluate, Some(best)) => LearnerAsk::Evaluate(best.point.clone()),
            (Phase::Finished { converged }, Some(best)) => LearnerAsk::Done {
                point: best.point.clone(),
                value: best.value(),
                converged: *converged,
            },
            // Only an inconsistent checkpoint has no incumbent after the start.
            (_, None) => LearnerAsk::Evaluate(self.start.clone()),
        }
    }

    fn tell(&mut self, speed: f64) -> Result<Vec<LearnerEvent>, PowellTellError> {
        if !speed.is_finite() {
            return Err(PowellTellError::NotFinite(speed));
        }
        let mut events = Vec::new();
        match self.phase.clone() {
            Phase::Finished { .. } => return Err(PowellTellError::Finished),
            Phase::Start => {
                self.incumbent = Some(Incumbent::new(self.start.clone(), speed, self.reevaluation));
                self.begin_generation();
            }
            Phase::Sample { index } => {
                self.speeds.push(speed);
                if index + 1 < self.candidates.len() {
                    self.phase = Phase::Sample { index: index + 1 };
                    return Ok(events);
                }
                let best = (0..self.speeds.len())
                    .max_by(|&a, &b| self.speeds[a].total_cmp(&self.speeds[b]))
                    .unwrap_or(0);
                let point = self.coordinates.vector(&self.candidates[best]);
                let value = self.speeds[best];
                self.update();
                let replaced = self
                    .incumbent
                    .as_mut()
                    .is_none_or(|incumbent| incumbent.challenge(&point, value));
                if replaced {
                    self.end_generation(&mut events);
                } else {
                    self.phase = Phase::Reevaluate;
                }
            }
            Phase::Reevaluate => {
                if let Some(incumbent) = self.incumbent.as_mut() {
                    incumbent.reevaluated(speed);
                }
                self.end_generation(&mut events);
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
        self.generation
    }
}
