//! The MJCF export (`yamor export --mjcf`) of a library robot: the paper's 11-DOF robot is 13
//! modules (11 oscillating, a rigid head and tail), so 14 bodies (the root's body and 13 levers),
//! 13 hinges, 13 servo actuators and 13 x 0.25 kg; so is the robot close to the paper's Fig. 2
//! (robots/fig2.toml), whose limbs are docked otherwise.

use physics_server::WorldConfig;
use physics_server::mjcf::export;
use protocol::Robot;
use std::path::Path;

const MODULES: usize = 13;

fn library(name: &str) -> Robot {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../robots/{name}.toml"));
    Robot::load(&file).expect("the library robot loads")
}

fn eleven() -> Robot {
    library("eleven")
}

/// Every number of `attribute="..."` in the document's elements named `element`.
fn attribute_sum(xml: &str, element: &str, attribute: &str) -> f64 {
    let key = format!(" {attribute}=\"");
    xml.split(&format!("<{element} "))
        .skip(1)
        .filter_map(|e| {
            let e = &e[..e.find('>').expect("closed")];
            let at = e.find(&key)? + key.len();
            let value = &e[at..at + e[at..].find('"').expect("quoted")];
            Some(value.parse::<f64>().expect("a number"))
        })
        .sum()
}

#[test]
fn the_exports_of_eleven_and_fig2_have_their_bodies_hinges_actuators_and_mass() {
    for robot in [eleven(), library("fig2")] {
        assert_export_has_every_module(&robot);
    }
}

fn assert_export_has_every_module(robot: &Robot) {
    assert_eq!(robot.modules.len(), MODULES);
    let config = WorldConfig::default();
    let model = export(robot, &config).expect("exports");
    assert_eq!(
        (model.bodies, model.hinges, model.actuators),
        (MODULES + 1, MODULES, MODULES)
    );
    let xml = &model.xml;
    assert_eq!(xml.matches("<body ").count(), MODULES + 1);
    assert_eq!(xml.matches("type=\"hinge\"").count(), MODULES);
    assert_eq!(xml.matches("<freejoint").count(), 1);
    assert_eq!(xml.matches("<general ").count(), MODULES);
    let mass = MODULES as f64 * protocol::geometry::MODULE_MASS;
    assert!((attribute_sum(xml, "geom", "mass") - mass).abs() < 1e-12);
    assert!((model.mass - mass).abs() < 1e-12);
}

#[test]
fn every_servo_actuator_is_limited_to_the_stall_torque() {
    let config = WorldConfig::default();
    let model = export(&eleven(), &config).expect("exports");
    let range = format!(
        "forcerange=\"{} {}\"",
        -config.servo.max_torque, config.servo.max_torque
    );
    assert_eq!(model.xml.matches(&range).count(), MODULES);
}

/// MuJoCo itself compiles the export into the same numbers.
#[cfg(feature = "mujoco")]
#[test]
fn mujoco_compiles_the_exports_of_eleven_and_fig2_into_their_bodies_joints_and_mass() {
    for robot in [eleven(), library("fig2")] {
        let model = export(&robot, &WorldConfig::default()).expect("exports");
        let m = mujoco_rs::prelude::MjModel::from_xml_string(&model.xml).expect("MuJoCo loads it");
        let f = m.ffi();
        // The world body, and the free joint besides the hinges.
        assert_eq!(f.nbody as usize, MODULES + 2);
        assert_eq!(f.njnt as usize, MODULES + 1);
        assert_eq!(f.nu as usize, MODULES);
        assert_eq!(f.nv as usize, MODULES + 6);
        let mass = MODULES as f64 * protocol::geometry::MODULE_MASS;
        assert!((m.totalmass() - mass).abs() < 1e-9, "{}", m.totalmass());
    }
}
