//! The accuracy harness of `yamor bench --accuracy` measures what it says, for every engine built
//! in.
use launch::accuracy::{
    self, AccuracyReport, EngineAccuracy, Figures, parse_physics, reference, servo_step,
    servo_tracking, today,
};
use physics_server::{EngineKind, WorldConfig, engines_built_in};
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
fn every_engines_reference_servo_meets_its_rating() {
    for &engine in engines_built_in() {
        let fine = reference(engine);
        assert_eq!(fine.engine, engine);
        let (t90, overshoot) = servo_step(&fine).expect("builds");
        assert!(
            (0.9 / MAX_SPEED..=0.2).contains(&t90),
            "{engine}: t90 {t90} s"
        );
        assert!(overshoot < 0.01, "{engine}: overshoot {overshoot} rad");
        let rms = servo_tracking(&fine).expect("builds");
        assert!(rms < 0.01, "{engine}: tracking error {rms} rad");
    }
}

/// A configuration measured against itself has no error at all: the harness replays the same
/// setpoints, and the physics is deterministic within a process. So each engine's today measured
/// as a candidate agrees with its today to the bit and holds that engine's budget.
#[test]
fn a_configuration_measured_twice_agrees_to_the_bit() {
    let engines = engines_built_in();
    let candidates: Vec<(String, WorldConfig)> =
        engines.iter().map(|&e| (e.to_string(), today(e))).collect();
    let report = accuracy::measure(robots(), engines, &candidates, 0.5, &|_| ()).expect("measures");
    assert_eq!(
        report.gaits.len(),
        7,
        "four library robots and three random gaits"
    );
    assert_eq!(report.engines.len(), engines.len());
    for (i, &engine) in engines.iter().enumerate() {
        let measured = report.engine(engine).expect("measured");
        let (_, _, again) = &report.candidates[i];
        assert_eq!(
            again.displacements, measured.today.displacements,
            "{engine}"
        );
        assert_eq!(
            report.errors(again, engine),
            report.errors(&measured.today, engine)
        );
        assert!(
            report.candidate_within_budget(i),
            "{engine}: today is within today's budget"
        );
    }
}

/// The reference's snake crawls forward within 2 s (a travelling wave pushes from the start),
/// and a much coarser rapier solver lands measurably elsewhere: the errors do measure something.
#[test]
fn a_coarse_solver_is_farther_from_the_reference_than_todays() {
    let coarse = parse_physics("1,2,1").expect("parses");
    let candidates = vec![("coarse".to_string(), coarse)];
    let rapier = [EngineKind::Rapier];
    let report = accuracy::measure(robots(), &rapier, &candidates, 2.0, &|_| ()).expect("measures");
    let today = &report.engine(EngineKind::Rapier).expect("measured").today;
    let snake = |figures: &Figures| report.errors(figures, EngineKind::Rapier)[0];
    let (coarse, today) = (snake(&report.candidates[0].2), snake(today));
    assert!(
        coarse > today,
        "coarse {coarse} m against today's {today} m"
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

/// Figures whose errors against the all-zero reference are `displacement` (one gait, m) and a
/// tracking error of `rms` (rad).
fn figures(displacement: f64, rms: f64) -> Figures {
    Figures {
        displacements: vec![[displacement, 0.0]],
        step_t90: 0.0,
        step_overshoot: 0.0,
        tracking_rms: rms,
        wall: 1.0,
    }
}

/// One engine measured with today's errors `today` and its twins' `twins` (displacement, rms),
/// against a reference at zero.
fn engine(engine: EngineKind, today: (f64, f64), twins: &[(f64, f64)]) -> EngineAccuracy {
    EngineAccuracy {
        engine,
        reference: figures(0.0, 0.0),
        today: figures(today.0, today.1),
        twins: twins
            .iter()
            .enumerate()
            .map(|(i, t)| (format!("t{i}"), figures(t.0, t.1)))
            .collect(),
    }
}

/// The budget of a figure is the largest of today's error and its twins' errors, and never below
/// the figure's floor; a candidate beyond it is out.
#[test]
fn the_budget_is_the_largest_error_of_today_and_its_twins_above_the_floor() {
    let rapier = EngineKind::Rapier;
    let report = AccuracyReport {
        gaits: vec!["g".into()],
        engines: vec![engine(rapier, (0.10, 5e-3), &[(0.30, 1e-3), (0.05, 2e-3)])],
        candidates: vec![
            ("a".into(), today(rapier), figures(0.25, 0.0)),
            ("b".into(), today(rapier), figures(0.35, 0.0)),
        ],
    };
    let floors = report.floors();
    // One gait, then the three servo figures.
    assert_eq!(
        report.budget(rapier),
        vec![0.30, floors[1], floors[2], 5e-3]
    );
    assert!(
        report.candidate_within_budget(0),
        "0.25 m is within the twins' 0.30 m"
    );
    assert!(!report.candidate_within_budget(1), "0.35 m is beyond it");
}

/// Each engine's budget comes from its own reference, and a figure's error against the other
/// engine's reference is the distance to that reference: with the MuJoCo reference 1 m from
/// rapier's, rapier's today is 1 m off it, while rapier's budget stays its own 0.1 m.
#[test]
fn each_engines_budget_is_measured_against_its_own_reference() {
    let (rapier, mujoco) = (EngineKind::Rapier, EngineKind::Mujoco);
    let mut other = engine(mujoco, (0.2, 0.0), &[(0.4, 0.0)]);
    other.reference = figures(1.1, 0.0);
    other.today = figures(1.3, 0.0);
    other.twins[0].1 = figures(1.5, 0.0);
    let report = AccuracyReport {
        gaits: vec!["g".into()],
        engines: vec![engine(rapier, (0.1, 0.0), &[(0.05, 0.0)]), other],
        candidates: Vec::new(),
    };
    let r = &report.engines[0];
    assert!((report.errors(&r.today, mujoco)[0] - 1.0).abs() < 1e-12);
    assert!((report.budget(rapier)[0] - 0.1).abs() < 1e-12);
    assert!((report.budget(mujoco)[0] - 0.4).abs() < 1e-12);
    assert!(report.within_budget(&r.today, rapier));
    assert!(!report.within_budget(&r.today, mujoco));
    let table = report.to_string();
    assert!(
        table.contains("vs mujoco ref") && table.contains("distance"),
        "{table}"
    );
}
