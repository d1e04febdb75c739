//! The terrain of a scenario's `[world.terrain]`: a slope against the analytic friction
//! threshold, the heightfield and the steps against their height formula, in every engine built
//! in.
mod common;
use common::*;
use physics_server::{EngineKind, RobotWorld, ServerCore, WorldConfig};
use protocol::scenario::{WorldChange, WorldSection};

fn config(text: &str) -> WorldConfig {
    let world: WorldSection = toml::from_str(text).expect("parses");
    world.validate(60.0).expect("valid");
    WorldConfig::from_section(&world)
}

/// The world of `text` stepped by `engine`.
fn config_on(engine: EngineKind, text: &str) -> WorldConfig {
    on(engine, config(text))
}

/// Runs a single module, its servo holding 0, for `ticks` ticks; returns its root's position
/// every tick (ground frame).
fn trace(config: &WorldConfig, ticks: usize) -> Vec<[f64; 3]> {
    let mut world = RobotWorld::build(&single(), config).expect("builds");
    (0..ticks)
        .map(|_| {
            world.set_setpoint(0, 0.0, 0.0);
            world.step_tick();
            world.root_pose().position
        })
        .collect()
}

/// A block on a slope of angle `a` slides when its friction coefficient is below `tan a` and
/// holds above it; sliding, it accelerates at `g (sin a - mu cos a)`. On 10 degrees
/// (tan = 0.176): mu = 0.1 leaves a net downhill pull of 0.075 g (0.74 m/s^2), and mu = 0.3
/// holds with a margin of 0.12 g, 1.7 times the load. Both margins are far wider than what a
/// discretised friction law could shift (a friction pyramid instead of a cone is at most
/// sqrt 2 off, which would still leave mu = 0.1 below the threshold: 0.14 < 0.176). From rest at
/// t = 0, the slide between 1 s and 2 s is a (2^2 - 1^2) / 2 = 1.5 a = 1.11 m; we allow 10 % for
/// the contact's settling in the first ticks. Holding, the module creeps less than 1 mm in 2 s.
#[test]
fn on_a_10_degree_slope_a_resting_module_slides_at_friction_0_1_and_holds_at_0_3() {
    let a = 10f64.to_radians();
    let g = 9.81;
    for &engine in engines() {
        let slide = trace(
            &config_on(engine, "friction = 0.1\n[terrain]\nslope = 10.0"),
            200,
        );
        let hold = trace(
            &config_on(engine, "friction = 0.3\n[terrain]\nslope = 10.0"),
            200,
        );
        let expected = 1.5 * g * (a.sin() - 0.1 * a.cos());
        let moved = slide[99][0] - slide[199][0];
        assert!(
            (moved - expected).abs() < 0.1 * expected,
            "{engine}: slid {moved} m downhill between 1 and 2 s, expected {expected} m"
        );
        assert!(
            slide[199][1].abs() < 0.01 * moved,
            "{engine}: slid sideways {}",
            slide[199][1]
        );
        let creep = (hold[199][0] - hold[0][0]).hypot(hold[199][1] - hold[0][1]);
        assert!(creep < 1e-3, "{engine}: crept {creep} m at friction 0.3");
    }
}

/// The module's root height above flat ground once settled under `engine`, m.
fn flat_rest_height(engine: EngineKind) -> f64 {
    trace(&on(engine, WorldConfig::default()), 100)[99][2]
}

