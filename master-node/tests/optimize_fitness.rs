//! The fitness estimator: speed per period, acceptance of stable gaits, the bound on unstable ones.

use master_node::optimize::{
    Estimate, FitnessConfig, FitnessConfigError, FitnessEstimator, PushError,
};
use std::f64::consts::TAU;

/// Pushes positions `position(t)` at every tick t = k * 10 ms, k = 0, 1, ..., until the estimator
/// accepts a fitness or `max_ticks` have passed; returns the estimate and the tick it came on.
fn feed(
    estimator: &mut FitnessEstimator,
    max_ticks: u64,
    position: impl Fn(f64) -> (f64, f64),
) -> Option<(Estimate, u64)> {
    for k in 0..=max_ticks {
        let (x, y) = position(k as f64 * 0.01);
        if let Some(estimate) = estimator.push(x, y).unwrap() {
            return Some((estimate, k));
        }
    }
    None
}

/// Walks at 0.2 m/s along a heading, with a wobble of the gait's own period (2 s) across and along
/// the heading, plus a slower sway.
fn stable(t: f64) -> (f64, f64) {
    let along = 0.2 * t + 0.01 * (TAU * t / 2.0).sin();
    let across = 0.03 * (TAU * t / 2.0).cos() + 0.002 * (TAU * t / 7.0).sin();
    let heading: f64 = 0.6;
    (
        along * heading.cos() - across * heading.sin(),
        along * heading.sin() + across * heading.cos(),
    )
}

#[test]
fn a_stable_gait_is_accepted_after_three_periods_at_its_speed() {
    let mut estimator = FitnessEstimator::new(FitnessConfig::default()).unwrap();
    let (estimate, tick) = feed(&mut estimator, 2000, stable).expect("accepted");
    assert_eq!(
        tick, 600,
        "three periods of 200 ticks after the first position"
    );
    assert!(estimate.settled);
    assert_eq!(estimate.periods, 3);
    assert_eq!(estimate.estimates.len(), 3);
    assert!((estimate.fitness - 0.2).abs() < 0.005, "{estimate:?}");
    let mean = estimate.estimates.iter().sum::<f64>() / 3.0;
    assert!((estimate.fitness - mean).abs() < 1e-12);
}

#[test]
fn a_drifting_gait_is_accepted_unsettled_at_the_period_bound() {
    // The speed grows by 0.03 m/s every period: period k (from 0) runs at 0.1 + 0.03 k m/s.
    let drifting = |t: f64| {
        let k = (t / 2.0).floor();
        let within = t - 2.0 * k;
        let before: f64 = (0..k as usize).map(|j| 2.0 * (0.1 + 0.03 * j as f64)).sum();
        (before + within * (0.1 + 0.03 * k), 0.0)
    };
    let mut estimator = FitnessEstimator::new(FitnessConfig::default()).unwrap();
    let (estimate, tick) = feed(&mut estimator, 5000, drifting).expect("accepted at the bound");
    assert_eq!(tick, 2000, "ten periods");
    assert!(!estimate.settled);
    assert_eq!(estimate.periods, 10);
    // The mean of periods 7, 8, 9: 0.1 + 0.03 * 8.
    assert!((estimate.fitness - 0.34).abs() < 1e-9, "{estimate:?}");
    for (k, speed) in estimate.estimates.iter().enumerate() {
        assert!((speed - (0.1 + 0.03 * k as f64)).abs() < 1e-9);
    }
}

#[test]
fn a_transition_period_delays_acceptance_until_the_window_is_stable() {
    // The first period crawls at 0.05 m/s, then the gait runs at 0.3 m/s.
    let position = |t: f64| {
        if t <= 2.0 {
            (0.05 * t, 0.0)
        } else {
            (0.1 + 0.3 * (t - 2.0), 0.0)
        }
    };
    let mut estimator = FitnessEstimator::new(FitnessConfig::default()).unwrap();
    let (estimate, tick) = feed(&mut estimator, 5000, position).unwrap();
    assert_eq!(tick, 800);
    assert!(estimate.settled);
    assert!((estimate.fitness - 0.3).abs() < 1e-9);
}

#[test]
fn skipped_transition_periods_are_recorded_but_not_used() {
    let config = FitnessConfig {
        transition_periods: 1,
        ..FitnessConfig::default()
    };
    let mut estimator = FitnessEstimator::new(config).unwrap();
    let (estimate, tick) = feed(&mut estimator, 5000, stable).unwrap();
    assert_eq!(tick, 800);
    assert_eq!(estimate.estimates.len(), 4);
}

#[test]
fn positions_after_acceptance_are_ignored() {
    let mut estimator = FitnessEstimator::new(FitnessConfig::default()).unwrap();
    let (estimate, _) = feed(&mut estimator, 2000, stable).unwrap();
    assert_eq!(estimator.push(100.0, 100.0), Ok(None));
    assert_eq!(estimator.estimate(), Some(&estimate));
}

#[test]
fn a_position_that_is_not_finite_is_rejected() {
    let mut estimator = FitnessEstimator::new(FitnessConfig::default()).unwrap();
    assert!(matches!(
        estimator.push(f64::NAN, 0.0),
        Err(PushError::NotFinite { .. })
    ));
}

#[test]
fn settings_that_cannot_produce_a_fitness_are_rejected() {
    let bad = |config| FitnessEstimator::new(config).unwrap_err();
    let default = FitnessConfig::default();
    assert!(matches!(
        bad(FitnessConfig {
            window: 0,
            ..default
        }),
        FitnessConfigError::EmptyWindow
    ));
    assert!(matches!(
        bad(FitnessConfig {
            max_periods: 2,
            ..default
        }),
        FitnessConfigError::MaxPeriods { .. }
    ));
    assert!(matches!(
        bad(FitnessConfig {
            ticks_per_period: 0,
            ..default
        }),
        FitnessConfigError::Period { .. }
    ));
    assert!(matches!(
        bad(FitnessConfig {
            tolerance: -1.0,
            ..default
        }),
        FitnessConfigError::Tolerance(_)
    ));
}

#[test]
fn a_checkpointed_estimator_resumes_mid_period() {
    let mut original = FitnessEstimator::new(FitnessConfig::default()).unwrap();
    for k in 0..350 {
        let (x, y) = stable(k as f64 * 0.01);
        original.push(x, y).unwrap();
    }
    let bytes = postcard::to_allocvec(&original).unwrap();
    let mut resumed: FitnessEstimator = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(resumed, original);
    let rest = |e: &mut FitnessEstimator| {
        (350..2000).find_map(|k| {
            let (x, y) = stable(k as f64 * 0.01);
            e.push(x, y).unwrap().map(|estimate| (estimate, k))
        })
    };
    assert_eq!(rest(&mut resumed), rest(&mut original));
}
