//! Powell's direction-set method (Numerical Recipes `powell`) as an ask/tell state machine.
//!
//! [`Powell::next`] gives the next point to evaluate; [`Powell::tell`] reports the value there and
//! returns the [`PowellEvent`]s that evaluation produced, for the records. Each line minimisation is
//! a [`LineSearch`]. One iteration is exactly NR's:
//!
//! 1. From `p_0` (value `f_p`), minimise along each direction `u_i` of the set in turn, reaching
//!    `p_N` (value `f_N`); remember the direction of largest decrease `i_big` and that decrease `Δ`.
//! 2. Stop if `2 (f_p - f_N) <= ftol (|f_p| + |f_N|) + ftol_abs` (converged), or if this was
//!    iteration `max_iterations` (not converged).
//! 3. Evaluate the extrapolated point `p_E = 2 p_N - p_0` (value `f_E`); the next iteration's `p_0`
//!    is `p_N`.
//! 4. If `f_E < f_p` and `2 (f_p - 2 f_N + f_E) (f_p - f_N - Δ)^2 - Δ (f_p - f_E)^2 < 0`, minimise
//!    along `p_N - p_0`; then `u_ibig` is replaced by the last direction `u_N` and `u_N` by the
//!    displacement of that line minimisation (NR's `xit *= xmin`: the new direction is not
//!    normalised). Otherwise the set is unchanged.
//!
//! Deviations from NR, all documented where they act:
//! - Lengths given to the line searches ([`PowellConfig::line`]: step, tolerance) are Euclidean
//!   lengths in parameter space: along direction `u` the line parameter uses `step / |u|` and
//!   `tolerance / |u|`. The tolerance is absolute (NR: relative to `|x|`).
//! - Lines are bounded by [`Bound`]s (energies stay in their interval, a phase line spans at most
//!   2 pi); `p_E` is clamped into interval bounds before it is evaluated.
//! - A known value is never evaluated again (NR's `linmin` re-evaluates its start point).
//! - If no line decreased the value there is no "direction of largest decrease" and nothing is
//!   replaced; if `p_N = p_0` the extrapolation is skipped (it would evaluate `p_N` again); if the
//!   line along `p_N - p_0` does not move, `p_N - p_0` itself joins the set (NR would insert a zero
//!   vector).
//! - Re-evaluation (paper Section V.C, [`Reevaluation`]): when a line minimisation ends where it
//!   started, the current point is evaluated again and its value becomes the mean of its last `k`
//!   evaluations.
//! - [`Goal::Maximise`] negates every told value internally; everything reported (values, events)
//!   is in the caller's sense.

mod config;
mod events;
mod steps;

pub use config::{Goal, PowellConfig, PowellError, PowellTellError, Reevaluation};
pub use events::{Evaluation, PowellEvent, Stage};

use super::bounds::Bound;
use super::line::LineSearch;
use config::check;
use serde::{Deserialize, Serialize};

/// What Powell's method wants next.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum PowellAsk {
    /// Evaluate the function at this point and [`Powell::tell`] the value.
    Evaluate(Vec<f64>),
    /// The method has stopped.
    Done {
        /// The best point.
        point: Vec<f64>,
        /// Its value (the mean of its latest evaluations with re-evaluation).
        value: f64,
        /// False when it stopped at `max_iterations`.
        converged: bool,
        /// Iterations started.
        iterations: usize,
        /// Function evaluations told.
        evaluations: usize,
    },
}

/// Where the state machine is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Phase {
    /// Waiting for the value of the start point.
    Start,
    /// Minimising along `direction`; `line` as in [`Stage::Line`].
    Line {
        line: usize,
        direction: Vec<f64>,
        search: LineSearch,
    },
    /// Waiting for a re-evaluation of the current point after line `line` ended at `t` (0) with
    /// `evaluations` evaluations.
    Reevaluate {
        line: usize,
        direction: Vec<f64>,
        t: f64,
        evaluations: usize,
        converged: bool,
    },
    /// Waiting for the value at `2 p_N - p_0`; `direction` is `p_N - p_0`.
    Extrapolate { direction: Vec<f64> },
    /// Stopped.
    Finished { converged: bool },
}

