//! Brent line minimisation with bracketing: known minima, bounds, evaluation counts.

use master_node::optimize::{
    Interval, LineAsk, LineConfig, LineMinimum, LineSearch, LineSearchError, LineTellError,
};
use std::f64::consts::PI;

/// Runs a search to the end; returns the result and every point asked for.
fn run(mut search: LineSearch, f: impl Fn(f64) -> f64) -> (LineMinimum, Vec<f64>) {
    let mut asked = Vec::new();
    loop {
        match search.next() {
            LineAsk::Evaluate(x) => {
                asked.push(x);
                search.tell(f(x)).expect("a finite value is accepted");
            }
            LineAsk::Done(minimum) => return (minimum, asked),
        }
    }
}

fn config(tolerance: f64) -> LineConfig {
    LineConfig {
        initial_step: 1.0,
        tolerance,
        max_evaluations: 100,
    }
}

#[test]
fn a_parabola_is_minimised_to_the_tolerance_in_few_evaluations() {
    let search = LineSearch::new(0.0, config(1e-6), None).unwrap();
    let (m, asked) = run(search, |x| (x - 2.0).powi(2));
    assert!(m.converged);
    assert!((m.x_min - 2.0).abs() <= 1e-6, "{m:?}");
    assert_eq!(
        asked[0], 0.0,
        "the origin's value is asked first when unknown"
    );
    assert_eq!(m.evaluations, asked.len());
    assert!(m.evaluations <= 10, "{} evaluations", m.evaluations);
}

#[test]
fn a_known_origin_value_is_not_asked_for_again() {
    let f = |x: f64| (x - 2.0).powi(2);
    let search = LineSearch::with_origin_value(0.0, f(0.0), config(1e-6), None).unwrap();
    let (m, asked) = run(search, f);
    assert!(!asked.contains(&0.0));
    assert!((m.x_min - 2.0).abs() <= 1e-6);
}

#[test]
fn the_cosine_is_minimised_at_pi_from_a_nearby_start() {
    let search = LineSearch::new(2.0, config(1e-5), None).unwrap();
    let (m, _) = run(search, f64::cos);
    assert!((m.x_min - PI).abs() <= 1e-5, "{m:?}");
    assert!((m.f_min + 1.0).abs() < 1e-9);
    assert!(m.evaluations <= 12, "{} evaluations", m.evaluations);
}

#[test]
fn a_kinked_function_is_minimised_at_its_kink() {
    let search = LineSearch::new(0.0, config(1e-6), None).unwrap();
    let (m, _) = run(search, |x| (x - 1.3).abs() + 0.1 * x * x);
    assert!((m.x_min - 1.3).abs() <= 1e-6, "{m:?}");
    // The kink defeats the parabolic steps: mostly golden sections.
    assert!(m.evaluations <= 35, "{} evaluations", m.evaluations);
}

#[test]
fn a_minimum_beyond_the_bounds_is_found_on_the_boundary_without_leaving_them() {
    let bounds = Interval { lo: 0.0, hi: 2.0 };
    let search = LineSearch::new(0.5, config(1e-4), Some(bounds)).unwrap();
    let (m, asked) = run(search, |x| (x - 3.0).powi(2));
    assert!(asked.iter().all(|&x| bounds.contains(x)), "{asked:?}");
    assert!((2.0 - m.x_min) <= 1e-4 && m.x_min <= 2.0, "{m:?}");
    // Golden sections towards the edge: about log(1.5 / 1e-4) / log(1 / 0.618) = 20 at worst.
    assert!(m.evaluations <= 14, "{} evaluations", m.evaluations);
}

#[test]
fn a_minimum_on_the_bound_the_origin_sits_on_is_found_there() {
    let bounds = Interval { lo: 0.0, hi: 5.0 };
    let f = |x: f64| (x + 1.0).powi(2);
    let search = LineSearch::with_origin_value(0.0, f(0.0), config(1e-4), Some(bounds)).unwrap();
    let (m, asked) = run(search, f);
    assert!(asked.iter().all(|&x| bounds.contains(x)), "{asked:?}");
    assert_eq!(m.x_min, 0.0, "nothing beats the origin");
    assert!(m.evaluations <= 13, "{} evaluations", m.evaluations);
}

