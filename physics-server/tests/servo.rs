//! The servo model honours the RC servo's ratings (paper Section II: 0.73 N m, 60 degrees in
//! 0.16 s) and follows the CPG's trajectories, in every engine built in.
mod common;
use common::*;
use physics_server::{EngineKind, RobotWorld, WorldConfig};
use protocol::geometry::{BODY_LENGTH, HEIGHT, LEVER_LENGTH};
use std::f64::consts::PI;

/// Rated no-load speed, rad/s.
const MAX_SPEED: f64 = PI / 3.0 / 0.16;
/// Rated torque, N m.
const MAX_TORQUE: f64 = 0.73;

/// A single module with its body held in space, in zero gravity and without ground: the servo
/// drives nothing but its own lever.
fn bench_config(engine: EngineKind) -> WorldConfig {
    WorldConfig {
        engine,
        fixed_root: true,
        gravity: 0.0,
        ground: false,
        ..WorldConfig::default()
    }
}

/// Moment of inertia of a module's lever collision box about the hinge axis, kg m^2.
fn lever_inertia(config: &WorldConfig) -> f64 {
    let s = 2.0 * config.collision_shrink;
    let (lx, lz) = (LEVER_LENGTH - s, HEIGHT - s);
    let m = config.lever_mass;
    m * (lx * lx + lz * lz) / 12.0 + m * (LEVER_LENGTH / 2.0).powi(2)
}

/// Steps a 1 rad step for `ticks`, returning (angle, rate) after every tick.
fn step_response(world: &mut RobotWorld, ticks: usize) -> Vec<(f64, f64)> {
    (0..ticks)
        .map(|_| {
            world.set_setpoint(0, 1.0, 0.0);
            world.step_tick();
            (world.joint_angle(0), world.joint_rate(0))
        })
        .collect()
}

/// A 1 rad step: the speed saturates at the rated 6.545 rad/s and never exceeds it. Tolerance
/// 0.1 %: the saturated servo approaches the limit from below, so only f32 round-off of rapier's
/// velocities can overshoot. 90 % of the step takes 0.1375 s at the very least (0.9 rad at the
/// rated speed) and, with the gentler end of a PD law, at most 0.2 s.
#[test]
fn a_large_step_runs_at_the_rated_speed_and_never_faster() {
    for &engine in engines() {
        let config = bench_config(engine);
        let mut w = world(&single(), &config);
        let response = step_response(&mut w, 60);
        let peak = response.iter().map(|(_, r)| r.abs()).fold(0.0, f64::max);
        assert!(peak <= MAX_SPEED * 1.001, "{engine}: peak {peak} rad/s");
        assert!(
            peak >= MAX_SPEED * 0.99,
            "{engine}: the servo should reach its rated speed: {peak}"
        );
        let t90 = response
            .iter()
            .position(|(a, _)| *a >= 0.9)
            .expect("reaches 90 %") as f64
            * 0.01
            + 0.01;
        assert!(
            (0.9 / MAX_SPEED..=0.2).contains(&t90),
            "{engine}: 90 % after {t90} s"
        );
        let (end, rate) = *response.last().unwrap();
        assert!(
            (end - 1.0).abs() < 1e-3 && rate.abs() < 0.01,
            "{engine}: settles: {end} {rate}"
        );
    }
}

/// A lever loaded to 2.5 kg (mechanical time constant I / b = 20 ms, so 10 ms ticks resolve it)
/// steps by 1 rad. The torque measured from the lever's angular acceleration times its moment of
/// inertia about the hinge never exceeds the rated 0.73 N m (2 % tolerance: the acceleration is a
/// finite difference over a tick of a smooth curve), nor does the servo's own last-substep torque;
/// at the start the servo does deliver nearly its full torque (averaged over the first tick), and
/// while saturated it follows the DC motor's torque-speed line 0.73 (1 - omega / 6.545).
#[test]
fn the_servo_torque_never_exceeds_its_rating() {
    for &engine in engines() {
        let config = WorldConfig {
            lever_mass: 2.5,
            ..bench_config(engine)
        };
        let inertia = lever_inertia(&config);
        let mut w = world(&single(), &config);
        let mut previous = 0.0;
        let mut first = None;
        for _ in 0..50 {
            w.set_setpoint(0, 1.0, 0.0);
            w.step_tick();
            let rate = w.joint_rate(0);
            let torque = inertia * (rate - previous) / config.tick;
            let servo = w.servo_torque(0);
            let t = w.time();
            assert!(
                torque.abs() <= MAX_TORQUE * 1.02,
                "{engine}: measured {torque} N m at {t} s"
            );
            assert!(
                servo.abs() <= MAX_TORQUE * 1.001,
                "{engine}: servo {servo} N m at {t} s"
            );
            if w.joint_angle(0) < 0.5 {
                // Saturated: on the torque-speed line at the tick's mean speed (5 % for the
                // curvature of the exponential within a tick), and exactly on it at the last
                // step.
                // MuJoCo's and ODE's implicit 2 ms steps take the back-EMF at each step's end
                // speed, half a step's gain late: b (T / I) h / 2 = T (1 ms / (I / b = 20 ms)),
                // 5 % more.
                let slack = if engine != physics_server::EngineKind::Rapier {
                    0.1
                } else {
                    0.05
                };
                let line = MAX_TORQUE * (1.0 - (rate + previous) / 2.0 / MAX_SPEED);
                assert!(
                    (torque - line).abs() < slack * MAX_TORQUE,
                    "{engine}: {torque} vs line {line}"
                );
                let line_now = MAX_TORQUE * (1.0 - rate / MAX_SPEED);
                assert!(
                    (servo - line_now).abs() < 0.01 * MAX_TORQUE,
                    "{engine}: {servo} vs line {line_now}"
                );
            }
            first.get_or_insert(torque);
            previous = rate;
        }
        let first = first.unwrap();
        assert!(first > 0.7 * MAX_TORQUE, "{engine}: starts at {first} N m");
    }
}

