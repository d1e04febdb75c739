//! The coordinates stochastic learners search in: every coordinate of the optimiser's vector
//! divided by its scale, so that one step size fits energies and phases alike.
//!
//! - An energy (an interval `[lo, hi]`, rad^2) has the interval's width as scale; a scaled point
//!   is repaired by clamping it into the interval.
//! - A phase (periodic, rad) has half its span (pi) as scale; it is never clamped, and wrapped
//!   into `[0, span)` only when the point is decoded into a gait, so that a distribution's mean
//!   may move across 2 pi freely.

use crate::optimize::bounds::Bound;
use serde::{Deserialize, Serialize};

/// The scale of every coordinate and its bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coordinates {
    bounds: Vec<Bound>,
    scales: Vec<f64>,
}

impl Coordinates {
    /// The coordinates of vectors obeying `bounds`.
    pub fn new(bounds: Vec<Bound>) -> Coordinates {
        let scales = bounds
            .iter()
            .map(|b| match *b {
                Bound::Interval { lo, hi } if hi > lo => hi - lo,
                Bound::Periodic { span } => span / 2.0,
                Bound::Interval { .. } | Bound::Free => 1.0,
            })
            .collect();
        Coordinates { bounds, scales }
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.scales.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.scales.is_empty()
    }

    /// The scaled point of the vector `x`.
    pub fn scaled(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(&self.scales).map(|(x, s)| x / s).collect()
    }

    /// The scaled point `y` with every interval coordinate clamped into its interval.
    pub fn repaired(&self, y: &[f64]) -> Vec<f64> {
        y.iter()
            .zip(&self.scales)
            .zip(&self.bounds)
            .map(|((y, s), b)| match b {
                Bound::Interval { .. } => b.clamp(y * s) / s,
                Bound::Free | Bound::Periodic { .. } => *y,
            })
            .collect()
    }

    /// The optimiser's vector of the scaled point `y`: clamped, phases wrapped into their span.
    pub fn vector(&self, y: &[f64]) -> Vec<f64> {
        y.iter()
            .zip(&self.scales)
            .zip(&self.bounds)
            .map(|((y, s), b)| match *b {
                Bound::Periodic { span } => (y * s).rem_euclid(span),
                Bound::Interval { .. } | Bound::Free => b.clamp(y * s),
            })
            .collect()
    }
}

/// The seeded random numbers of one generation or iteration: the same `(seed, round)` always
/// gives the same numbers, so a learner's state needs no generator to be checkpointed.
pub fn round_rng(seed: u64, round: usize) -> rand_chacha::ChaCha8Rng {
    use rand::SeedableRng;
    let mixed = seed ^ (round as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    rand_chacha::ChaCha8Rng::seed_from_u64(mixed)
}

/// A standard normal number (Box-Muller).
pub fn normal(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    use rand::RngExt;
    // 1 - u is in (0, 1]: its logarithm is finite.
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
