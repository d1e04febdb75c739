//! What the comparison adds to Table II's columns: how soon a run gets near its final speed, and
//! how many runs of a learner end stuck far below the best.

use crate::experiment::table2::RunOutcome;
use protocol::units::TICK;

/// The fraction of the final speed [`minutes_to`] is asked for: 90 %.
pub const NEAR_FINAL: f64 = 0.9;

/// A run is stuck when its final speed is below this fraction of the best final speed of any run
/// of the same robot and row (any learner): one half.
pub const STUCK_BELOW: f64 = 0.5;

/// The incumbent's speed over a run's optimisation (after a failure: of the damaged body), as
/// (simulated minutes since its first evaluation started, m/s): the initial speed when the
/// first evaluation ended, then the incumbent's speed after every iteration (Powell, SPSA) or
/// generation (CMA-ES).
pub fn incumbent_track(run: &RunOutcome) -> Vec<(f64, f64)> {
    let Some(first) = run.evaluations.get(run.segment_start) else {
        return Vec::new();
    };
    let minutes = |tick: u64| tick.saturating_sub(first.started) as f64 * TICK / 60.0;
    let mut track = vec![(minutes(first.ended), run.summary.initial_speed)];
    track.extend(
        run.iterations
            .iter()
            .filter(|i| i.evaluations > run.segment_start)
            .map(|i| (minutes(i.ended), i.speed_end)),
    );
    track
}

/// Simulated minutes until the incumbent first reached `fraction` of the run's final speed
/// (`None` when the final speed is not positive: nothing to reach). Resolution: one iteration
/// or generation.
pub fn minutes_to(run: &RunOutcome, fraction: f64) -> Option<f64> {
    let target = fraction * run.summary.speed_after_powell;
    if target.is_nan() || target <= 0.0 {
        return None;
    }
    incumbent_track(run)
        .into_iter()
        .find(|&(_, speed)| speed >= target)
        .map(|(t, _)| t)
        .or(Some(run.summary.minutes))
}

/// The share of `runs` whose final speed is below [`STUCK_BELOW`] times `best`, in [0, 1]
/// (`None` without runs).
pub fn stuck_share(runs: &[&RunOutcome], best: f64) -> Option<f64> {
    if runs.is_empty() {
        return None;
    }
    let stuck = runs
        .iter()
        .filter(|r| r.summary.speed_after_powell < STUCK_BELOW * best)
        .count();
    Some(stuck as f64 / runs.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::table2::Row;
    use master_node::setup::OptimizationSummary;
    use master_node::{EvaluationRecord, IterationRecord};

    /// Ticks of `minutes` simulated minutes.
    fn at(minutes: f64) -> u64 {
        (minutes * 60.0 / TICK).round() as u64
    }

    /// A run whose incumbent is `initial` after its first evaluation (ended at minute 0.1) and
    /// then `(minute, speed)` after each iteration; its final speed `last`.
    fn run(initial: f64, iterations: &[(f64, f64)], last: f64) -> RunOutcome {
        let evaluation = |index, ended| EvaluationRecord {
            index,
            started: 0,
            ended,
            iteration: 0,
            line: None,
            vector: Vec::new(),
            estimates: Vec::new(),
            fitness: initial,
            settled: true,
            best: initial,
        };
        RunOutcome {
            row: Row::Random,
            seed: 1,
            dir: Default::default(),
            summary: OptimizationSummary {
                initial_speed: initial,
                speed_after_powell: last,
                minutes: 20.0,
                fitness_evaluations: iterations.len() + 1,
                powell_iterations: iterations.len(),
                converged: false,
                parameters: 12,
            },
            evaluations: vec![evaluation(0, at(0.1))],
            iterations: iterations
                .iter()
                .enumerate()
                .map(|(i, &(minute, speed))| IterationRecord {
                    iteration: i + 1,
                    ended: at(minute),
                    evaluations: i + 2,
                    speed_start: initial,
                    speed_end: speed,
                    best: speed,
                })
                .collect(),
            segment_start: 0,
            parameters: Vec::new(),
            wall: 0.0,
        }
    }

    #[test]
    fn the_minutes_to_ninety_percent_are_those_of_the_first_iteration_that_reached_it() {
        // Final 0.1 m/s: 90 % is 0.09, first reached at minute 7 (0.095), not at minute 12.
        let r = run(
            0.01,
            &[(3.0, 0.05), (7.0, 0.095), (9.0, 0.08), (12.0, 0.1)],
            0.1,
        );
        let minutes = minutes_to(&r, NEAR_FINAL).expect("a positive final speed");
        assert!((minutes - 7.0).abs() < 1e-9, "{minutes}");
        // An initial gait already near its final speed: at its first evaluation's end.
        let r = run(0.1, &[(3.0, 0.1)], 0.1);
        assert!((minutes_to(&r, NEAR_FINAL).expect("positive") - 0.1).abs() < 1e-9);
        assert!(minutes_to(&run(0.0, &[], 0.0), NEAR_FINAL).is_none());
    }

    #[test]
    fn a_run_is_stuck_below_half_the_best() {
        let runs = [run(0.0, &[], 0.04), run(0.0, &[], 0.05), run(0.0, &[], 0.1)];
        let refs: Vec<&RunOutcome> = runs.iter().collect();
        assert_eq!(stuck_share(&refs, 0.1), Some(1.0 / 3.0));
        assert_eq!(stuck_share(&[], 0.1), None);
    }
}