/// Max tracking error of `module` 0 following `target(t) = 0.5 sin(pi t)` (the CPG's 2 s period,
/// amplitude 0.5 rad) with the exact rate as feed-forward, over 6 s, every other module held at 0.
fn sine_error(robot: &protocol::Robot, config: &WorldConfig) -> f64 {
    let mut w = world(robot, config);
    let mut worst = 0.0f64;
    for _ in 0..600 {
        let t = w.time();
        w.set_setpoint(0, 0.5 * (PI * t).sin(), 0.5 * PI * (PI * t).cos());
        for m in 1..w.module_count() {
            w.set_setpoint(m, 0.0, 0.0);
        }
        w.step_tick();
        let t = w.time();
        worst = worst.max((w.joint_angle(0) - 0.5 * (PI * t).sin()).abs());
    }
    worst
}

/// The servo tracks the CPG's sine (0.5 rad, 2 s) within 0.01 rad when it carries only its own
/// lever under gravity (measured 0.0052 rad: the gravity torque on the lever, 0.017 N m, over the
/// 5 N m/rad stiffness is 0.0035 rad; the rest is the solver's convergence within a step).
#[test]
fn the_servo_tracks_the_cpg_sine_closely() {
    for &engine in engines() {
        let config = WorldConfig {
            gravity: 9.81,
            ..bench_config(engine)
        };
        let error = sine_error(&single(), &config);
        assert!(error < 0.01, "{engine}: max error {error} rad");
    }
}

/// Carrying a whole second module held out horizontally (0.22 N m of gravity torque), the
/// servo sags by torque / stiffness, about 0.045 rad (measured 0.0448), but still tracks within
/// 0.06 rad: a PD
/// servo yields under load, as the real one does.
#[test]
fn a_loaded_servo_sags_by_its_load_over_its_stiffness() {
    for &engine in engines() {
        let config = WorldConfig {
            gravity: 9.81,
            ..bench_config(engine)
        };
        let error = sine_error(&snake(2), &config);
        let load = 9.81
            * (config.lever_mass * LEVER_LENGTH / 2.0
                + config.body_mass * (LEVER_LENGTH + BODY_LENGTH / 2.0)
                + config.lever_mass * (LEVER_LENGTH + BODY_LENGTH + LEVER_LENGTH / 2.0));
        let sag = load / config.servo.stiffness;
        assert!(
            error > 0.5 * sag && error < 0.06,
            "{engine}: error {error} rad, sag {sag} rad"
        );
    }
}

/// A limp servo lets its lever fall under gravity, held back only by the back-EMF damping of
/// its shorted motor: the lever creeps down at the terminal rate `m g d cos(angle) / b` (0.15
/// rad/s for the 0.075 kg lever; 5 % tolerance for the solver's Gauss-Seidel convergence, 3.4 %
/// measured). Powered again, the servo lifts it back to its target.
#[test]
fn a_limp_servo_creeps_down_at_the_back_emf_rate_and_a_powered_one_lifts_it_back() {
    for &engine in engines() {
        let config = WorldConfig {
            gravity: 9.81,
            ..bench_config(engine)
        };
        let mut w = world(&single(), &config);
        w.set_limp(0, true);
        run(&mut w, 50, |_, _| (0.0, 0.0));
        // Positive angles turn the lever's +x towards -z: down.
        let angle = w.joint_angle(0);
        let torque = config.lever_mass * 9.81 * LEVER_LENGTH / 2.0 * angle.cos();
        let terminal = torque / config.servo.back_emf_damping();
        let rate = w.joint_rate(0);
        assert!(
            angle > 0.0 && (rate / terminal - 1.0).abs() < 0.05,
            "{engine}: {rate} vs {terminal} rad/s"
        );
        w.set_limp(0, false);
        run(&mut w, 100, |_, _| (0.0, 0.0));
        let back = w.joint_angle(0);
        assert!(back.abs() < 0.01, "{engine}: lifted to {back}");
    }
}
