//! The robot's initial pose and its split into rigid bodies, in f64, before anything enters rapier.
//!
//! Rigid docking (Velcro) welds a child's body part to the parent part it is docked on, so the
//! rigid bodies are: the root's body part (rigid body 0), plus one rigid body per module lever
//! (rigid body `1 + i` for module `i`), each carrying the body parts of the modules docked on it,
//! and theirs in turn. Module `i`'s hinge joins the rigid body holding its body part to rigid body
//! `1 + i`.
//!
//! Poses are world poses, m and unit quaternions: the root's module frame starts at the origin
//! with the identity orientation, every lever at its module's initial angle, then the whole robot
//! is lifted so that its lowest collision-box corner is at `z = 0`.

use crate::error::BuildError;
use protocol::Robot;
use protocol::geometry::{self, Part};
use rapier3d::na::{Isometry3, Matrix3, Translation3, Vector3};

/// One part (body or lever) of one module.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PartLayout {
    /// The module it belongs to.
    pub module: usize,
    /// Body or lever.
    pub part: Part,
    /// Index of the rigid body carrying it.
    pub rigid_body: usize,
    /// World pose of the part's collision box centre (axes along the box), m.
    pub box_pose: Isometry3<f64>,
    /// Half extents of the collision box (already shrunk), m.
    pub half_extents: Vector3<f64>,
}

/// The initial pose of a whole robot.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// World pose of every rigid body's frame: 0 is the root's body (its module frame), `1 + i`
    /// the lever frame of module `i`.
    pub rigid_bodies: Vec<Isometry3<f64>>,
    /// Index of the rigid body holding each module's body part.
    pub body_of: Vec<usize>,
    /// World pose of each module frame (origin on the hinge axis, hinge along local `+y`).
    pub module_frames: Vec<Isometry3<f64>>,
    /// Two parts per module, body then lever, in module order.
    pub parts: Vec<PartLayout>,
}

/// Index of the rigid body carrying module `i`'s lever.
pub(crate) fn lever_body(module: usize) -> usize {
    1 + module
}

/// Name of a part in messages.
pub(crate) fn part_name(part: Part) -> &'static str {
    match part {
        Part::Body => "body",
        Part::Lever => "lever",
    }
}

/// Places every module, assigns parts to rigid bodies, checks for interpenetration and lifts the
/// robot onto the ground. `shrink` is the collision-box shrink per side, m.
pub(crate) fn layout(robot: &Robot, shrink: f64) -> Result<Layout, BuildError> {
    let n = robot.modules.len();
    if n == 0 {
        return Err(BuildError::Empty {
            robot: robot.name.clone(),
        });
    }
    let mut module_frames: Vec<Isometry3<f64>> = Vec::with_capacity(n);
    let mut body_of = Vec::with_capacity(n);
    for (i, module) in robot.modules.iter().enumerate() {
        if module.angle.is_nan() || module.angle.abs() > geometry::HINGE_LIMIT {
            return Err(BuildError::AngleOutOfRange {
                robot: robot.name.clone(),
                module: module.id.clone(),
                angle: module.angle,
                limit: geometry::HINGE_LIMIT,
            });
        }
        match module.dock {
            None if i == 0 => {
                module_frames.push(Isometry3::identity());
                body_of.push(0);
            }
            Some(dock) if dock.parent < i => {
                let parent = &robot.modules[dock.parent];
                let part = dock.face.part();
                let part_frame = match part {
                    Part::Body => module_frames[dock.parent],
                    Part::Lever => module_frames[dock.parent] * geometry::lever_pose(parent.angle),
                };
                module_frames.push(part_frame * geometry::child_pose(dock.face, dock.rotation));
                body_of.push(match part {
                    Part::Body => body_of[dock.parent],
                    Part::Lever => lever_body(dock.parent),
                });
            }
            other => {
                return Err(BuildError::BadParent {
                    robot: robot.name.clone(),
                    module: module.id.clone(),
                    parent: other.map_or(usize::MAX, |d| d.parent),
                });
            }
        }
    }

    let mut rigid_bodies = Vec::with_capacity(n + 1);
    rigid_bodies.push(module_frames[0]);
    for (frame, module) in module_frames.iter().zip(&robot.modules) {
        rigid_bodies.push(frame * geometry::lever_pose(module.angle));
    }

    let mut parts = Vec::with_capacity(2 * n);
    for i in 0..n {
        for part in [Part::Body, Part::Lever] {
            let (frame, rigid_body) = match part {
                Part::Body => (module_frames[i], body_of[i]),
                Part::Lever => (rigid_bodies[lever_body(i)], lever_body(i)),
            };
            let centre = Translation3::from(geometry::part_box_centre(part));
            let half = geometry::part_half_extents(part).add_scalar(-shrink);
            parts.push(PartLayout {
                module: i,
                part,
                rigid_body,
                box_pose: frame * centre,
                half_extents: half,
            });
        }
    }

    check_interpenetration(robot, &parts)?;

    let lowest = parts
        .iter()
        .map(|p| lowest_corner(&p.box_pose, &p.half_extents))
        .fold(f64::INFINITY, f64::min);
    let lift = Translation3::new(0.0, 0.0, -lowest);
    for pose in module_frames.iter_mut().chain(rigid_bodies.iter_mut()) {
        *pose = lift * *pose;
    }
    for p in &mut parts {
        p.box_pose = lift * p.box_pose;
    }
    Ok(Layout {
        rigid_bodies,
        body_of,
        module_frames,
        parts,
    })
}

