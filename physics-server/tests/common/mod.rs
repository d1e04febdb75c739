//! Test robots and helpers shared by the integration tests.
#![allow(dead_code)]

use physics_server::{EngineKind, RobotWorld, WorldConfig};
use protocol::Robot;

/// Every engine this build has, rapier first: each physical truth is asserted in every one
/// (`cargo test -p physics-server --features mujoco` runs them under both).
pub fn engines() -> &'static [EngineKind] {
    physics_server::engines_built_in()
}

/// `config` with its physics stepped by `engine`.
pub fn on(engine: EngineKind, config: WorldConfig) -> WorldConfig {
    WorldConfig { engine, ..config }
}

/// One module line of a robot file; the first module is the root.
pub struct Spec<'a> {
    pub id: &'a str,
    pub parent: Option<&'a str>,
    pub face: &'a str,
    pub rotation: u8,
    pub angle: f64,
}

/// Resolves a robot from module specs (every module oscillating, E = 0.2, phase 0).
pub fn robot(name: &str, specs: &[Spec]) -> Robot {
    let mut text = format!("name = \"{name}\"\n");
    for s in specs {
        text.push_str(&format!(
            "[[module]]\nid = \"{}\"\nangle = {}\nenergy = 0.2\n",
            s.id, s.angle
        ));
        if let Some(p) = s.parent {
            text.push_str(&format!(
                "parent = \"{p}\"\nface = \"{}\"\nrotation = {}\nphase = 0.0\n",
                s.face, s.rotation
            ));
        }
    }
    Robot::from_toml(&text, None).expect("test robot is valid")
}

/// A chain of `n` modules docked lever_front -> body_back, all straight (angle 0).
pub fn snake(n: usize) -> Robot {
    let ids: Vec<String> = (0..n).map(|i| format!("m{i}")).collect();
    let specs: Vec<Spec> = (0..n)
        .map(|i| Spec {
            id: &ids[i],
            parent: (i > 0).then(|| ids[i - 1].as_str()),
            face: "lever_front",
            rotation: 0,
            angle: 0.0,
        })
        .collect();
    robot("snake", &specs)
}

/// One module alone.
pub fn single() -> Robot {
    robot(
        "single",
        &[Spec {
            id: "m",
            parent: None,
            face: "",
            rotation: 0,
            angle: 0.0,
        }],
    )
}

/// 11 modules: a spine of 5 docked lever_front -> body_back, three limbs of 2 modules each
/// docked on spine side faces (left and right of spine module 1, left of spine module 3).
pub fn eleven() -> Robot {
    let mut specs = Vec::new();
    let spine = ["s0", "s1", "s2", "s3", "s4"];
    for (i, id) in spine.iter().enumerate() {
        specs.push(Spec {
            id,
            parent: (i > 0).then(|| spine[i - 1]),
            face: "lever_front",
            rotation: 0,
            angle: 0.0,
        });
    }
    let limbs = [
        ("a", "s1", "body_left"),
        ("b", "s1", "body_right"),
        ("c", "s3", "body_left"),
    ];
    let names: Vec<(String, String)> = limbs
        .iter()
        .map(|(l, _, _)| (format!("{l}0"), format!("{l}1")))
        .collect();
    for ((_, parent, face), (first, second)) in limbs.iter().zip(&names) {
        specs.push(Spec {
            id: first,
            parent: Some(parent),
            face,
            rotation: 1,
            angle: 0.0,
        });
        specs.push(Spec {
            id: second,
            parent: Some(first),
            face: "lever_front",
            rotation: 0,
            angle: 0.0,
        });
    }
    robot("eleven", &specs)
}

/// Builds a world, panicking with the error on failure.
pub fn world(robot: &Robot, config: &WorldConfig) -> RobotWorld {
    RobotWorld::build(robot, config).unwrap_or_else(|e| panic!("build failed: {e}"))
}

/// Steps `ticks` ticks with the given setpoint function `(module, time at tick start) -> (target, rate)`.
pub fn run(
    world: &mut RobotWorld,
    ticks: usize,
    mut setpoint: impl FnMut(usize, f64) -> (f64, f64),
) {
    for _ in 0..ticks {
        let t = world.time();
        for m in 0..world.module_count() {
            let (target, rate) = setpoint(m, t);
            world.set_setpoint(m, target, rate);
        }
        world.step_tick();
    }
}
