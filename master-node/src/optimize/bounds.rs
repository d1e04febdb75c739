//! Per-dimension bounds of an optimisation vector, and the interval they allow along a line.

use super::line::Interval;
use serde::{Deserialize, Serialize};

/// What values one coordinate of the optimisation vector may take.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Bound {
    /// Any value.
    Free,
    /// A closed interval `[lo, hi]`: line searches never leave it (an energy: `[1e-3, pi/4]`
    /// rad^2).
    Interval {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// A periodic coordinate (a phase, rad): any value is allowed, but one line search moves the
    /// coordinate by at most `span / 2` either way, so a line spans at most `span` (2 pi for a
    /// phase: the largest interval that can hold a distinct minimum).
    Periodic {
        /// Largest extent of one line in this coordinate.
        span: f64,
    },
}

impl Bound {
    /// Whether the bound is well formed: ends not NaN and `lo <= hi`, span positive.
    pub fn is_valid(&self) -> bool {
        match *self {
            Bound::Free => true,
            Bound::Interval { lo, hi } => !lo.is_nan() && !hi.is_nan() && lo <= hi,
            Bound::Periodic { span } => span > 0.0,
        }
    }

    /// Whether `x` satisfies the bound.
    pub fn contains(&self, x: f64) -> bool {
        match *self {
            Bound::Interval { lo, hi } => lo <= x && x <= hi,
            Bound::Free | Bound::Periodic { .. } => x.is_finite(),
        }
    }

    /// `x` moved into the bound (only intervals move anything).
    pub fn clamp(&self, x: f64) -> f64 {
        match *self {
            Bound::Interval { lo, hi } => x.max(lo).min(hi),
            Bound::Free | Bound::Periodic { .. } => x,
        }
    }
}

/// The interval of `t` for which `point + t * direction` satisfies every bound, or `None` when no
/// bound limits the line. `point` must satisfy the bounds; the interval then contains 0.
pub fn line_interval(point: &[f64], direction: &[f64], bounds: &[Bound]) -> Option<Interval> {
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    for ((&p, &d), bound) in point.iter().zip(direction).zip(bounds) {
        if d == 0.0 {
            continue;
        }
        match *bound {
            Bound::Free => {}
            Bound::Interval { lo: a, hi: b } => {
                let (t1, t2) = ((a - p) / d, (b - p) / d);
                lo = lo.max(t1.min(t2));
                hi = hi.min(t1.max(t2));
            }
            Bound::Periodic { span } => {
                let half = 0.5 * span / d.abs();
                lo = lo.max(-half);
                hi = hi.min(half);
            }
        }
    }
    if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
        return None;
    }
    // Rounding must not exclude the start of the line.
    Some(Interval {
        lo: lo.min(0.0),
        hi: hi.max(0.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_through_an_energy_and_a_phase_is_limited_by_the_tighter_of_the_two() {
        let bounds = [
            Bound::Interval { lo: 0.0, hi: 1.0 },
            Bound::Periodic {
                span: std::f64::consts::TAU,
            },
        ];
        let line = line_interval(&[0.5, 3.0], &[1.0, 0.5], &bounds);
        assert_eq!(line, Some(Interval { lo: -0.5, hi: 0.5 }));
        let line = line_interval(&[0.5, 3.0], &[0.0, 2.0], &bounds);
        let half = std::f64::consts::PI / 2.0;
        assert_eq!(
            line,
            Some(Interval {
                lo: -half,
                hi: half
            })
        );
    }

    #[test]
    fn a_free_line_has_no_interval() {
        assert_eq!(line_interval(&[1.0], &[1.0], &[Bound::Free]), None);
    }
}
