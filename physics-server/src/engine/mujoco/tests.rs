//! The MuJoCo engine on its own: the servo's ratings, a limp lever's fall, the ground's relief.

use super::*;
use crate::layout::layout;
use crate::servo::Setpoint;
use crate::terrain::place;
use protocol::Robot;

fn robot(text: &str) -> Robot {
    Robot::from_toml(text, None).expect("valid test robot")
}

const SINGLE: &str = "name = \"single\"\n[[module]]\nid = \"m\"\nenergy = 0.2\n";

fn engine(robot: &Robot, config: &WorldConfig) -> MujocoEngine {
    let mut l = layout(robot, config.collision_shrink).expect("lays out");
    if config.ground {
        place(&mut l, &config.terrain.relief, config.start);
    }
    MujocoEngine::build(&l, config).expect("MuJoCo builds it")
}

fn holding(target: f64, rate: f64) -> ServoState {
    ServoState {
        setpoint: Setpoint { target, rate },
        limp: false,
        locked: None,
    }
}

/// Rated no-load speed, rad/s.
const MAX_SPEED: f64 = std::f64::consts::PI / 3.0 / 0.16;

#[test]
fn a_large_step_runs_at_the_rated_speed_and_settles() {
    let config = WorldConfig {
        fixed_root: true,
        gravity: 0.0,
        ground: false,
        ..WorldConfig::default()
    };
    let mut e = engine(&robot(SINGLE), &config);
    let mut peak: f64 = 0.0;
    let mut t90 = None;
    for tick in 1..=60 {
        e.step_tick(&[holding(1.0, 0.0)], &config);
        peak = peak.max(e.joint_rate(0).abs());
        if t90.is_none() && e.joint_angle(0) >= 0.9 {
            t90 = Some(f64::from(tick) * config.tick);
        }
    }
    assert!(peak <= MAX_SPEED * 1.001, "peak {peak} rad/s");
    assert!(peak >= MAX_SPEED * 0.99, "reaches its rated speed: {peak}");
    let t90 = t90.expect("reaches 90 %");
    assert!((0.9 / MAX_SPEED..=0.2).contains(&t90), "90 % after {t90} s");
    assert!((e.joint_angle(0) - 1.0).abs() < 1e-3 && e.joint_rate(0).abs() < 0.01);
    // At rest on target the servo applies nothing.
    assert!(e.servo_torque(0).abs() < 1e-3, "{}", e.servo_torque(0));
}

#[test]
fn a_limp_lever_falls_at_the_rate_its_gravity_torque_drives_through_the_back_emf() {
    // The body held level, the lever horizontal: gravity's torque m g r cos(angle) about the
    // hinge turns it against the back-EMF damping b alone: omega = torque / b (I / b = 0.6 ms).
    let config = WorldConfig {
        fixed_root: true,
        ground: false,
        ..WorldConfig::default()
    };
    let mut e = engine(&robot(SINGLE), &config);
    let limp = ServoState {
        limp: true,
        ..holding(0.0, 0.0)
    };
    e.step_tick(&[limp], &config);
    for _ in 0..5 {
        e.step_tick(&[limp], &config);
        let angle = e.joint_angle(0);
        let r = protocol::geometry::LEVER_LENGTH / 2.0;
        let torque = config.lever_mass * config.gravity * r * angle.cos();
        let expected = torque / config.servo.back_emf_damping();
        // The lever falls towards +angle (down about +y turns +x towards -z).
        let rate = e.joint_rate(0);
        assert!(
            (rate.abs() - expected).abs() < 0.03 * expected,
            "rate {rate} at {angle} rad, expected {expected}"
        );
    }
}

#[test]
fn a_locked_joint_holds_its_angle_under_a_load_the_servo_could_not_hold() {
    // Gravity 30 m/s^2 on a lever the 0.73 N m servo holds easily; a lock holds it within a few
    // mrad whatever the servo's rating.
    let mut config = WorldConfig {
        fixed_root: true,
        ground: false,
        gravity: 30.0,
        ..WorldConfig::default()
    };
    config.servo.max_torque = 0.01;
    let mut e = engine(&robot(SINGLE), &config);
    let locked = ServoState {
        locked: Some(0.2),
        ..holding(0.0, 0.0)
    };
    for _ in 0..50 {
        e.step_tick(&[locked], &config);
    }
    assert!(
        (e.joint_angle(0) - 0.2).abs() < 5e-3,
        "{}",
        e.joint_angle(0)
    );
}

