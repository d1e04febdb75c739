//! Turns a [`Layout`] into rapier bodies, colliders and joints.

use crate::config::WorldConfig;
use crate::layout::{Layout, lever_body};
use protocol::geometry::{HINGE_LIMIT, Part};
use rapier3d::na::{Isometry3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

/// The rapier handles of one module's hinge.
#[derive(Debug, Clone, Copy)]
pub(crate) struct HingeHandles {
    /// Rigid body holding the module's body part.
    pub body: RigidBodyHandle,
    /// Rigid body holding the module's lever.
    pub lever: RigidBodyHandle,
    /// The revolute joint carrying the PD drive.
    pub drive: ImpulseJointHandle,
    /// The hinge axis (module `+y`) in the body rigid body's local frame.
    pub axis_in_body: Vector,
}

/// Everything [`assemble`] put into the world.
pub(crate) struct Assembly {
    /// Rigid body 0: the root's body part.
    pub root: RigidBodyHandle,
    /// One per module, in module order.
    pub hinges: Vec<HingeHandles>,
    /// Every robot collider with its half extents, m (for the lowest-point readout).
    pub boxes: Vec<(ColliderHandle, Vector)>,
}

/// Converts an f64 nalgebra pose into rapier's f32 glam pose.
pub(crate) fn to_rapier(pose: &Isometry3<f64>) -> Pose {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

/// Fills an empty world with the ground (`crate::terrain`) and the robot.
pub(crate) fn assemble(
    world: &mut PhysicsWorld,
    layout: &Layout,
    config: &WorldConfig,
) -> Assembly {
    let friction = config.friction as f32;
    if config.ground {
        super::ground::insert_ground(world, &config.terrain.relief, friction);
    }

    // Rigid bodies: 0 is the root's body, 1 + i the lever of module i.
    let handles: Vec<RigidBodyHandle> = layout
        .rigid_bodies
        .iter()
        .enumerate()
        .map(|(k, pose)| {
            let builder = if k == 0 && config.fixed_root {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
            };
            world.insert_body(builder.pose(to_rapier(pose)).can_sleep(false))
        })
        .collect();

    let mut boxes = Vec::with_capacity(layout.parts.len());
    for part in &layout.parts {
        let rb_pose = layout.rigid_bodies[part.rigid_body];
        let local = rb_pose.inverse() * part.box_pose;
        let h = part.half_extents;
        let mass = match part.part {
            Part::Body => config.body_mass,
            Part::Lever => config.lever_mass,
        };
        let collider = ColliderBuilder::cuboid(h.x as f32, h.y as f32, h.z as f32)
            .position(to_rapier(&local))
            .mass(mass as f32)
            .friction(friction)
            .restitution(0.0);
        let handle = world.insert_collider(collider, Some(handles[part.rigid_body]));
        boxes.push((handle, Vector::new(h.x as f32, h.y as f32, h.z as f32)));
    }

    // The joint frame's x axis is the hinge axis: module +y. `axis_frame` maps x -> y.
    let axis_frame = Isometry3::from_parts(
        Default::default(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
    );
    let limit = HINGE_LIMIT as f32;
    let mut hinges = Vec::with_capacity(layout.module_frames.len());
    for (i, frame) in layout.module_frames.iter().enumerate() {
        let body_rb = layout.body_of[i];
        let lever_rb = lever_body(i);
        let frame1 = to_rapier(&(layout.rigid_bodies[body_rb].inverse() * frame * axis_frame));
        // The lever rigid body's frame is the lever frame, which is the module frame at angle 0
        // turned about the hinge axis: the joint angle is the lever's turn relative to the body.
        let frame2 = to_rapier(&axis_frame);
        let drive = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(frame1)
            .local_frame2(frame2)
            .limits(JointAxis::AngX, [-limit, limit])
            .motor_model(JointAxis::AngX, MotorModel::ForceBased)
            .contacts_enabled(false)
            .build();
        let (h1, h2) = (handles[body_rb], handles[lever_rb]);
        let drive = world.insert_impulse_joint(h1, h2, drive);
        hinges.push(HingeHandles {
            body: h1,
            lever: h2,
            drive,
            axis_in_body: frame1.rotation * Vector::X,
        });
    }
    Assembly {
        root: handles[0],
        hinges,
        boxes,
    }
}
