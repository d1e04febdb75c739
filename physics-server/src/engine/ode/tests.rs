//! The ODE engine's own checks: the binding's conventions (hinge sign, initial angle, centre of
//! mass at the body's origin) and its determinism across threads.

use crate::config::WorldConfig;
use crate::world::RobotWorld;
use protocol::Robot;
use protocol::scenario::EngineKind;

const LIMB: &str = r#"
name = "limb"
[[module]]
id = "root"
energy = 0.2
[[module]]
id = "a"
parent = "root"
face = "lever_front"
angle = 0.6
energy = 0.2
phase = 0.0
[[module]]
id = "b"
parent = "a"
face = "body_left"
rotation = 1
angle = -0.4
energy = 0.2
phase = 0.0
"#;

fn ode() -> WorldConfig {
    WorldConfig {
        engine: EngineKind::Ode,
        ..WorldConfig::default()
    }
}

#[test]
fn the_built_world_reads_each_modules_initial_angle_and_pose() {
    let robot = Robot::from_toml(LIMB, None).expect("valid");
    let ode = RobotWorld::build(&robot, &ode()).expect("builds");
    let rapier = RobotWorld::build(&robot, &WorldConfig::default()).expect("builds");
    for (i, m) in robot.modules.iter().enumerate() {
        assert!(
            (ode.joint_angle(i) - m.angle).abs() < 1e-9,
            "{i}: {} vs {}",
            ode.joint_angle(i),
            m.angle
        );
        let (a, b) = (ode.module_pose(i).unwrap(), rapier.module_pose(i).unwrap());
        for k in 0..3 {
            assert!(
                (a.position[k] - b.position[k]).abs() < 1e-6,
                "{i}: {a:?} {b:?}"
            );
        }
    }
    assert!(ode.lowest_point().abs() < 1e-9);
    let (mut a, mut b) = (vec![Default::default(); 6], vec![Default::default(); 6]);
    ode.part_poses(&mut a);
    rapier.part_poses(&mut b);
    for (p, q) in a.iter().zip(&b) {
        let p: &protocol::pose::Pose = p;
        for k in 0..3 {
            assert!((p.position[k] - q.position[k]).abs() < 1e-6, "{p:?} {q:?}");
        }
    }
}

#[test]
fn a_servo_turns_its_lever_the_way_it_is_told() {
    let robot = Robot::from_toml(LIMB, None).expect("valid");
    let config = WorldConfig {
        fixed_root: true,
        ground: false,
        gravity: 0.0,
        ..ode()
    };
    let mut w = RobotWorld::build(&robot, &config).expect("builds");
    w.set_setpoint(0, 0.5, 0.0);
    for _ in 0..50 {
        w.step_tick();
    }
    assert!(
        (w.joint_angle(0) - 0.5).abs() < 0.02,
        "{}",
        w.joint_angle(0)
    );
    assert!(w.joint_rate(0).abs() < 0.2, "{}", w.joint_rate(0));
}

#[test]
fn two_worlds_stepped_in_two_threads_at_once_stay_identical() {
    let run = || {
        let robot = Robot::from_toml(LIMB, None).expect("valid");
        let mut w = RobotWorld::build(&robot, &ode()).expect("builds");
        for t in 0..200 {
            for m in 0..3 {
                w.set_setpoint(m, 0.5 * (0.03 * t as f64 + m as f64).sin(), 0.0);
            }
            w.step_tick();
        }
        (w.root_pose(), w.joint_angle(2))
    };
    let a = std::thread::spawn(run);
    let b = std::thread::spawn(run);
    let (a, b) = (a.join().expect("runs"), b.join().expect("runs"));
    assert_eq!(a.0.position, b.0.position);
    assert_eq!(a.1.to_bits(), b.1.to_bits());
}
