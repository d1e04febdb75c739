//! Powell's direction-set method: test functions, NR's direction replacement, bounds, events.

use master_node::optimize::{
    Bound, LineConfig, Powell, PowellAsk, PowellConfig, PowellError, PowellEvent, PowellTellError,
    Stage,
};

/// The result of a run: final point, value, convergence, and every event.
struct Run {
    point: Vec<f64>,
    value: f64,
    converged: bool,
    evaluations: usize,
    events: Vec<PowellEvent>,
    asked: Vec<Vec<f64>>,
}

fn run(mut powell: Powell, f: impl Fn(&[f64]) -> f64) -> Run {
    let mut events = Vec::new();
    let mut asked = Vec::new();
    loop {
        match powell.next() {
            PowellAsk::Evaluate(x) => {
                let value = f(&x);
                asked.push(x);
                events.extend(powell.tell(value).expect("a finite value is accepted"));
            }
            PowellAsk::Done {
                point,
                value,
                converged,
                evaluations,
                ..
            } => {
                return Run {
                    point,
                    value,
                    converged,
                    evaluations,
                    events,
                    asked,
                };
            }
        }
    }
}

fn config(tolerance: f64, ftol: f64) -> PowellConfig {
    PowellConfig {
        line: LineConfig {
            initial_step: 1.0,
            tolerance,
            max_evaluations: 100,
        },
        ftol,
        ..PowellConfig::default()
    }
}

/// The paper's Eq. 5: a valley along x = y descending to the origin.
fn valley(p: &[f64]) -> f64 {
    let (x, y) = (p[0], p[1]);
    x * x + y * y + (x - y) * (x - y)
}

fn rosenbrock(p: &[f64]) -> f64 {
    let (x, y) = (p[0], p[1]);
    100.0 * (y - x * x).powi(2) + (1.0 - x).powi(2)
}

fn close(a: &[f64], b: &[f64], tolerance: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tolerance)
}

fn iteration_ends(events: &[PowellEvent]) -> Vec<&PowellEvent> {
    events
        .iter()
        .filter(|e| matches!(e, PowellEvent::IterationEnd { .. }))
        .collect()
}

#[test]
fn the_valley_of_figure_3_is_minimised_from_2_5() {
    let powell = Powell::new(vec![2.0, 5.0], config(1e-8, 1e-12)).unwrap();
    let result = run(powell, valley);
    assert!(result.converged);
    assert!(
        close(&result.point, &[0.0, 0.0], 1e-6),
        "{:?}",
        result.point
    );
    assert!(result.value < 1e-12);
}

#[test]
fn the_first_iteration_on_figure_3_keeps_the_unit_vectors_and_the_second_replaces_e1() {
    // By hand: from p0 = (2, 5) (f = 38) the line along x ends at x = y / 2: p1 = (2.5, 5)
    // (f = 37.5); along y at y = x / 2: p2 = (2.5, 1.25) (f = 9.375). The largest decrease is the
    // second line's, 28.125. The extrapolated point 2 p2 - p0 = (3, -2.5) has f = 45.5 >= 38, so
    // NR keeps the set. Iteration 2 from (2.5, 1.25): p1 = (0.625, 1.25) (decrease 7.03125, the
    // largest), p2 = (0.625, 0.3125) (f = 0.5859375); f(2 p2 - p0) = f(-1.25, -0.625) = 2.34375
    // < 9.375 and NR's t = 2 (9.375 - 1.171875 + 2.34375) 1.7578125^2 - 7.03125 * 7.03125^2 < 0:
    // minimise along p2 - p0 = (-1.875, -0.9375), which reaches the origin at 1/3 of it, so
    // e1 is replaced by e2 and e2 by the displacement (-0.625, -0.3125) (paper: "v2 replaces
    // [1, 0] in the second iteration").
    let powell = Powell::new(vec![2.0, 5.0], config(1e-9, 1e-12)).unwrap();
    let result = run(powell, valley);
    let ends = iteration_ends(&result.events);
    let PowellEvent::IterationEnd {
        iteration,
        value_start,
        value_end,
        extrapolated,
        replaced,
        directions,
    } = ends[0]
    else {
        unreachable!()
    };
    assert_eq!(*iteration, 1);
    assert_eq!(*value_start, 38.0);
    // Near a line minimum f is flat: floating point locates it to about sqrt(eps f / f''),
    // 1e-7 here, whatever the tolerance.
    assert!((value_end - 9.375).abs() < 1e-6);
    assert!((extrapolated.unwrap() - 45.5).abs() < 1e-5);
    assert_eq!(*replaced, None);
    assert_eq!(directions, &vec![vec![1.0, 0.0], vec![0.0, 1.0]]);
    let line_ends: Vec<&Vec<f64>> = result
        .events
        .iter()
        .filter_map(|e| match e {
            PowellEvent::LineEnd {
                iteration: 1,
                point,
                ..
            } => Some(point),
            _ => None,
        })
        .collect();
    assert!(close(line_ends[0], &[2.5, 5.0], 1e-6), "{line_ends:?}");
    assert!(close(line_ends[1], &[2.5, 1.25], 1e-6), "{line_ends:?}");

    let PowellEvent::IterationEnd {
        iteration,
        extrapolated,
        replaced,
        directions,
        ..
    } = ends[1]
    else {
        unreachable!()
    };
    assert_eq!(*iteration, 2);
    assert!((extrapolated.unwrap() - 2.34375).abs() < 1e-5);
    assert_eq!(*replaced, Some(0));
    assert_eq!(directions[0], vec![0.0, 1.0]);
    assert!(
        close(&directions[1], &[-0.625, -0.3125], 1e-6),
        "{directions:?}"
    );
}

