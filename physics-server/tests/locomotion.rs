//! A snake driven by a travelling wave crawls; without a wave it stays put; in every engine
//! built in.
mod common;
use common::*;
use physics_server::{EngineKind, RobotWorld, WorldConfig};
use std::f64::consts::PI;

/// Runs 10 s of `target_i = amp sin(pi t - i phi)` (2 s period, the CPG's) with its exact rate on a
/// 5-module snake (hinges horizontal: vertical bending waves), returning the world.
fn crawl(engine: EngineKind, amp: f64) -> RobotWorld {
    let r = snake(5);
    let mut w = world(&r, &on(engine, WorldConfig::default()));
    let phi = 2.0 * PI / 5.0;
    run(&mut w, 1000, |i, t| {
        let th = PI * t - i as f64 * phi;
        (amp * th.sin(), amp * PI * th.cos())
    });
    w
}

/// A 0.5 rad travelling wave moves the snake's root well over 5 cm in 10 s (measured 0.27-0.28 m),
/// along the snake's axis (sideways drift under a tenth of the progress), and never pushes it into
/// the ground by more than 1 mm.
#[test]
fn a_snake_with_a_travelling_wave_crawls() {
    for &engine in engines() {
        let w = crawl(engine, 0.5);
        let [x, y] = w.root_pose().planar();
        let distance = x.hypot(y);
        // The figure of docs/model.md's engine table (`--nocapture` shows it).
        eprintln!("{engine}: the snake crawled {distance:.3} m in 10 s");
        assert!(distance > 0.05, "{engine}: moved {distance} m");
        assert!(
            y.abs() < 0.1 * distance,
            "{engine}: drifted sideways {y} m of {distance} m"
        );
        assert!(w.lowest_point() > -1e-3, "{engine}: sank");
    }
}

/// With zero amplitude the same snake stays within 3 mm of where it started.
#[test]
fn a_snake_with_zero_amplitude_stays_put() {
    for &engine in engines() {
        let w = crawl(engine, 0.0);
        let [x, y] = w.root_pose().planar();
        assert!(x.hypot(y) < 3e-3, "{engine}: moved {} m", x.hypot(y));
    }
}