/// The ground's height under `(x, y)` in MuJoCo, m: a ray cast down onto it.
fn ground_height(e: &mut MujocoEngine, x: f64, y: f64) -> f64 {
    let (geom, distance) = e
        .data
        .ray(&[x, y, 1.0], &[0.0, 0.0, -1.0], None, true, None, None);
    assert!(geom.is_some(), "the ray at ({x}, {y}) hits the ground");
    1.0 - distance
}

#[test]
fn the_height_field_is_the_rough_relief_within_its_chords() {
    // 16 samples per wavelength: a chord departs from a sinusoid of the four waves by at most
    // 0.039 A (docs/model.md), 0.39 mm here.
    let mut config = WorldConfig::default();
    let relief = protocol::scenario::Relief::Rough {
        amplitude: 0.01,
        wavelength: 0.3,
        seed: 1,
        extent: 2.0,
    };
    config.terrain.relief = relief;
    let mut e = engine(&robot(SINGLE), &config);
    let mut worst: f64 = 0.0;
    for i in 0..15 {
        for j in 0..15 {
            let (x, y) = (-0.9 + 0.1237 * f64::from(i), -0.9 + 0.1193 * f64::from(j));
            worst = worst.max((ground_height(&mut e, x, y) - relief.height(x, y)).abs());
        }
    }
    assert!(worst < 0.4e-3, "largest departure {worst} m");
    // Beyond the extent, the plane at the lowest level.
    assert!((ground_height(&mut e, 1.5, 0.3) - relief.lowest()).abs() < 1e-9);
}

#[test]
fn the_steps_stand_at_their_levels() {
    let mut config = WorldConfig::default();
    let relief = protocol::scenario::Relief::Steps {
        height: 0.01,
        spacing: 0.2,
        extent: 2.0,
    };
    config.terrain.relief = relief;
    let mut e = engine(&robot(SINGLE), &config);
    for x in [-0.85, -0.45, -0.05, 0.05, 0.33, 0.61, 0.89] {
        let h = ground_height(&mut e, x, 0.2);
        assert!((h - relief.height(x, 0.2)).abs() < 1e-9, "at {x}: {h}");
    }
}

/// How deep a resting module sinks into the ground with contacts of time constant `tau` s: the
/// lowest point of its boxes after 2 s at rest, below the ground, m.
fn resting_sink(tau: f64) -> f64 {
    let config = WorldConfig {
        mujoco: protocol::scenario::MujocoSettings {
            contact_time: tau,
            ..protocol::scenario::MujocoSettings::default()
        },
        ..WorldConfig::default()
    };
    let mut e = engine(&robot(SINGLE), &config);
    for _ in 0..200 {
        e.step_tick(&[holding(0.0, 0.0)], &config);
    }
    -e.lowest_point()
}

/// MuJoCo's soft contact (damping ratio 1) comes to rest where its reference acceleration
/// balances gravity: per contact `d (k d r) = (1 - d) a`, `k = 1 / (d_max^2 tau^2)`, so the sink
/// is `r = (1 - d) / d^2 * d_max^2 * tau^2 * a`, where `a` is the share of gravity's
/// acceleration that contact's regulariser carries (at most `g` for one contact alone; the
/// module rests on several, which share it) and the impedance `d` stays at MuJoCo's 0.9 for a
/// sink far below its 1 mm width. So the sink grows with the square of the time constant:
/// MuJoCo's own 20 ms lets a resting module sink 25 times deeper than today's 4 ms.
#[test]
fn a_resting_module_sinks_with_the_square_of_the_contact_time_constant_within_the_one_contact_bound()
 {
    let (d, d_max): (f64, f64) = (0.9, 0.95);
    let one_contact = |tau: f64| (1.0 - d) / (d * d) * d_max * d_max * tau * tau * 9.81;
    let mut sinks = Vec::new();
    for tau in [0.004, 0.02] {
        let sink = resting_sink(tau);
        assert!(
            sink > 0.0 && sink <= one_contact(tau),
            "tau {tau} s: sink {sink} m, beyond one contact's {} m",
            one_contact(tau)
        );
        sinks.push(sink);
    }
    let ratio = sinks[1] / sinks[0];
    assert!(
        (ratio / 25.0 - 1.0).abs() < 0.05,
        "20 ms sinks {ratio} times deeper than 4 ms, not (20 / 4)^2 = 25"
    );
}
