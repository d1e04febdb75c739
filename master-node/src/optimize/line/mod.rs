//! Brent line minimisation with bracketing, as an ask/tell state machine.
//!
//! A [`LineSearch`] minimises a function of one real variable `x` (the "line parameter") that the
//! caller evaluates: [`LineSearch::next`] says which `x` to evaluate next, or that the search is
//! done; [`LineSearch::tell`] reports the value measured there. The algorithm is Numerical Recipes'
//! `mnbrak` (bracketing: golden-ratio steps and parabolic extrapolation, GOLD = 1.618034, GLIMIT =
//! 100) followed by `brent` (golden section, CGOLD = 0.381966, combined with parabolic
//! interpolation), with three documented changes:
//!
//! - **Bounds.** With an [`Interval`], every trial point lies in `[lo, hi]`: the bracketing steps
//!   are clamped to the interval. When the function still decreases at the edge, the bracket is
//!   `[b, edge]` with the edge as best point, and `brent` converges onto the edge (a minimum on the
//!   boundary is found). A phase line spans at most 2 pi, an energy line stays in `(0, pi/4]`.
//! - **Absolute tolerance.** `tolerance` is absolute in `x`: `brent` stops when the best point is
//!   within `tolerance` of both ends of the bracket, so for a unimodal function
//!   `|x_min - x*| <= tolerance` (NR's `tol` is relative to `|x|`). Internally NR's `tol1` is
//!   `tolerance / 2 + 1e-10 |x|`; the small relative term only makes a tolerance below the float
//!   resolution terminate.
//! - **No repeated evaluations.** A known value at the origin (Powell always knows it) is used
//!   instead of evaluating it again, and `brent` starts from the value `mnbrak` found for the
//!   bracket's middle point (NR evaluates both once more). Each question therefore costs one new
//!   evaluation, which matters when one evaluation is ten seconds of a walking robot.
//!
//! **Evaluation bound.** A search never asks for more than [`LineConfig::max_evaluations`] values;
//! if it runs out it is done with the best point seen and `converged: false` (this also stops a
//! search along an unbounded line on which the function decreases forever). Within that cap:
//! bracketing a line of width `W` from step `s` takes at most about `3 + log(W / s) / log(1.618)`
//! evaluations (each extrapolation multiplies the step by at least 1.618, and a bounded line ends
//! at its edge); `brent` then needs about `log(W / tolerance) / log(1.618)` evaluations when its
//! parabolic steps fail (pure golden section: a kink, a minimum on the boundary), fewer when they
//! succeed, and Brent's safeguards keep its worst case within a small multiple of that. Measured: 7-8 evaluations for a
//! sinusoidal phase line (W = 2 pi, s = 1 rad, tolerance 0.1 rad; the paper reports fewer than 10),
//! 8 for a parabola to 1e-6, 12 for a minimum on a bound to 1e-4, 31 for `|x - 1.3| + 0.1 x^2` to
//! 1e-6.
//!
//! The state is the list of values told so far; the next question is found by running the
//! deterministic algorithm over them again (`algorithm.rs` holds the transcription). That keeps the
//! algorithm a straight transcription of NR and makes the state trivially serialisable; a re-run
//! costs at most `max_evaluations` steps.

mod algorithm;

use algorithm::{Oracle, Stop};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A closed interval `[lo, hi]` of the line parameter. Either end may be infinite.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// The whole real line.
    pub const UNBOUNDED: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// `x` moved into the interval.
    pub fn clamp(&self, x: f64) -> f64 {
        x.max(self.lo).min(self.hi)
    }

    /// Whether `x` lies in the interval.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
}

/// Settings of one line search. All lengths are in units of the line parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineConfig {
    /// First trial step from the origin (NR's `mnbrak` starts with 1). If it leaves the bounds it is
    /// clamped; if the origin sits on that bound the step is taken the other way.
    pub initial_step: f64,
    /// Absolute tolerance on the minimiser: the search ends when the best point is within
    /// `tolerance` of both ends of the bracket. The paper uses 0.1 rad.
    pub tolerance: f64,
    /// Most evaluations one search asks for (a known origin value is not counted).
    pub max_evaluations: usize,
}

impl Default for LineConfig {
    /// Step 1, tolerance 1e-6, at most 100 evaluations (NR's ITMAX for `brent`).
    fn default() -> LineConfig {
        LineConfig {
            initial_step: 1.0,
            tolerance: 1e-6,
            max_evaluations: 100,
        }
    }
}

/// The result of a finished line search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineMinimum {
    /// The best point found (it is the origin when nothing was better).
    pub x_min: f64,
    /// The value told at `x_min` (or the origin's known value).
    pub f_min: f64,
    /// Evaluations this search asked for.
    pub evaluations: usize,
    /// False when the search ran out of evaluations before meeting the tolerance.
    pub converged: bool,
}

/// What a line search wants next.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum LineAsk {
    /// Evaluate the function at this `x` and [`LineSearch::tell`] the value.
    Evaluate(f64),
    /// The search is over.
    Done(LineMinimum),
}

