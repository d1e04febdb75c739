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
