//! A built robot starts where its description says and rests on the ground, in every engine
//! built in.
mod common;
use common::*;
use physics_server::WorldConfig;

/// A bent three-module chain: every joint away from zero, both signs.
fn bent() -> protocol::Robot {
    robot(
        "bent",
        &[
            Spec {
                id: "a",
                parent: None,
                face: "",
                rotation: 0,
                angle: 0.4,
            },
            Spec {
                id: "b",
                parent: Some("a"),
                face: "lever_front",
                rotation: 0,
                angle: -0.3,
            },
            Spec {
                id: "c",
                parent: Some("b"),
                face: "lever_front",
                rotation: 1,
                angle: 0.8,
            },
        ],
    )
}

#[test]
fn a_built_robot_starts_at_its_initial_joint_angles() {
    for (&engine, r) in every_engine([bent(), eleven()]) {
        let w = world(&r, &on(engine, WorldConfig::default()));
        let mut angles = vec![0.0; w.module_count()];
        w.joint_angles(&mut angles);
        for (m, a) in r.modules.iter().zip(&angles) {
            // Rapier stores poses in f32: 1e-6 rad is a few f32 ulps of the angle.
            let id = &m.id;
            assert!(
                (a - m.angle).abs() < 1e-6,
                "{engine} {id}: {a} vs {}",
                m.angle
            );
        }
        assert_eq!(w.module_count(), r.modules.len());
        assert_eq!(w.time(), 0.0);
    }
}

#[test]
fn a_built_robot_touches_the_ground_with_its_lowest_point() {
    for (&engine, r) in every_engine([single(), bent(), eleven()]) {
        let w = world(&r, &on(engine, WorldConfig::default()));
        assert!(
            w.lowest_point().abs() < 1e-6,
            "{engine} {}: {}",
            r.name,
            w.lowest_point()
        );
        let root = w.root_pose();
        assert_eq!(root.planar(), [0.0, 0.0]);
        assert_eq!(root.heading(), 0.0);
    }
}

/// After settling 1 s with every servo holding its initial angle, the lowest point stays within
/// 1 mm of the ground (no sinking). A robot built flat (every part's bottom on the ground) has not
/// slid and its joints still hold; a bent one may tip onto a stable side, but never sinks.
#[test]
fn a_resting_robot_neither_sinks_nor_slides() {
    let robots = [
        (single(), true),
        (snake(5), true),
        (eleven(), true),
        (bent(), false),
    ];
    for (&engine, (r, flat)) in every_engine(robots) {
        let mut w = world(&r, &on(engine, WorldConfig::default()));
        let start = w.root_pose();
        let mut lowest = f64::INFINITY;
        for _ in 0..100 {
            run(&mut w, 1, |m, _| (r.modules[m].angle, 0.0));
            lowest = lowest.min(w.lowest_point());
        }
        let end = w.root_pose();
        assert!(lowest > -1e-3, "{engine} {} sank to {lowest} m", r.name);
        assert!(
            w.lowest_point().abs() < 1e-3,
            "{engine} {} ends at {} m",
            r.name,
            w.lowest_point()
        );
        if !flat {
            continue;
        }
        let slid = (end.position[0] - start.position[0]).hypot(end.position[1] - start.position[1]);
        assert!(slid < 2e-3, "{engine} {} slid {slid} m", r.name);
        for (i, m) in r.modules.iter().enumerate() {
            // The eleven-module robot's limbs are 5 mm taller than its spine (the side faces turn
            // the 50 mm width vertical), so the spine's ends droop onto the ground by about
            // 2.5 mm / 47 mm = 0.05 rad against the 5 N m/rad servos; nothing else should move.
            let droop = w.joint_angle(i) - m.angle;
            assert!(droop.abs() < 0.08, "{engine} {} {}: {droop}", r.name, m.id);
        }
    }
}

#[test]
fn time_advances_by_one_tick_per_step() {
    let mut w = world(&single(), &WorldConfig::default());
    for _ in 0..100 {
        w.step_tick();
    }
    assert_eq!(w.ticks(), 100);
    assert!((w.time() - 1.0).abs() < 1e-12);
}

#[test]
fn module_frames_follow_the_docking_chain() {
    for &engine in engines() {
        let w = world(&snake(3), &on(engine, WorldConfig::default()));
        let root = w.root_pose();
        for i in 0..3 {
            let p = w.module_pose(i).expect("in range");
            // Straight chain: each module frame 94 mm further along +x, same height and heading.
            let dx = p.position[0] - root.position[0];
            assert!(
                (dx - 0.094 * i as f64).abs() < 1e-5,
                "{engine}: module {i} at {dx}"
            );
            assert!((p.position[2] - root.position[2]).abs() < 1e-6);
            assert!(p.heading().abs() < 1e-6);
        }
        assert!(w.module_pose(3).is_none());
    }
}

/// Every engine built in with each of `items`.
fn every_engine<T: Clone, const N: usize>(
    items: [T; N],
) -> impl Iterator<Item = (&'static physics_server::EngineKind, T)> {
    engines()
        .iter()
        .flat_map(move |e| items.clone().into_iter().map(move |item| (e, item)))
}
