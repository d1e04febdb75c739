//! The fitness of a gait: the root module's speed, estimated period by period (paper Section V.C).
//!
//! From the tick a gait is set, [`FitnessEstimator::push`] takes the root's ground-plane position
//! every tick. Each full CPG period (200 ticks of 10 ms = 2 s) gives one speed estimate: the
//! distance between the period's start and end points divided by the period, so going straight
//! pays and wandering does not. The fitness is accepted as soon as the latest three estimates
//! differ by less than 0.02 m/s (max - min < 0.02); it is their mean. So a gait needs at least
//! three periods (6 s); the paper reports about five (10 s) typically.
//!
//! Choices:
//! - **No transition period is skipped by default** (`transition_periods = 0`): the stability test
//!   already rejects a window that contains the transition to the new gait, since its speed differs,
//!   and a gait that settles at once is accepted after three periods as the paper describes.
//!   Estimates of skipped periods are still recorded.
//! - **Never-settling gaits**: after `max_periods` (default 10, 20 s) estimates the mean of the
//!   latest three is accepted with `settled: false`, so one evaluation never takes more than 20 s.
//! - After acceptance the estimator ignores further positions; start a new one for the next gait.

use protocol::units::{TICK, TICKS_PER_PERIOD};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Settings of the fitness estimator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitnessConfig {
    /// Ticks per estimate (one CPG period: 200).
    pub ticks_per_period: u64,
    /// Tick length, s (0.01).
    pub tick: f64,
    /// How many latest estimates must agree (3).
    pub window: usize,
    /// The estimates agree when max - min is below this, m/s (0.02).
    pub tolerance: f64,
    /// Estimates of the first periods after the gait change that are not used (0).
    pub transition_periods: usize,
    /// After this many periods the fitness is accepted unsettled (10).
    pub max_periods: usize,
}

impl Default for FitnessConfig {
    /// The paper's settings (see the [module docs](self)).
    fn default() -> FitnessConfig {
        FitnessConfig {
            ticks_per_period: TICKS_PER_PERIOD,
            tick: TICK,
            window: 3,
            tolerance: 0.02,
            transition_periods: 0,
            max_periods: 10,
        }
    }
}

impl FitnessConfig {
    /// Length of one estimation period, s.
    pub fn period(&self) -> f64 {
        self.ticks_per_period as f64 * self.tick
    }
}

/// An accepted fitness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Mean of the latest `window` speed estimates, m/s.
    pub fitness: f64,
    /// Periods observed.
    pub periods: usize,
    /// Whether the latest estimates agreed (false: accepted at `max_periods`).
    pub settled: bool,
    /// Every period's speed estimate, oldest first, m/s (skipped transition periods included).
    pub estimates: Vec<f64>,
}

/// Why a fitness estimator could not be set up.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FitnessConfigError {
    /// `ticks_per_period` is 0 or `tick` is not a positive finite number.
    #[error("a period of {ticks} ticks of {tick} s is not a positive duration")]
    Period {
        /// Ticks per period.
        ticks: u64,
        /// Tick length, s.
        tick: f64,
    },
    /// `window` is 0.
    #[error("the window must hold at least one estimate")]
    EmptyWindow,
    /// `tolerance` is not a positive finite number.
    #[error("the tolerance {0} m/s must be a positive finite number")]
    Tolerance(f64),
    /// `max_periods` leaves no room for a full window after the transition.
    #[error("max_periods {max} is less than transition_periods + window = {needed}")]
    MaxPeriods {
        /// `max_periods`.
        max: usize,
        /// `transition_periods + window`.
        needed: usize,
    },
}

/// Why a position could not be pushed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PushError {
    /// A coordinate is NaN or infinite.
    #[error("the position ({x}, {y}) m is not finite")]
    NotFinite {
        /// x, m.
        x: f64,
        /// y, m.
        y: f64,
    },
}

/// Estimates one gait's fitness from the root's positions. See the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitnessEstimator {
    config: FitnessConfig,
    /// Where the current period started, m.
    period_start: Option<[f64; 2]>,
    /// Ticks since the period started.
    ticks: u64,
    /// Speed estimates so far, m/s.
    estimates: Vec<f64>,
    /// The accepted fitness, once there is one.
    accepted: Option<Estimate>,
}

impl FitnessEstimator {
    /// An estimator waiting for the first position of a new gait.
    pub fn new(config: FitnessConfig) -> Result<FitnessEstimator, FitnessConfigError> {
        if config.ticks_per_period == 0 || !(config.tick.is_finite() && config.tick > 0.0) {
            return Err(FitnessConfigError::Period {
                ticks: config.ticks_per_period,
                tick: config.tick,
            });
        }
        if config.window == 0 {
            return Err(FitnessConfigError::EmptyWindow);
        }
        if !(config.tolerance.is_finite() && config.tolerance > 0.0) {
            return Err(FitnessConfigError::Tolerance(config.tolerance));
        }
        let needed = config.transition_periods + config.window;
        if config.max_periods < needed {
            return Err(FitnessConfigError::MaxPeriods {
                max: config.max_periods,
                needed,
            });
        }
        Ok(FitnessEstimator {
            config,
            period_start: None,
            ticks: 0,
            estimates: Vec::new(),
            accepted: None,
        })
    }

    /// Takes the root's ground-plane position `(x, y)`, m, of the next tick (the first call is the
    /// tick the gait was set). Returns the fitness on the tick it is accepted, `None` otherwise
    /// (and on every call after acceptance).
    pub fn push(&mut self, x: f64, y: f64) -> Result<Option<Estimate>, PushError> {
        if !(x.is_finite() && y.is_finite()) {
            return Err(PushError::NotFinite { x, y });
        }
        if self.accepted.is_some() {
            return Ok(None);
        }
        let Some([x0, y0]) = self.period_start else {
            self.period_start = Some([x, y]);
            return Ok(None);
        };
        self.ticks += 1;
        if self.ticks < self.config.ticks_per_period {
            return Ok(None);
        }
        let speed = (x - x0).hypot(y - y0) / self.config.period();
        self.estimates.push(speed);
        self.period_start = Some([x, y]);
        self.ticks = 0;
        self.accepted = self.judge();
        Ok(self.accepted.clone())
    }

    /// The accepted fitness, if any.
    pub fn estimate(&self) -> Option<&Estimate> {
        self.accepted.as_ref()
    }

    /// The speed estimates so far, m/s.
    pub fn estimates(&self) -> &[f64] {
        &self.estimates
    }

    /// The settings.
    pub fn config(&self) -> &FitnessConfig {
        &self.config
    }

    /// Accepts the fitness when the latest window agrees, or when the period bound is reached.
    fn judge(&self) -> Option<Estimate> {
        let usable = self.estimates.get(self.config.transition_periods..)?;
        let window = usable.get(usable.len().checked_sub(self.config.window)?..)?;
        let max = window.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = window.iter().copied().fold(f64::INFINITY, f64::min);
        let settled = max - min < self.config.tolerance;
        if !settled && self.estimates.len() < self.config.max_periods {
            return None;
        }
        Some(Estimate {
            fitness: window.iter().sum::<f64>() / window.len() as f64,
            periods: self.estimates.len(),
            settled,
            estimates: self.estimates.clone(),
        })
    }
}