#[test]
fn the_rosenbrock_function_is_minimised_from_minus_1_2_1() {
    let powell = Powell::new(vec![-1.2, 1.0], config(1e-10, 1e-14)).unwrap();
    let result = run(powell, rosenbrock);
    assert!(result.converged);
    assert!(
        close(&result.point, &[1.0, 1.0], 1e-6),
        "{:?}",
        result.point
    );
    assert!(result.value < 1e-8, "{}", result.value);
    assert!(result.evaluations < 2000, "{}", result.evaluations);
}

/// A 10-D quadratic 1/2 (x - c)^T A (x - c) with A = Q D Q^T: D = diag(1 .. 10), Q a fixed
/// rotation (a product of Givens rotations over every pair of axes), so the axes are correlated.
struct Quadratic {
    a: Vec<Vec<f64>>,
    centre: Vec<f64>,
}

impl Quadratic {
    fn new(n: usize) -> Quadratic {
        let mut q: Vec<Vec<f64>> = (0..n)
            .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        for i in 0..n {
            for j in i + 1..n {
                let angle = 0.3 + 0.17 * (i * n + j) as f64;
                let (s, c) = angle.sin_cos();
                for row in q.iter_mut() {
                    let (qi, qj) = (row[i], row[j]);
                    row[i] = c * qi - s * qj;
                    row[j] = s * qi + c * qj;
                }
            }
        }
        let d: Vec<f64> = (1..=n).map(|k| k as f64).collect();
        let a = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| (0..n).map(|k| q[i][k] * d[k] * q[j][k]).sum())
                    .collect()
            })
            .collect();
        let centre = (0..n).map(|i| (i as f64 - 4.5) / 3.0).collect();
        Quadratic { a, centre }
    }

    fn value(&self, x: &[f64]) -> f64 {
        let r: Vec<f64> = x.iter().zip(&self.centre).map(|(x, c)| x - c).collect();
        let ar = self
            .a
            .iter()
            .map(|row| row.iter().zip(&r).map(|(a, r)| a * r).sum::<f64>());
        0.5 * ar.zip(&r).map(|(ar, r)| ar * r).sum::<f64>()
    }
}

#[test]
fn a_ten_dimensional_quadratic_with_correlated_axes_is_minimised() {
    let quadratic = Quadratic::new(10);
    assert!(quadratic.a[0][1].abs() > 0.1, "the axes are correlated");
    let powell = Powell::new(vec![0.0; 10], config(1e-9, 1e-14)).unwrap();
    let result = run(powell, |x| quadratic.value(x));
    assert!(result.converged);
    assert!(
        close(&result.point, &quadratic.centre, 1e-6),
        "{:?}",
        result.point
    );
    assert!(result.value < 1e-12, "{}", result.value);
    assert!(result.evaluations < 3000, "{}", result.evaluations);
    let replaced = iteration_ends(&result.events)
        .iter()
        .filter(|e| {
            matches!(
                e,
                PowellEvent::IterationEnd {
                    replaced: Some(_),
                    ..
                }
            )
        })
        .count();
    assert!(replaced > 0, "some directions were replaced");
}

