//! Settings of Powell's method, their validation, and its errors.

use crate::optimize::bounds::Bound;
use crate::optimize::line::{LineConfig, LineSearch, LineSearchError};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Whether the caller wants the smallest or the largest value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Goal {
    /// Find the smallest value.
    #[default]
    Minimise,
    /// Find the largest value (e.g. a speed): the values are negated and minimised.
    Maximise,
}

impl Goal {
    /// The sign that turns a told value into the minimised one.
    pub(crate) fn sign(self) -> f64 {
        match self {
            Goal::Minimise => 1.0,
            Goal::Maximise => -1.0,
        }
    }
}

/// What to do when a line minimisation does not move the current point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Reevaluation {
    /// Nothing (NR).
    Off,
    /// Evaluate the point again; its value becomes the mean of its last `window` evaluations (the
    /// paper uses 4). The point's evaluations are forgotten when it moves.
    Mean {
        /// `k`: how many of the latest evaluations are averaged, at least 1.
        window: usize,
    },
}

/// Settings of Powell's method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PowellConfig {
    /// Line searches: step and tolerance as Euclidean lengths in parameter space, and the
    /// evaluation budget of one line.
    pub line: LineConfig,
    /// Relative convergence tolerance on the value (NR `ftol`).
    pub ftol: f64,
    /// Absolute term of the convergence test, in value units (NR `TINY`, 1e-25).
    pub ftol_abs: f64,
    /// Iterations (of N line minimisations each) before giving up (NR `ITMAX`, 200).
    pub max_iterations: usize,
    /// Re-evaluation of a point a line did not move.
    pub reevaluation: Reevaluation,
    /// Minimise or maximise.
    pub goal: Goal,
}

impl Default for PowellConfig {
    /// NR's settings: line step 1, tolerance 1e-8, ftol 1e-10, 200 iterations, no re-evaluation,
    /// minimising.
    fn default() -> PowellConfig {
        PowellConfig {
            line: LineConfig {
                initial_step: 1.0,
                tolerance: 1e-8,
                max_evaluations: 100,
            },
            ftol: 1e-10,
            ftol_abs: 1e-25,
            max_iterations: 200,
            reevaluation: Reevaluation::Off,
            goal: Goal::Minimise,
        }
    }
}

/// Why Powell's method could not be set up.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PowellError {
    /// The start vector is empty.
    #[error("the start point has no coordinates")]
    Empty,
    /// `bounds` does not have one entry per coordinate.
    #[error("{bounds} bounds for {dimensions} coordinates")]
    BoundsLength {
        /// Number of bounds given.
        bounds: usize,
        /// Number of coordinates.
        dimensions: usize,
    },
    /// A bound is malformed.
    #[error("the bound of coordinate {0} is malformed")]
    InvalidBound(usize),
    /// A start coordinate is not finite or violates its bound.
    #[error("start coordinate {index} = {value} is not finite or outside its bound")]
    StartOutsideBounds {
        /// The coordinate.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A line setting is invalid (step, tolerance or evaluation budget).
    #[error("invalid line search settings: {0}")]
    Line(#[from] LineSearchError),
    /// `ftol` or `ftol_abs` is negative or not finite.
    #[error("ftol {ftol} and ftol_abs {ftol_abs} must be finite and not negative")]
    InvalidFtol {
        /// Relative tolerance.
        ftol: f64,
        /// Absolute tolerance.
        ftol_abs: f64,
    },
    /// `max_iterations` is zero.
    #[error("max_iterations must be at least 1")]
    NoIterations,
    /// The re-evaluation window is zero.
    #[error("the re-evaluation window must be at least 1")]
    EmptyWindow,
}

/// Why a value could not be told to Powell's method.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PowellTellError {
    /// The method has stopped and asked for nothing.
    #[error("the optimiser is finished and asked for no value")]
    Finished,
    /// The value is NaN or infinite.
    #[error("the value {0} is not a finite number")]
    NotFinite(f64),
}

/// Checks a start point, its bounds and the settings.
pub(super) fn check(
    start: &[f64],
    bounds: &[Bound],
    config: &PowellConfig,
) -> Result<(), PowellError> {
    if start.is_empty() {
        return Err(PowellError::Empty);
    }
    if bounds.len() != start.len() {
        return Err(PowellError::BoundsLength {
            bounds: bounds.len(),
            dimensions: start.len(),
        });
    }
    if let Some(i) = bounds.iter().position(|b| !b.is_valid()) {
        return Err(PowellError::InvalidBound(i));
    }
    for (index, (&value, bound)) in start.iter().zip(bounds).enumerate() {
        if !value.is_finite() || !bound.contains(value) {
            return Err(PowellError::StartOutsideBounds { index, value });
        }
    }
    // A throwaway line search validates the line settings.
    LineSearch::with_origin_value(0.0, 0.0, config.line, None)?;
    let finite = |x: f64| x.is_finite() && x >= 0.0;
    if !finite(config.ftol) || !finite(config.ftol_abs) {
        return Err(PowellError::InvalidFtol {
            ftol: config.ftol,
            ftol_abs: config.ftol_abs,
        });
    }
    if config.max_iterations == 0 {
        return Err(PowellError::NoIterations);
    }
    if matches!(config.reevaluation, Reevaluation::Mean { window: 0 }) {
        return Err(PowellError::EmptyWindow);
    }
    Ok(())
}
