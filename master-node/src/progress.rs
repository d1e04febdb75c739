//! One line of progress for a running optimisation: Powell iteration, evaluations, the latest and
//! the best speed, simulated time. The in-process runner makes it from each evaluation; `yamor run`
//! from the last row of `evaluations.csv`, which the master process appends to.

use crate::EvaluationRecord;
use std::fmt;

/// Where an optimisation is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizationProgress {
    /// Powell iteration (0 while the start gait is measured).
    pub iteration: usize,
    /// Fitness evaluations so far.
    pub evaluations: usize,
    /// Fitness of the latest evaluation, m/s.
    pub current: f64,
    /// Best fitness so far, m/s.
    pub best: f64,
    /// Simulated time when the latest evaluation ended, s.
    pub time: f64,
}

impl OptimizationProgress {
    /// The progress after evaluation `r`.
    pub fn of(r: &EvaluationRecord) -> OptimizationProgress {
        OptimizationProgress {
            iteration: r.iteration,
            evaluations: r.index + 1,
            current: r.fitness,
            best: r.best,
            time: r.ended as f64 * protocol::units::TICK,
        }
    }

    /// The progress a row of `evaluations.csv` tells (`None` for the header or a partial row).
    pub fn from_row(row: &str) -> Option<OptimizationProgress> {
        let fields: Vec<&str> = row.split(',').collect();
        if fields.len() != 10 {
            return None;
        }
        let index: usize = fields[0].parse().ok()?;
        Some(OptimizationProgress {
            iteration: fields[3].parse().ok()?,
            evaluations: index + 1,
            current: fields[5].parse().ok()?,
            best: fields[7].parse().ok()?,
            time: fields[2].parse().ok()?,
        })
    }
}

impl fmt::Display for OptimizationProgress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "iteration {} | {} evaluations | last {:.3} m/s | best {:.3} m/s | {:.1} sim-min",
            self.iteration,
            self.evaluations,
            self.current,
            self.best,
            self.time / 60.0
        )
    }
}