/// Why a line search could not be set up.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LineSearchError {
    /// The origin is NaN or infinite.
    #[error("the origin {0} is not a finite number")]
    NonFiniteOrigin(f64),
    /// The known origin value is NaN or infinite.
    #[error("the value {0} at the origin is not a finite number")]
    NonFiniteOriginValue(f64),
    /// The initial step is zero, NaN or infinite.
    #[error("the initial step {0} must be a finite non-zero number")]
    InvalidStep(f64),
    /// The tolerance is not a positive finite number.
    #[error("the tolerance {0} must be a positive finite number")]
    InvalidTolerance(f64),
    /// `max_evaluations` is zero.
    #[error("max_evaluations must be at least 1")]
    NoEvaluations,
    /// `lo > hi`, or an end is NaN.
    #[error("the bounds [{lo}, {hi}] are not an interval")]
    InvalidBounds {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// The origin lies outside the bounds.
    #[error("the origin {origin} lies outside the bounds [{lo}, {hi}]")]
    OriginOutsideBounds {
        /// The origin.
        origin: f64,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

/// Why a value could not be told to a line search.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LineTellError {
    /// The search is done and asked for nothing.
    #[error("the line search is finished and asked for no value")]
    Finished,
    /// The value is NaN or infinite.
    #[error("the value {0} is not a finite number")]
    NotFinite(f64),
}

/// A Brent line search with bracketing, driven by ask/tell. See the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineSearch {
    origin: f64,
    origin_value: Option<f64>,
    bounds: Interval,
    config: LineConfig,
    /// Values told so far, in order.
    values: Vec<f64>,
    /// The current question (kept so that `next` is cheap).
    ask: LineAsk,
}

impl LineSearch {
    /// A search starting at `origin`, whose value it will ask for first. `bounds: None` leaves the
    /// line unbounded.
    pub fn new(
        origin: f64,
        config: LineConfig,
        bounds: Option<Interval>,
    ) -> Result<LineSearch, LineSearchError> {
        LineSearch::build(origin, None, config, bounds)
    }

    /// A search starting at `origin` where the function value `f_origin` is already known.
    pub fn with_origin_value(
        origin: f64,
        f_origin: f64,
        config: LineConfig,
        bounds: Option<Interval>,
    ) -> Result<LineSearch, LineSearchError> {
        if !f_origin.is_finite() {
            return Err(LineSearchError::NonFiniteOriginValue(f_origin));
        }
        LineSearch::build(origin, Some(f_origin), config, bounds)
    }

    fn build(
        origin: f64,
        origin_value: Option<f64>,
        config: LineConfig,
        bounds: Option<Interval>,
    ) -> Result<LineSearch, LineSearchError> {
        if !origin.is_finite() {
            return Err(LineSearchError::NonFiniteOrigin(origin));
        }
        if !(config.initial_step.is_finite() && config.initial_step != 0.0) {
            return Err(LineSearchError::InvalidStep(config.initial_step));
        }
        if !(config.tolerance.is_finite() && config.tolerance > 0.0) {
            return Err(LineSearchError::InvalidTolerance(config.tolerance));
        }
        if config.max_evaluations == 0 {
            return Err(LineSearchError::NoEvaluations);
        }
        let bounds = bounds.unwrap_or(Interval::UNBOUNDED);
        let Interval { lo, hi } = bounds;
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return Err(LineSearchError::InvalidBounds { lo, hi });
        }
        if !bounds.contains(origin) {
            return Err(LineSearchError::OriginOutsideBounds { origin, lo, hi });
        }
        let mut search = LineSearch {
            origin,
            origin_value,
            bounds,
            config,
            values: Vec::new(),
            ask: LineAsk::Evaluate(origin),
        };
        search.ask = search.replay();
        Ok(search)
    }

    /// The next question: a point to evaluate, or the result.
    pub fn next(&self) -> LineAsk {
        self.ask
    }

    /// Reports the value at the point [`next`](Self::next) asked for.
    pub fn tell(&mut self, f: f64) -> Result<(), LineTellError> {
        if matches!(self.ask, LineAsk::Done(_)) {
            return Err(LineTellError::Finished);
        }
        if !f.is_finite() {
            return Err(LineTellError::NotFinite(f));
        }
        self.values.push(f);
        self.ask = self.replay();
        Ok(())
    }

    /// The start of the line.
    pub fn origin(&self) -> f64 {
        self.origin
    }

    /// The interval the search stays in (infinite ends when unbounded).
    pub fn bounds(&self) -> Interval {
        self.bounds
    }

    /// Evaluations asked for and told so far.
    pub fn evaluations(&self) -> usize {
        self.values.len()
    }

    /// Runs the algorithm over the values told so far and returns the next question.
    fn replay(&self) -> LineAsk {
        let mut oracle = Oracle::new(&self.values, self.config.max_evaluations);
        let problem = algorithm::Problem {
            origin: self.origin,
            origin_value: self.origin_value,
            bounds: self.bounds,
            step: self.config.initial_step,
            tolerance: self.config.tolerance,
        };
        match algorithm::minimise(&problem, &mut oracle) {
            Ok((x_min, f_min)) => LineAsk::Done(LineMinimum {
                x_min,
                f_min,
                evaluations: self.values.len(),
                converged: true,
            }),
            Err(Stop::Ask(x)) => LineAsk::Evaluate(x),
            Err(Stop::Exhausted) => {
                let (x_min, f_min) = oracle.best().unwrap_or((self.origin, f64::INFINITY));
                LineAsk::Done(LineMinimum {
                    x_min,
                    f_min,
                    evaluations: self.values.len(),
                    converged: false,
                })
            }
        }
    }
}
