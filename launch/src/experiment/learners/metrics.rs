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
    if !(target > 0.0) {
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
