//! A scenario's `[world]` section changes what it should: checked against statics and
//! conservation laws, not against earlier output, in every engine built in.
mod common;
use common::*;
use physics_server::{RobotWorld, WorldConfig};
use protocol::geometry::MODULE_MASS;
use protocol::scenario::WorldSection;

fn section(text: &str) -> WorldSection {
    let world: WorldSection = toml::from_str(text).expect("parses");
    world.validate(60.0).expect("valid");
    world
}

/// A chain of four modules held out horizontally from a fixed root body, no ground: the root's
/// hinge carries its own lever and the three modules beyond it, a moment of
/// 9.81 m/s^2 x 0.1516 kg m = 1.49 N m while the chain is horizontal (less as it droops), more
/// than the 0.73 N m servo can give and well within a 3 N m servo. The weaker servo's joint sags
/// far; the stronger one holds the chain within the PD law's static error (torque / stiffness =
/// 1.49 / 5 = 0.3 rad at most; MuJoCo's hinge settles at 0.252 rad where its actuator gives
/// k e = 1.26 N m, rapier's at 0.240 rad).
#[test]
fn a_stronger_servo_lifts_a_limb_that_the_default_cannot() {
    for &engine in engines() {
        let default = held_limb(engine, "", None);
        let strong = held_limb(engine, "[servo]\nstall_torque = 3.0", None);
        assert!(
            default > 0.5,
            "{engine}: the 0.73 N m servo holds the limb at {default} rad"
        );
        assert!(strong < 0.3, "{engine}: the 3 N m servo sags {strong} rad");
    }
}

/// The same limb with its root joint locked at 0 (a failed module "set rigid"): the lock holds
/// the 1.2 N m the servo cannot, within 0.01 rad (a lock at least 120 N m/rad stiff).
#[test]
fn a_locked_joint_holds_the_limb_its_servo_cannot() {
    for &engine in engines() {
        let locked = held_limb(engine, "", Some(0.0));
        assert!(
            locked < 0.01,
            "{engine}: the locked joint gave {locked} rad"
        );
    }
}

/// A chain of four modules held out horizontally from a fixed root body (no ground) under the
/// world of `text`, every servo aiming at 0 for 3 s and the root's joint locked at `lock`:
/// how far the root's joint sagged, rad.
fn held_limb(engine: physics_server::EngineKind, text: &str, lock: Option<f64>) -> f64 {
    let config = WorldConfig {
        fixed_root: true,
        ground: false,
        ..on(engine, WorldConfig::from_section(&section(text)))
    };
    let mut world = RobotWorld::build(&snake(4), &config).expect("builds");
    world.set_locked(0, lock);
    for _ in 0..300 {
        for i in 0..4 {
            world.set_setpoint(i, 0.0, 0.0);
        }
        world.step_tick();
    }
    world.joint_angle(0).abs()
}

/// The centre of mass of every part, from the recorded part poses and the configured masses.
fn centre_of_mass(world: &RobotWorld, config: &WorldConfig) -> [f64; 2] {
    let mut poses = vec![protocol::pose::Pose::default(); 2 * world.module_count()];
    world.part_poses(&mut poses);
    let (mut x, mut y, mut m) = (0.0, 0.0, 0.0);
    for (k, pose) in poses.iter().enumerate() {
        let mass = if k % 2 == 0 {
            config.body_mass
        } else {
            config.lever_mass
        };
        x += mass * pose.position[0];
        y += mass * pose.position[1];
        m += mass;
    }
    [x / m, y / m]
}

/// On frictionless ground no horizontal force acts on the robot, so its centre of mass, at
/// rest at the start, stays where it is however the joints move (momentum conservation); with
/// the default friction the same wave carries it forward.
#[test]
fn without_friction_the_centre_of_mass_does_not_move_horizontally() {
    for &engine in engines() {
        let ice = travel(engine, "friction = 0.0");
        let floor = travel(engine, "");
        assert!(
            ice < 2e-3,
            "{engine}: the centre of mass drifted {ice} m on ice"
        );
        assert!(
            floor > 0.05,
            "{engine}: the wave carried the robot only {floor} m"
        );
    }
}

