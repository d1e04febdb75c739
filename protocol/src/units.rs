//! Fixed constants of the CPG and of the bus (paper Table I and Section III).

/// Time constant tau of every oscillator, s. The period is 2 pi tau = 2 s (paper Table I).
pub const TAU: f64 = 1.0 / std::f64::consts::PI;

/// Oscillation period 2 pi tau, s.
pub const PERIOD: f64 = 2.0;

/// alpha: strength of the attraction to the limit cycle, dimensionless (paper Table I).
pub const ALPHA: f64 = 1.0;

/// w_ij: parent-to-child coupling strength, dimensionless (paper Table I).
pub const COUPLING_WEIGHT: f64 = 1.5;

/// Largest allowed E, rad^2 (paper Table I: E in (0, pi/4]).
pub const MAX_ENERGY: f64 = std::f64::consts::FRAC_PI_4;

/// Bus period: modules exchange their state every 10 ms (paper Section III.B), s.
pub const TICK: f64 = 0.01;

/// Ticks per CPG period (2 s / 10 ms).
pub const TICKS_PER_PERIOD: u64 = 200;