/// Powell's direction-set method. See the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Powell {
    config: PowellConfig,
    bounds: Vec<Bound>,
    /// The direction set, one vector per entry (NR's columns of `xi`).
    directions: Vec<Vec<f64>>,
    /// The current point `p`.
    point: Vec<f64>,
    /// Its minimised value `fret` (NaN before the start value is told).
    value: f64,
    /// Minimised values of the latest evaluations of `point` (at most the re-evaluation window).
    history: Vec<f64>,
    /// Iteration number, from 1 (0 while waiting for the start value).
    iteration: usize,
    /// `p_0`: NR's `pt`.
    iteration_start: Vec<f64>,
    /// `f_p`: the value at the start of the iteration.
    f_iteration_start: f64,
    /// The value before the current line (NR's `fptt` in the line loop).
    f_line_start: f64,
    /// `Δ` and `i_big`: the largest decrease of a line in this iteration, and its direction.
    largest_decrease: f64,
    largest_line: Option<usize>,
    /// The minimised value at `p_E`, once told.
    f_extrapolated: Option<f64>,
    /// Evaluations told.
    evaluations: usize,
    phase: Phase,
    /// The current question.
    ask: PowellAsk,
}

impl Powell {
    /// Starts from `start` with unit vectors as directions and no bounds.
    pub fn new(start: Vec<f64>, config: PowellConfig) -> Result<Powell, PowellError> {
        let bounds = vec![Bound::Free; start.len()];
        Powell::bounded(start, bounds, config)
    }

    /// Starts from `start` with unit vectors as directions; coordinate `j` obeys `bounds[j]`.
    pub fn bounded(
        start: Vec<f64>,
        bounds: Vec<Bound>,
        config: PowellConfig,
    ) -> Result<Powell, PowellError> {
        check(&start, &bounds, &config)?;
        let n = start.len();
        let directions = (0..n)
            .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        Ok(Powell {
            config,
            bounds,
            directions,
            iteration_start: start.clone(),
            ask: PowellAsk::Evaluate(start.clone()),
            point: start,
            value: f64::NAN,
            history: Vec::new(),
            iteration: 0,
            f_iteration_start: f64::NAN,
            f_line_start: f64::NAN,
            largest_decrease: 0.0,
            largest_line: None,
            f_extrapolated: None,
            evaluations: 0,
            phase: Phase::Start,
        })
    }

    /// The next question: a point to evaluate, or the result.
    pub fn next(&self) -> PowellAsk {
        self.ask.clone()
    }

    /// Reports the value at the point [`next`](Self::next) asked for; returns what happened.
    pub fn tell(&mut self, value: f64) -> Result<Vec<PowellEvent>, PowellTellError> {
        if !value.is_finite() {
            return Err(PowellTellError::NotFinite(value));
        }
        let mut events = Vec::new();
        self.on_value(self.config.goal.sign() * value, &mut events)?;
        Ok(events)
    }

    /// The current best point `p`.
    pub fn point(&self) -> &[f64] {
        &self.point
    }

    /// The value of [`point`](Self::point) in the caller's sense, once it has been evaluated.
    pub fn value(&self) -> Option<f64> {
        (!self.value.is_nan()).then(|| self.reported(self.value))
    }

    /// The latest evaluations of the current point, oldest first, in the caller's sense (more than
    /// one only after re-evaluations).
    pub fn value_history(&self) -> Vec<f64> {
        self.history.iter().map(|&f| self.reported(f)).collect()
    }

    /// The iteration under way, from 1 (0 before the start value is told).
    pub fn iteration(&self) -> usize {
        self.iteration
    }

    /// What the method is doing now.
    pub fn stage(&self) -> Stage {
        match &self.phase {
            Phase::Start => Stage::Start,
            Phase::Line { line, .. } => Stage::Line(*line),
            Phase::Reevaluate { line, .. } => Stage::Reevaluation(*line),
            Phase::Extrapolate { .. } => Stage::Extrapolation,
            Phase::Finished { .. } => Stage::Finished,
        }
    }

    /// The index of the line under way, if a line minimisation (or its re-evaluation) is under way;
    /// the dimension `n` means the line along `p_N - p_0`.
    pub fn line(&self) -> Option<usize> {
        match self.stage() {
            Stage::Line(i) | Stage::Reevaluation(i) => Some(i),
            _ => None,
        }
    }

    /// The direction set, one vector per direction, in NR's order.
    pub fn directions(&self) -> &[Vec<f64>] {
        &self.directions
    }

    /// The bounds of the coordinates.
    pub fn bounds(&self) -> &[Bound] {
        &self.bounds
    }

    /// The settings.
    pub fn config(&self) -> &PowellConfig {
        &self.config
    }

    /// Evaluations told so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Whether the method has stopped.
    pub fn is_finished(&self) -> bool {
        matches!(self.phase, Phase::Finished { .. })
    }

    /// A minimised value in the caller's sense.
    fn reported(&self, f: f64) -> f64 {
        self.config.goal.sign() * f
    }
}
