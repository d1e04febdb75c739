//! The accuracy harness of `yamor bench --accuracy` measures what it says.
use launch::accuracy::{self, parse_physics, reference, servo_step, servo_tracking};
use physics_server::WorldConfig;
use std::path::Path;

/// Rated no-load speed of the servo, rad/s (60 degrees in 0.16 s).
const MAX_SPEED: f64 = std::f64::consts::PI / 3.0 / 0.16;

fn robots() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots"))
}

/// 90 % of a 1 rad step cannot come sooner than 0.9 rad at the rated speed, and a PD law that
/// is about half critically damped neither lags far behind (0.2 s) nor overshoots; the CPG's
/// 0.5 rad, 2 s sinusoid (1.6 rad/s at most, a quarter of the rated speed) is followed within a
/// hundredth of a radian.
#[test]
fn the_references_servo_meets_its_rating() {
    let (t90, overshoot) = servo_step(&reference()).expect("builds");
    assert!((0.9 / MAX_SPEED..=0.2).contains(&t90), "t90 {t90} s");
    assert!(overshoot < 0.01, "overshoot {overshoot} rad");
    let rms = servo_tracking(&reference()).expect("builds");
    assert!(rms < 0.01, "tracking error {rms} rad");
}

/// A configuration measured against itself has no error at all: the harness replays the same
/// setpoints, and the physics is deterministic within a process.
#[test]
fn a_configuration_measured_twice_agrees_to_the_bit() {
    let today = WorldConfig::default();
    let candidates = vec![("a".to_string(), today), ("b".to_string(), today)];
    let report = accuracy::measure(robots(), &candidates, 0.5, &|_| ()).expect("measures");
    let (a, b) = (&report.candidates[0], &report.candidates[1]);
    assert_eq!(a.2.displacements, b.2.displacements);
    assert_eq!(a.3, b.3);
    assert_eq!(
        report.gaits.len(),
        7,
        "four library robots and three random gaits"
    );
    assert!(report.within_budget(1), "today is within today's budget");
}

/// The reference's snake crawls forward within 0.5 s (a travelling wave pushes from the start),
/// and a much coarser solver lands measurably elsewhere: the errors do measure something.
#[test]
fn a_coarse_solver_is_farther_from_the_reference_than_todays() {
    let coarse = parse_physics("1,2,1").expect("parses");
    let candidates = vec![
        ("today".to_string(), WorldConfig::default()),
        ("coarse".to_string(), coarse),
    ];
    let report = accuracy::measure(robots(), &candidates, 2.0, &|_| ()).expect("measures");
    let snake = |i: usize| report.candidates[i].3[0];
    assert!(
        snake(1) > snake(0),
        "coarse {} m against today's {} m",
        snake(1),
        snake(0)
    );
}

#[test]
fn a_bad_physics_argument_is_refused_with_the_reason() {
    for (text, needle) in [
        ("1,10", "2 numbers"),
        ("a,b,c", "invalid digit"),
        ("1,0,6", "substeps"),
    ] {
        let err = parse_physics(text).expect_err(text).to_string();
        assert!(err.contains(needle) && err.contains(text), "{err}");
    }
    let warm = parse_physics("1,5,2,w").expect("parses");
    assert!(warm.warmstart_joints && warm.steps_per_tick == 1 && warm.substeps == 5);
}

/// The twins are today's physics with one constant 0.1 % off: the friction or gravity, up and
/// down, everything else equal.
#[test]
fn todays_twins_differ_from_today_in_one_constant_by_a_tenth_of_a_percent() {
    let today = WorldConfig::default();
    let twins = accuracy::twins(&today);
    assert_eq!(twins.len(), 4);
    for (name, twin) in &twins {
        let (f, g) = (twin.friction / today.friction, twin.gravity / today.gravity);
        let off = |r: f64| ((r - 1.0).abs() - 1e-3).abs() < 1e-12;
        assert!(
            (off(f) && g == 1.0) || (f == 1.0 && off(g)),
            "{name}: friction x{f}, gravity x{g}"
        );
        let back = WorldConfig {
            friction: today.friction,
            gravity: today.gravity,
            ..*twin
        };
        assert_eq!(back, today, "{name} changes only its constant");
    }
}

/// The budget of a figure is the largest of today's error and its twins' errors, and never below
/// the figure's floor; a candidate beyond it is out.
#[test]
fn the_budget_is_the_largest_error_of_today_and_its_twins_above_the_floor() {
    let figures = accuracy::Figures {
        displacements: vec![[0.0, 0.0]],
        step_t90: 0.0,
        step_overshoot: 0.0,
        tracking_rms: 0.0,
        wall: 1.0,
    };
    let today = WorldConfig::default();
    // One gait, then the three servo figures.
    let report = accuracy::AccuracyReport {
        gaits: vec!["g".into()],
        reference: figures.clone(),
        candidates: vec![
            (
                "today".into(),
                today,
                figures.clone(),
                vec![0.10, 0.0, 0.0, 5e-3],
            ),
            (
                "a".into(),
                today,
                figures.clone(),
                vec![0.25, 0.0, 0.0, 0.0],
            ),
            ("b".into(), today, figures, vec![0.35, 0.0, 0.0, 0.0]),
        ],
        twins: vec![
            ("t1".into(), vec![0.30, 0.0, 0.0, 1e-3]),
            ("t2".into(), vec![0.05, 0.0, 0.0, 2e-3]),
        ],
    };
    let floors = report.floors();
    assert_eq!(report.budget(), vec![0.30, floors[1], floors[2], 5e-3]);
    assert!(
        report.within_budget(1),
        "0.25 m is within the twins' 0.30 m"
    );
    assert!(!report.within_budget(2), "0.35 m is beyond it");
}