#[test]
fn a_step_that_leaves_the_bounds_is_taken_the_other_way_from_a_bound() {
    let bounds = Interval { lo: -5.0, hi: 0.0 };
    let search = LineSearch::new(0.0, config(1e-6), Some(bounds)).unwrap();
    let (m, asked) = run(search, |x| (x + 2.0).powi(2));
    assert_eq!(asked[1], -1.0);
    assert!((m.x_min + 2.0).abs() <= 1e-6);
}

#[test]
fn a_phase_line_over_two_pi_takes_fewer_than_ten_evaluations_at_the_paper_precision() {
    // A phase line: the fitness is periodic, the line spans 2 pi around the current phase.
    for (origin, best) in [
        (4.0, 2.0),
        (0.5, 2.5),
        (3.0, 3.5),
        (1.0, 5.9 - 2.0 * PI),
        (2.0, 4.8),
    ] {
        let bounds = Interval {
            lo: origin - PI,
            hi: origin + PI,
        };
        let f = |x: f64| -(x - best).cos();
        let search =
            LineSearch::with_origin_value(origin, f(origin), config(0.1), Some(bounds)).unwrap();
        let (m, asked) = run(search, f);
        assert!(asked.iter().all(|&x| bounds.contains(x)));
        let error = (m.x_min - best).rem_euclid(2.0 * PI);
        let error = error.min(2.0 * PI - error);
        assert!(error <= 0.1, "origin {origin}: {m:?}");
        assert!(
            m.evaluations < 10,
            "origin {origin}: {} evaluations",
            m.evaluations
        );
    }
}

#[test]
fn an_endlessly_decreasing_line_stops_at_the_evaluation_budget() {
    let limited = LineConfig {
        max_evaluations: 15,
        ..config(1e-6)
    };
    let search = LineSearch::new(0.0, limited, None).unwrap();
    let (m, asked) = run(search, |x| -x);
    assert!(!m.converged);
    assert_eq!(m.evaluations, 15);
    assert_eq!(asked.len(), 15);
    let farthest = asked.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(m.x_min, farthest, "the best point seen is reported");
}

#[test]
fn a_degenerate_interval_is_done_at_once() {
    let bounds = Interval { lo: 1.0, hi: 1.0 };
    let search = LineSearch::with_origin_value(1.0, 7.0, config(0.1), Some(bounds)).unwrap();
    assert_eq!(
        search.next(),
        LineAsk::Done(LineMinimum {
            x_min: 1.0,
            f_min: 7.0,
            evaluations: 0,
            converged: true
        })
    );
}

#[test]
fn bad_settings_and_bad_values_are_rejected() {
    let bounds = Some(Interval { lo: 0.0, hi: 1.0 });
    assert!(matches!(
        LineSearch::new(2.0, config(0.1), bounds),
        Err(LineSearchError::OriginOutsideBounds { .. })
    ));
    assert!(matches!(
        LineSearch::new(0.0, config(0.0), None),
        Err(LineSearchError::InvalidTolerance(_))
    ));
    let zero_step = LineConfig {
        initial_step: 0.0,
        ..config(0.1)
    };
    assert!(matches!(
        LineSearch::new(0.0, zero_step, None),
        Err(LineSearchError::InvalidStep(_))
    ));
    let reversed = Some(Interval { lo: 1.0, hi: 0.0 });
    assert!(matches!(
        LineSearch::new(0.5, config(0.1), reversed),
        Err(LineSearchError::InvalidBounds { .. })
    ));
    let mut search = LineSearch::new(0.0, config(0.1), None).unwrap();
    assert!(matches!(
        search.tell(f64::NAN),
        Err(LineTellError::NotFinite(_))
    ));
    let mut done =
        LineSearch::with_origin_value(1.0, 7.0, config(0.1), Some(Interval { lo: 1.0, hi: 1.0 }))
            .unwrap();
    assert_eq!(done.tell(1.0), Err(LineTellError::Finished));
}
