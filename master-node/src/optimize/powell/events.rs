//! What Powell's method reports: its stages and the record of every evaluation and iteration.

use serde::{Deserialize, Serialize};

/// What Powell's method is doing. Line indices count the direction set from 0; the index `n` (the
/// dimension) is the line along `p_N - p_0` that decides a direction replacement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Stage {
    /// Evaluating the start point.
    Start,
    /// Minimising along line `i`.
    Line(usize),
    /// Re-evaluating the current point after line `i` did not move it.
    Reevaluation(usize),
    /// Evaluating the extrapolated point `2 p_N - p_0`.
    Extrapolation,
    /// Stopped.
    Finished,
}

/// One evaluation, as told.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Number of the evaluation, from 1.
    pub index: usize,
    /// The iteration it belongs to (0 for the start point).
    pub iteration: usize,
    /// Why it was asked for.
    pub stage: Stage,
    /// The point evaluated.
    pub point: Vec<f64>,
    /// The value told (caller's sense).
    pub value: f64,
}

/// A record of what an evaluation caused, in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum PowellEvent {
    /// A value was told.
    Evaluated(Evaluation),
    /// A line minimisation ended (after its re-evaluation, if any).
    LineEnd {
        /// The iteration.
        iteration: usize,
        /// The line (index `n` for the line along `p_N - p_0`).
        line: usize,
        /// Whether the current point moved.
        moved: bool,
        /// Evaluations the line search took (a re-evaluation not counted).
        evaluations: usize,
        /// False when the line search ran out of evaluations.
        converged: bool,
        /// The current point afterwards.
        point: Vec<f64>,
        /// Its value afterwards (caller's sense; a mean after re-evaluation).
        value: f64,
    },
    /// An iteration ended: the direction set is final for it.
    IterationEnd {
        /// The iteration.
        iteration: usize,
        /// `f_p`: the value at its start (caller's sense).
        value_start: f64,
        /// `f_N`: the value after its N line minimisations (caller's sense).
        value_end: f64,
        /// `f_E`: the value at `2 p_N - p_0`, if it was evaluated (caller's sense).
        extrapolated: Option<f64>,
        /// The direction `i_big` that was replaced (by the last direction, which in turn became
        /// the new direction), or `None` when the set was kept.
        replaced: Option<usize>,
        /// The direction set for the next iteration.
        directions: Vec<Vec<f64>>,
    },
    /// The method stopped.
    Finished {
        /// Whether the convergence test passed (otherwise `max_iterations` was reached).
        converged: bool,
        /// Iterations started.
        iterations: usize,
        /// The best point.
        point: Vec<f64>,
        /// Its value (caller's sense).
        value: f64,
    },
}