/// How far a 5-module snake's centre of mass moves in the ground plane in 5 s of a travelling
/// wave (0.5 rad, 2 s period) in the world of `text`, m.
fn travel(engine: physics_server::EngineKind, text: &str) -> f64 {
    let config = on(engine, WorldConfig::from_section(&section(text)));
    let robot = snake(5);
    let mut world = RobotWorld::build(&robot, &config).expect("builds");
    let start = centre_of_mass(&world, &config);
    for k in 0..500 {
        let t = k as f64 * 0.01;
        for i in 0..5 {
            let phase = std::f64::consts::PI * t - 1.25 * i as f64;
            let rate = 0.5 * std::f64::consts::PI * phase.cos();
            world.set_setpoint(i, 0.5 * phase.sin(), rate);
        }
        world.step_tick();
    }
    let end = centre_of_mass(&world, &config);
    (end[0] - start[0]).hypot(end[1] - start[1])
}

/// The body/lever split moves mass between the parts and keeps the module's total.
#[test]
fn the_mass_split_keeps_the_module_mass() {
    let config = WorldConfig::from_section(&section("body_mass_fraction = 0.5"));
    assert!((config.body_mass - 0.5 * MODULE_MASS).abs() < 1e-12);
    assert!((config.body_mass + config.lever_mass - MODULE_MASS).abs() < 1e-12);
    let back = config.to_section(&[]);
    assert_eq!(back.body_mass_fraction, Some(0.5));
    // The recorded world.toml rebuilds the same world (the masses to round-off).
    let today = WorldConfig::default();
    let rebuilt = WorldConfig::from_section(&today.to_section(&[]));
    assert!((rebuilt.body_mass - today.body_mass).abs() < 1e-12);
    assert!((rebuilt.lever_mass - today.lever_mass).abs() < 1e-12);
    assert_eq!(
        WorldConfig {
            body_mass: today.body_mass,
            lever_mass: today.lever_mass,
            ..rebuilt
        },
        today
    );
}

/// A falling module under a changed gravity: the free fall of its first 10 ms follows
/// z = g t^2 / 2 for the gravity in force.
#[test]
fn a_gravity_change_takes_effect_at_once() {
    for &engine in engines() {
        let config = WorldConfig {
            ground: false,
            ..on(engine, WorldConfig::default())
        };
        let mut world = RobotWorld::build(&snake(1), &config).expect("builds");
        world.set_gravity(2.0);
        let z0 = world.root_pose().position[2];
        for _ in 0..10 {
            world.step_tick();
        }
        let fall = z0 - world.root_pose().position[2];
        let expected = 0.5 * 2.0 * 0.1f64.powi(2);
        assert!(
            (fall - expected).abs() < 0.05 * expected,
            "{engine}: fell {fall} m in 0.1 s, expected {expected} m"
        );
    }
}

/// `[world.mujoco]` sets the MuJoCo engine's numerics, and a MuJoCo run's recorded world
/// (`to_section`, what world.toml holds) reads back to the same numerics; a rapier world records
/// no MuJoCo section, so a rapier run's world.toml is what it was.
#[test]
fn the_mujoco_section_reaches_the_world_and_a_recorded_world_reads_back_the_same_numerics() {
    let world = section(
        "engine = \"mujoco\"\n[mujoco]\nstep = 0.001\nintegrator = \"implicit\"\ncontact_time = 0.02",
    );
    let config = WorldConfig::from_section(&world);
    assert_eq!(config.mujoco.step, 0.001);
    assert_eq!(config.mujoco.contact_time, 0.02);
    assert_eq!(
        config.mujoco.integrator,
        protocol::scenario::Integrator::Implicit
    );
    let back = WorldConfig::from_section(&config.to_section(&[]));
    assert_eq!((back.engine, back.mujoco), (config.engine, config.mujoco));
    let rapier = WorldConfig::default().to_section(&[]);
    assert_eq!(rapier.mujoco, None);
}