/// A module dropped on the heightfield at several places comes to rest with its root at the
/// formula's height under it plus its rest height on flat ground. The tolerance adds what the
/// formula and a box resting on a curved surface can differ by: the heightfield's chords (at
/// most 0.039 A, `SAMPLES_PER_WAVELENGTH`), the sag of a 0.1 m long box over a hollow of
/// curvature up to 2 A k^2 (kappa L^2 / 2 with L = 0.05 m), the tilt (z0 theta^2 / 2 with the
/// steepest gradient theta = 2 A k) and the contact's 0.2 mm penetration. With A = 2 cm and a
/// 2 m wavelength that is 0.78 + 0.49 + 0.18 + 0.2 = 1.7 mm against heights of up to 40 mm.
#[test]
fn a_module_dropped_on_the_rough_ground_rests_at_the_formula_height_under_it() {
    let (amplitude, wavelength) = (0.02, 2.0);
    let rough = config(&format!(
        "[terrain]\nkind = \"rough\"\namplitude = {amplitude}\nwavelength = {wavelength}\n\
         seed = 11\nextent = 4.0"
    ));
    let relief = rough.terrain.relief;
    for &engine in engines() {
        let z0 = flat_rest_height(engine);
        let k = std::f64::consts::TAU / wavelength;
        let (kappa, theta) = (2.0 * amplitude * k * k, 2.0 * amplitude * k);
        let tolerance =
            0.039 * amplitude + kappa * 0.05f64.powi(2) / 2.0 + z0 * theta.powi(2) / 2.0 + 0.2e-3;
        let mut seen = Vec::new();
        for start in [
            [0.0, 0.0],
            [0.7, -0.4],
            [-1.1, 0.9],
            [1.3, 1.2],
            [-0.6, -1.5],
        ] {
            let at = WorldConfig {
                start,
                ..on(engine, rough)
            };
            let rest = trace(&at, 150)[149];
            let expected = relief.height(rest[0], rest[1]) + z0;
            assert!(
                (rest[2] - expected).abs() < tolerance,
                "{engine} at {start:?}: root at z = {} m, the formula gives {expected} m (tolerance {tolerance})",
                rest[2]
            );
            assert!(
                (rest[0] - start[0]).hypot(rest[1] - start[1]) < 0.02,
                "{engine}: the module slid from {start:?} to {rest:?}"
            );
            seen.push(relief.height(rest[0], rest[1]));
        }
        // The places differ in height by far more than the tolerance: the test sees the relief.
        let spread = seen.iter().cloned().fold(f64::MIN, f64::max)
            - seen.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread > 10.0 * tolerance, "{engine}: heights {seen:?}");
    }
}

/// A module placed on a step rests on its top: `height * round(x / spacing)` plus its rest
/// height on flat ground, within the contact's 0.2 mm penetration and the solver's settling.
#[test]
fn a_module_placed_on_the_steps_rests_on_the_step_under_it() {
    let steps = config("[terrain]\nkind = \"steps\"\nheight = 0.02\nspacing = 0.3\nextent = 3.0");
    for &engine in engines() {
        let z0 = flat_rest_height(engine);
        for (x, step) in [(0.0, 0.0), (0.3, 1.0), (0.62, 2.0), (-0.6, -2.0)] {
            let at = WorldConfig {
                start: [x, 0.2],
                ..on(engine, steps)
            };
            let rest = trace(&at, 100)[99];
            let expected = 0.02 * step + z0;
            assert!(
                (rest[2] - expected).abs() < 0.3e-3,
                "{engine} on step {step}: root at {} m, expected {expected} m",
                rest[2]
            );
        }
    }
}

/// A slope change tilts gravity at its tick: on level ice-like ground (friction 0.1) the module
/// stays put until the ground tilts to 10 degrees at tick 100, then slides downhill.
#[test]
fn a_slope_change_takes_effect_at_its_tick_and_the_module_starts_sliding_then() {
    for &engine in engines() {
        let mut core =
            ServerCore::new(&single(), &config_on(engine, "friction = 0.1")).expect("builds");
        core.schedule_world_changes(vec![WorldChange {
            tick: 100,
            friction: None,
            gravity: None,
            slope: Some(10.0),
            slope_direction: Some(90.0),
        }]);
        let mut y = Vec::new();
        for _ in 0..200 {
            let row = core.begin_tick();
            if row.tick == 100 {
                assert_eq!(
                    row.world_changes.len(),
                    1,
                    "the change is in tick 100's row"
                );
            } else {
                assert!(row.world_changes.is_empty());
            }
            y.push(row.root.position[1]);
            core.finish_tick();
        }
        assert!(
            (y[99] - y[0]).abs() < 1e-4,
            "{engine}: moved {} m before the change",
            y[99] - y[0]
        );
        // Uphill is +y: the module slides towards -y, about a t^2 / 2 = 0.37 m in the second after.
        assert!(
            y[199] - y[100] < -0.25,
            "{engine}: slid {} m",
            y[199] - y[100]
        );
        assert_eq!(core.world().config().terrain.slope, 10.0);
    }
}

/// Flat, level ground from the section is exactly today's ground: the same world as the
/// default configuration.
#[test]
fn an_explicit_flat_level_terrain_is_the_default_world() {
    let explicit = config("[terrain]\nkind = \"flat\"\nslope = 0.0\nslope_direction = 0.0");
    assert_eq!(explicit, WorldConfig::default());
}
