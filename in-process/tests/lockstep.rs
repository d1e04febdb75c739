//! The in-process simulation: determinism, and the library robots' gaits.

use in_process::{SimConfig, Simulation};
use physics_server::telemetry::TelemetryWriter;
use protocol::Robot;
use std::path::Path;

fn library(name: &str) -> Robot {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots")
        .join(format!("{name}.toml"));
    Robot::load(&path).expect("library robot is valid")
}

/// Runs `ticks` ticks and returns the telemetry CSV.
fn telemetry(robot: &Robot, seed: u64, ticks: u64) -> String {
    let config = SimConfig {
        seed,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(robot.clone(), &config).expect("builds");
    let mut writer = TelemetryWriter::new(Vec::new(), robot).expect("header");
    for _ in 0..ticks {
        writer.write(sim.step()).expect("in memory");
    }
    String::from_utf8(writer.finish().expect("in memory")).expect("utf-8")
}

/// Root displacement along x over the second half of `seconds`, divided by that half, m/s.
fn settled_speed(robot: &Robot, seed: u64, seconds: f64) -> (f64, f64) {
    let config = SimConfig {
        seed,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(robot.clone(), &config).expect("builds");
    let ticks = (seconds * 100.0) as u64;
    let mut half = [0.0; 3];
    for k in 0..ticks {
        let row = sim.step();
        if k == ticks / 2 {
            half = row.root.position;
        }
    }
    let end = sim.world().root_pose().position;
    let dt = seconds / 2.0;
    ((end[0] - half[0]) / dt, (end[1] - half[1]) / dt)
}

#[test]
fn two_runs_with_the_same_seed_give_bit_identical_telemetry() {
    let robot = library("eleven");
    let a = telemetry(&robot, 42, 300);
    let b = telemetry(&robot, 42, 300);
    assert_eq!(a.lines().count(), 301);
    assert!(a == b, "same seed, different telemetry");
}

#[test]
fn two_seeds_give_different_transients() {
    let robot = library("quadruped");
    let a = telemetry(&robot, 1, 100);
    let b = telemetry(&robot, 2, 100);
    let row = |t: &str, k: usize| t.lines().nth(k).map(str::to_owned);
    assert_eq!(row(&a, 0), row(&b, 0), "same header");
    assert_ne!(row(&a, 1), row(&b, 1), "initial oscillator states differ");
    assert_ne!(row(&a, 100), row(&b, 100), "transients differ");
}

/// Each library robot's hand-set gait moves it forward (+x) at a plausible speed: between 1 cm/s
/// and 0.5 m/s (the paper's evolved robots reach 0.14-0.44 m/s), with little sideways drift.
#[test]
fn every_library_robot_walks_forward_with_its_gait() {
    for name in ["snake", "crawler", "quadruped", "eleven", "fig2"] {
        let robot = library(name);
        let (forward, sideways) = settled_speed(&robot, 7, 20.0);
        println!("{name}: forward {forward:.4} m/s, sideways {sideways:.4} m/s");
        assert!(
            (0.01..0.5).contains(&forward),
            "{name}: forward speed {forward} m/s"
        );
        assert!(
            sideways.abs() < forward.abs(),
            "{name}: sideways {sideways} m/s vs forward {forward} m/s"
        );
    }
}

/// Root travel in the ground plane between 1 s (after settling onto the ground) and 11 s, m.
fn travel(robot: &Robot) -> f64 {
    let mut sim = Simulation::new(robot.clone(), &SimConfig::default()).expect("builds");
    for _ in 0..100 {
        sim.step();
    }
    let start = sim.world().root_pose().position;
    for _ in 0..1000 {
        sim.step();
    }
    let end = sim.world().root_pose().position;
    (end[0] - start[0]).hypot(end[1] - start[1])
}

/// With every amplitude near zero (E = 1e-4 rad^2, 0.01 rad) the joints barely move and the
/// robot stays put: over 10 s its root travels less than 2 cm and less than a tenth of what
/// its gait covers. Not zero: Eq. 2 with so small an E pulls v to zero at once but x only creeps
/// towards the tiny cycle (d(x^2)/dt ~ -2 E / tau), so the joints hold their random initial x0 for
/// minutes, and a robot resting on splayed limbs creeps under rapier's soft contacts, up to about
/// 1.5 mm/s while it settles (docs/model.md).
#[test]
fn with_all_amplitudes_near_zero_a_robot_stays_put() {
    for name in ["snake", "crawler", "quadruped", "eleven", "fig2"] {
        let robot = library(name);
        let walked = travel(&robot);
        let mut still = robot.clone();
        for m in &mut still.modules {
            m.energy = 1e-4;
        }
        let crept = travel(&still);
        println!("{name}: gait {walked:.4} m, amplitudes near zero {crept:.5} m in 10 s");
        assert!(
            crept < 0.02,
            "{name} moved {crept} m with amplitudes near zero"
        );
        assert!(
            crept < 0.1 * walked,
            "{name} moved {crept} m with amplitudes near zero, {walked} m with its gait"
        );
    }
}
