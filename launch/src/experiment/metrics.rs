//! What one run of a sweep measures, from its telemetry rows.
//!
//! Phase convention (docs/model.md "The CPG", `module_node::Oscillator::phase`): theta = atan2(x, v), and a
//! child locked to its parent lags it by phi: theta_parent - theta_child = phi. The phase-lock
//! error of a child at a tick is that difference minus phi, wrapped to (-pi, pi], in rad.

use physics_server::telemetry::TelemetryRow;
use protocol::Robot;
use protocol::units::TICK;
use std::f64::consts::{PI, TAU};

/// `a` wrapped to (-pi, pi], rad.
pub fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w > PI { w - TAU } else { w }
}

/// Accumulates the phase-lock errors of every coupled oscillator, tick by tick.
#[derive(Debug, Clone)]
pub struct PhaseLock {
    /// (child, coupling source, phi) of every oscillating module with a source.
    pairs: Vec<(usize, usize, f64)>,
    /// Per tick: the mean |error| over the children, rad.
    mean: Vec<f64>,
    /// Per tick: the largest |error|, rad.
    worst: Vec<f64>,
}

impl PhaseLock {
    /// A tracker for `robot`'s couplings (the robot file's phi).
    pub fn new(robot: &Robot) -> PhaseLock {
        let pairs = (0..robot.len())
            .filter(|&i| robot.modules[i].has_oscillator())
            .filter_map(|i| Some((i, robot.coupling_source(i)?, robot.modules[i].phase)))
            .collect();
        PhaseLock {
            pairs,
            mean: Vec::new(),
            worst: Vec::new(),
        }
    }

    /// The errors at the tick of `row`, rad, by pair.
    pub fn errors<'a>(&'a self, row: &'a TelemetryRow) -> impl Iterator<Item = f64> + 'a {
        self.pairs.iter().map(|&(c, p, phi)| {
            let theta = |i: usize| row.x[i].atan2(row.v[i]);
            wrap(theta(p) - theta(c) - phi)
        })
    }

    /// Records one tick.
    pub fn push(&mut self, row: &TelemetryRow) {
        let (mut sum, mut worst) = (0.0, 0.0f64);
        for e in self.errors(row) {
            sum += e.abs();
            worst = worst.max(e.abs());
        }
        let n = self.pairs.len().max(1) as f64;
        self.mean.push(sum / n);
        self.worst.push(worst);
    }

    /// Mean |error| over the children and the last `window` s, rad.
    pub fn error(&self, window: f64) -> f64 {
        let n = ((window / TICK).round() as usize).clamp(1, self.mean.len().max(1));
        let tail = &self.mean[self.mean.len().saturating_sub(n)..];
        if tail.is_empty() {
            return f64::NAN;
        }
        tail.iter().sum::<f64>() / tail.len() as f64
    }

    /// Largest |error| over the children and the last `window` s, rad.
    pub fn worst_error(&self, window: f64) -> f64 {
        let n = ((window / TICK).round() as usize).clamp(1, self.worst.len().max(1));
        self.worst[self.worst.len().saturating_sub(n)..]
            .iter()
            .copied()
            .fold(0.0, f64::max)
    }

    /// Time from which every child's |error| stays below `threshold` rad to the end of the run,
    /// s; `None` if the last tick is not below it.
    pub fn lock_time(&self, threshold: f64) -> Option<f64> {
        match self.worst.iter().rposition(|&w| w >= threshold) {
            None => Some(0.0),
            Some(last) if last + 1 < self.worst.len() => Some((last + 1) as f64 * TICK),
            Some(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_keeps_angles_in_the_half_open_interval_around_zero() {
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap(TAU + 0.25) - 0.25).abs() < 1e-12);
    }
}