/// Lowest `z` of a box's corners, m.
pub(crate) fn lowest_corner(pose: &Isometry3<f64>, half: &Vector3<f64>) -> f64 {
    // The lowest corner lies `sum |R_zk| h_k` below the centre.
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    let drop = (0..3).map(|k| m[(2, k)].abs() * half[k]).sum::<f64>();
    pose.translation.vector.z - drop
}

/// Rejects a robot whose collision boxes overlap in the initial pose. A module's own body and
/// lever are exempt: the real lever is a U that straddles the body, which two boxes cannot show.
fn check_interpenetration(robot: &Robot, parts: &[PartLayout]) -> Result<(), BuildError> {
    for (a_idx, a) in parts.iter().enumerate() {
        for b in &parts[a_idx + 1..] {
            if a.module == b.module {
                continue;
            }
            if boxes_overlap(&a.box_pose, &a.half_extents, &b.box_pose, &b.half_extents) {
                return Err(BuildError::Interpenetration {
                    robot: robot.name.clone(),
                    module_a: robot.modules[a.module].id.clone(),
                    part_a: part_name(a.part),
                    module_b: robot.modules[b.module].id.clone(),
                    part_b: part_name(b.part),
                });
            }
        }
    }
    Ok(())
}

/// Separating-axis test of two oriented boxes: true when they overlap by more than 1 nm.
fn boxes_overlap(
    pa: &Isometry3<f64>,
    ha: &Vector3<f64>,
    pb: &Isometry3<f64>,
    hb: &Vector3<f64>,
) -> bool {
    const EPS: f64 = 1e-9;
    let ra: Matrix3<f64> = *pa.rotation.to_rotation_matrix().matrix();
    let rb: Matrix3<f64> = *pb.rotation.to_rotation_matrix().matrix();
    let d = pb.translation.vector - pa.translation.vector;
    let mut axes: Vec<Vector3<f64>> = Vec::with_capacity(15);
    for k in 0..3 {
        axes.push(ra.column(k).into_owned());
        axes.push(rb.column(k).into_owned());
    }
    for i in 0..3 {
        for j in 0..3 {
            let c = ra.column(i).cross(&rb.column(j));
            if c.norm() > 1e-9 {
                axes.push(c.normalize());
            }
        }
    }
    let radius = |r: &Matrix3<f64>, h: &Vector3<f64>, axis: &Vector3<f64>| {
        (0..3)
            .map(|k| r.column(k).dot(axis).abs() * h[k])
            .sum::<f64>()
    };
    axes.iter()
        .all(|axis| d.dot(axis).abs() < radius(&ra, ha, axis) + radius(&rb, hb, axis) - EPS)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMBED: &str = r#"
name = "limbed"
[[module]]
id = "root"
energy = 0.2
[[module]]
id = "side"
parent = "root"
face = "body_left"
rotation = 1
energy = 0.2
phase = 0.0
[[module]]
id = "front"
parent = "root"
face = "lever_front"
angle = 0.5
energy = 0.2
phase = 0.0
[[module]]
id = "deep"
parent = "front"
face = "body_right"
rotation = 3
energy = 0.2
phase = 0.0
"#;

    #[test]
    fn docked_bodies_join_the_rigid_body_of_the_part_they_are_docked_on() {
        let robot = Robot::from_toml(LIMBED, None).expect("valid");
        let l = layout(&robot, 0.0).expect("builds");
        // side sits on the root's body, front on the root's lever, deep on front's body,
        // which itself is carried by the root's lever.
        assert_eq!(l.body_of, vec![0, 0, lever_body(0), lever_body(0)]);
        assert_eq!(l.rigid_bodies.len(), 1 + robot.modules.len());
        for p in &l.parts {
            let expected = match p.part {
                Part::Body => l.body_of[p.module],
                Part::Lever => lever_body(p.module),
            };
            assert_eq!(p.rigid_body, expected);
        }
    }

    #[test]
    fn the_lifted_robot_touches_the_ground_and_keeps_its_root_level() {
        let robot = Robot::from_toml(LIMBED, None).expect("valid");
        let l = layout(&robot, 0.0).expect("builds");
        let lowest = l
            .parts
            .iter()
            .map(|p| lowest_corner(&p.box_pose, &p.half_extents))
            .fold(f64::INFINITY, f64::min);
        assert!(lowest.abs() < 1e-12);
        let root = l.module_frames[0];
        assert!(root.rotation.angle() < 1e-12);
        assert!(root.translation.vector.xy().norm() < 1e-12);
        assert!(root.translation.vector.z > 0.0);
    }

    #[test]
    fn box_overlap_is_detected_only_beyond_touching() {
        let h = Vector3::new(0.01, 0.01, 0.01);
        let a = Isometry3::identity();
        let touching = Isometry3::translation(0.02, 0.0, 0.0);
        let overlapping = Isometry3::translation(0.019, 0.005, 0.0);
        let turned = Isometry3::new(Vector3::new(0.0255, 0.0, 0.0), Vector3::z() * 0.785);
        assert!(!boxes_overlap(&a, &h, &touching, &h));
        assert!(boxes_overlap(&a, &h, &overlapping, &h));
        // A box turned 45 degrees reaches 0.0141 from its centre: at 0.0255 it clears 0.01.
        assert!(!boxes_overlap(&a, &h, &turned, &h));
        let closer = Isometry3::new(Vector3::new(0.023, 0.0, 0.0), Vector3::z() * 0.785);
        assert!(boxes_overlap(&a, &h, &closer, &h));
    }
}
