//! The noise-aware incumbent of a stochastic learner: the point it would walk now, and its value
//! as the mean of its latest `k` evaluations, as Powell's method re-evaluates an optimum a line
//! did not move (paper Section V.C, k = 4).
//!
//! After every generation (CMA-ES) or iteration (SPSA), the best point it evaluated replaces the
//! incumbent if its single evaluation beat the incumbent's mean; otherwise the incumbent is
//! evaluated again. So a lucky measurement is kept only until the next round that finds nothing
//! better, and then averaged down.

use serde::{Deserialize, Serialize};

/// A point and the mean of its latest evaluations (speeds, m/s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Incumbent {
    /// The optimiser's vector.
    pub point: Vec<f64>,
    /// Its latest evaluations, oldest first, at most `window`.
    history: Vec<f64>,
    /// k.
    window: usize,
}

impl Incumbent {
    /// `point`, evaluated once at `value`; its value averages at most `window` (at least 1)
    /// evaluations.
    pub fn new(point: Vec<f64>, value: f64, window: usize) -> Incumbent {
        Incumbent {
            point,
            history: vec![value],
            window: window.max(1),
        }
    }

    /// The mean of its latest evaluations, m/s.
    pub fn value(&self) -> f64 {
        self.history.iter().sum::<f64>() / self.history.len() as f64
    }

    /// Its latest evaluations, oldest first.
    pub fn history(&self) -> &[f64] {
        &self.history
    }

    /// A new incumbent `point` evaluated at `value` (its evaluations start afresh).
    pub fn replace(&mut self, point: Vec<f64>, value: f64) {
        self.point = point;
        self.history = vec![value];
    }

    /// Another evaluation of the incumbent.
    pub fn reevaluated(&mut self, value: f64) {
        self.history.push(value);
        let excess = self.history.len().saturating_sub(self.window);
        self.history.drain(..excess);
    }

    /// After a round whose best evaluation was `value` at `point`: the incumbent is replaced
    /// (true) if that beat its mean, else it wants a re-evaluation (false).
    pub fn challenge(&mut self, point: &[f64], value: f64) -> bool {
        if value > self.value() {
            self.replace(point.to_vec(), value);
            return true;
        }
        false
    }
}
