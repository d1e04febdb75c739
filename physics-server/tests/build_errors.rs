//! Robots and configurations that cannot be simulated are refused with a named culprit.
mod common;
use common::*;
use physics_server::{BuildError, RobotWorld, WorldConfig};

#[test]
fn a_module_docked_into_its_parents_raised_lever_is_refused() {
    // The root's lever turned 90 degrees up occupies the space above its body, where the
    // child docked on the body's top face would also be.
    let r = robot(
        "clash",
        &[
            Spec {
                id: "root",
                parent: None,
                face: "",
                rotation: 0,
                angle: -1.5,
            },
            Spec {
                id: "top",
                parent: Some("root"),
                face: "body_top",
                rotation: 0,
                angle: 0.0,
            },
        ],
    );
    let err = RobotWorld::build(&r, &WorldConfig::default())
        .err()
        .expect("refused");
    assert!(matches!(err, BuildError::Interpenetration { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("root") && text.contains("top") && text.contains("lever"),
        "{text}"
    );
}

#[test]
fn docked_faces_that_merely_touch_are_accepted() {
    // Every side face of a module carries a child: they touch their parent but not each other.
    let r = robot(
        "star",
        &[
            Spec {
                id: "hub",
                parent: None,
                face: "",
                rotation: 0,
                angle: 0.0,
            },
            Spec {
                id: "l",
                parent: Some("hub"),
                face: "body_left",
                rotation: 1,
                angle: 0.0,
            },
            Spec {
                id: "r",
                parent: Some("hub"),
                face: "body_right",
                rotation: 3,
                angle: 0.0,
            },
            Spec {
                id: "f",
                parent: Some("hub"),
                face: "lever_front",
                rotation: 0,
                angle: 0.0,
            },
            Spec {
                id: "t",
                parent: Some("hub"),
                face: "body_top",
                rotation: 0,
                angle: 0.0,
            },
        ],
    );
    assert!(RobotWorld::build(&r, &WorldConfig::default()).is_ok());
}

#[test]
fn a_bad_configuration_value_names_its_field() {
    let r = single();
    type Spoil = fn(&mut WorldConfig);
    let cases: [(&str, Spoil); 5] = [
        ("steps_per_tick", |c| c.steps_per_tick = 0),
        ("substeps", |c| c.substeps = 0),
        ("friction", |c| c.friction = -0.1),
        ("servo.max_torque", |c| c.servo.max_torque = f64::NAN),
        ("collision_shrink", |c| c.collision_shrink = 0.01),
    ];
    for (field, spoil) in cases {
        let mut config = WorldConfig::default();
        spoil(&mut config);
        match RobotWorld::build(&r, &config) {
            Err(BuildError::Config { field: f, .. }) => assert_eq!(f, field),
            Err(other) => panic!("{field}: wrong error {other}"),
            Ok(_) => panic!("{field}: accepted"),
        }
    }
}

/// A world asking for an engine this binary was built without is refused, before anything is
/// built, with one sentence naming the command that gets it; every engine built in builds.
#[test]
fn an_engine_the_binary_lacks_is_refused_with_how_to_get_it() {
    let r = single();
    for engine in physics_server::EngineKind::ALL {
        let config = on(engine, WorldConfig::default());
        let built = RobotWorld::build(&r, &config).map(|_| ());
        let checked = RobotWorld::check_assembly(&r, &config);
        if engines().contains(&engine) {
            assert!(built.is_ok() && checked.is_ok(), "{engine}: {built:?}");
            continue;
        }
        for result in [built, checked] {
            let err = result.expect_err("refused").to_string();
            let how = match engine {
                physics_server::EngineKind::Ode => "then build with --features ode",
                _ => "scripts/fetch-mujoco.sh, then build with --features mujoco",
            };
            assert!(err.contains(engine.name()) && err.contains(how), "{err}");
        }
    }
    assert_eq!(engines()[0], physics_server::EngineKind::Rapier);
}