#[test]
fn a_bounded_minimum_is_found_on_the_bound_without_asking_outside() {
    let bounds = vec![Bound::Interval { lo: 0.0, hi: 1.0 }, Bound::Free];
    let powell = Powell::bounded(vec![0.2, 3.0], bounds, config(1e-8, 1e-12)).unwrap();
    let f = |p: &[f64]| (p[0] - 2.0).powi(2) + (p[1] - 0.5).powi(2) + 0.5 * p[0] * p[1];
    let result = run(powell, f);
    assert!(result.asked.iter().all(|p| (0.0..=1.0).contains(&p[0])));
    // On x = 1 the minimum over y is at y = 0.5 - 0.25.
    assert!(
        close(&result.point, &[1.0, 0.25], 1e-6),
        "{:?}",
        result.point
    );
}

#[test]
fn every_evaluation_is_recorded_with_its_iteration_and_stage() {
    let powell = Powell::new(vec![2.0, 5.0], config(1e-8, 1e-12)).unwrap();
    let result = run(powell, valley);
    let evaluations: Vec<_> = result
        .events
        .iter()
        .filter_map(|e| match e {
            PowellEvent::Evaluated(evaluation) => Some(evaluation),
            _ => None,
        })
        .collect();
    assert_eq!(evaluations.len(), result.evaluations);
    assert_eq!(evaluations[0].stage, Stage::Start);
    assert_eq!(evaluations[0].point, vec![2.0, 5.0]);
    assert_eq!(evaluations[0].value, 38.0);
    for (i, (evaluation, asked)) in evaluations.iter().zip(&result.asked).enumerate() {
        assert_eq!(evaluation.index, i + 1);
        assert_eq!(&evaluation.point, asked);
        assert_eq!(evaluation.value, valley(asked));
    }
    assert!(evaluations.iter().any(|e| e.stage == Stage::Extrapolation));
    assert!(
        evaluations.iter().any(|e| e.stage == Stage::Line(2)),
        "the new-direction line"
    );
    assert!(matches!(
        result.events.last(),
        Some(PowellEvent::Finished {
            converged: true,
            ..
        })
    ));
}

#[test]
fn the_state_exposes_point_value_iteration_and_line() {
    let mut powell = Powell::new(vec![2.0, 5.0], config(1e-8, 1e-12)).unwrap();
    assert_eq!(powell.stage(), Stage::Start);
    assert_eq!(powell.value(), None);
    assert_eq!(powell.iteration(), 0);
    powell.tell(38.0).unwrap();
    assert_eq!(powell.stage(), Stage::Line(0));
    assert_eq!(powell.line(), Some(0));
    assert_eq!(powell.iteration(), 1);
    assert_eq!(powell.point(), &[2.0, 5.0]);
    assert_eq!(powell.value(), Some(38.0));
    assert_eq!(powell.directions(), &[vec![1.0, 0.0], vec![0.0, 1.0]]);
}

#[test]
fn the_iteration_limit_stops_an_unconverged_run() {
    let limited = PowellConfig {
        max_iterations: 2,
        ..config(1e-8, 1e-14)
    };
    let result = run(Powell::new(vec![-1.2, 1.0], limited).unwrap(), rosenbrock);
    assert!(!result.converged);
    assert_eq!(iteration_ends(&result.events).len(), 2);
}

#[test]
fn bad_starts_and_values_are_rejected() {
    assert_eq!(
        Powell::new(vec![], PowellConfig::default()),
        Err(PowellError::Empty)
    );
    let bounds = vec![Bound::Interval { lo: 0.0, hi: 1.0 }];
    assert!(matches!(
        Powell::bounded(vec![2.0], bounds, PowellConfig::default()),
        Err(PowellError::StartOutsideBounds { index: 0, .. })
    ));
    assert!(matches!(
        Powell::bounded(vec![0.5, 0.5], vec![Bound::Free], PowellConfig::default()),
        Err(PowellError::BoundsLength { .. })
    ));
    let mut powell = Powell::new(vec![1.0], PowellConfig::default()).unwrap();
    assert!(matches!(
        powell.tell(f64::INFINITY),
        Err(PowellTellError::NotFinite(_))
    ));
    let mut done = Powell::new(vec![1.0], config(1e-8, 1e-12)).unwrap();
    let _ = run(done.clone(), |x| x[0] * x[0]);
    while let PowellAsk::Evaluate(x) = done.next() {
        done.tell(x[0] * x[0]).unwrap();
    }
    assert_eq!(done.tell(1.0), Err(PowellTellError::Finished));
}
