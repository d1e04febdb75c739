//! Turns a [`Layout`] into ODE bodies, geoms, hinges and motors, on the ground of
//! `crate::terrain`.
//!
//! ODE wants each body's centre of mass at its origin, so every rigid body of the layout becomes
//! an ODE body whose frame is the layout's rigid-body frame moved to the centre of mass of the
//! parts it carries (orientation unchanged); its box geoms sit at their offsets from there.

use super::ffi::{Body, Joint, MassProperties, Motor, OdeWorld};
use crate::config::WorldConfig;
use crate::layout::{Layout, lever_body};
use crate::terrain::{ReliefGrid, STEP_DEPTH, StepBox, step_boxes};
use protocol::geometry::{HINGE_LIMIT, Part};
use protocol::scenario::Relief;
use rapier3d::na::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// One layout rigid body in ODE.
#[derive(Debug, Clone, Copy)]
pub(super) struct RigidBody {
    pub body: Body,
    /// The layout's rigid-body frame in the ODE body's frame (the centre of mass offset undone).
    pub frame_in_body: Isometry3<f64>,
}

/// One module's hinge.
#[derive(Debug, Clone, Copy)]
pub(super) struct Hinge {
    /// The hinge joint: body 1 the lever, body 2 the body carrying the module's body part, so
    /// its angle and rate are the lever's relative to the body about the module's `+y`.
    pub joint: Joint,
    /// The servo's motor on the same pair and axis.
    pub motor: Motor,
    /// Index of the rigid body carrying the module's body part.
    pub carrier: usize,
    /// The module frame in the carrier's ODE body frame.
    pub frame_in_carrier: Isometry3<f64>,
}

/// One part's collision box.
#[derive(Debug, Clone, Copy)]
pub(super) struct PartBox {
    /// Index of its rigid body.
    pub rigid_body: usize,
    /// The box in its ODE body's frame.
    pub in_body: Isometry3<f64>,
    /// Half extents, m.
    pub half: Vector3<f64>,
}

/// Everything [`assemble`] put into the world.
pub(super) struct Assembly {
    pub bodies: Vec<RigidBody>,
    pub hinges: Vec<Hinge>,
    pub boxes: Vec<PartBox>,
}

fn wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

fn xyz(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// ODE's row-major 3x4 rotation matrix of `q`.
fn matrix(q: &UnitQuaternion<f64>) -> [f64; 12] {
    let m = q.to_rotation_matrix();
    let mut r = [0.0; 12];
    for row in 0..3 {
        for col in 0..3 {
            r[4 * row + col] = m[(row, col)];
        }
    }
    r
}

/// Fills `world` with the ground of `config` and the robot of `layout`.
pub(super) fn assemble(world: &mut OdeWorld, layout: &Layout, config: &WorldConfig) -> Assembly {
    if config.ground {
        ground(world, &config.terrain.relief);
    }
    let mut bodies = Vec::with_capacity(layout.rigid_bodies.len());
    for (k, pose) in layout.rigid_bodies.iter().enumerate() {
        let mut mass = MassProperties::zero();
        for part in layout.parts.iter().filter(|p| p.rigid_body == k) {
            let local = pose.inverse() * part.box_pose;
            let m = match part.part {
                Part::Body => config.body_mass,
                Part::Lever => config.lever_mass,
            };
            let sides = xyz(&(part.half_extents * 2.0));
            mass.add_box(
                m,
                sides,
                xyz(&local.translation.vector),
                &matrix(&local.rotation),
            );
        }
        let c = Vector3::from(mass.centre());
        let origin = pose * Translation3::from(c);
        let body = world.body(
            xyz(&origin.translation.vector),
            wxyz(&origin.rotation),
            &mass.centred(),
        );
        if k == 0 && config.fixed_root {
            world.hold(body);
        }
        bodies.push(RigidBody {
            body,
            frame_in_body: Isometry3::from(Translation3::from(-c)),
        });
    }

    let mut boxes = Vec::with_capacity(layout.parts.len());
    for part in &layout.parts {
        let k = part.rigid_body;
        let origin = layout.rigid_bodies[k] * bodies[k].frame_in_body.inverse();
        let in_body = origin.inverse() * part.box_pose;
        world.box_on(
            bodies[k].body,
            xyz(&(part.half_extents * 2.0)),
            xyz(&in_body.translation.vector),
            wxyz(&in_body.rotation),
        );
        boxes.push(PartBox {
            rigid_body: k,
            in_body,
            half: part.half_extents,
        });
    }

    let mut hinges = Vec::with_capacity(layout.module_frames.len());
    for (i, frame) in layout.module_frames.iter().enumerate() {
        let (carrier, lever) = (layout.body_of[i], lever_body(i));
        let axis = xyz(&(frame.rotation * Vector3::y()));
        let (b1, b2) = (bodies[lever].body, bodies[carrier].body);
        // The lever's orientation at angle 0: turned back about the hinge by its initial angle.
        let angle = crate::mjcf::initial_angle(layout, i);
        let back = UnitQuaternion::from_axis_angle(&(frame.rotation * Vector3::y_axis()), -angle);
        let zero = back * layout.rigid_bodies[lever].rotation;
        let joint = world.hinge(
            b1,
            b2,
            xyz(&frame.translation.vector),
            axis,
            wxyz(&zero),
            HINGE_LIMIT,
        );
        let motor = world.motor(b1, b2, axis);
        let carrier_origin = layout.rigid_bodies[carrier] * bodies[carrier].frame_in_body.inverse();
        hinges.push(Hinge {
            joint,
            motor,
            carrier,
            frame_in_carrier: carrier_origin.inverse() * frame,
        });
    }
    Assembly {
        bodies,
        hinges,
        boxes,
    }
}

/// The fixed ground of `relief`: a half-space at its lowest level, with the rough relief's height
/// field (the rapier grid, [`ReliefGrid`]) or the staircase's boxes on it.
fn ground(world: &mut OdeWorld, relief: &Relief) {
    world.floor(relief.lowest());
    match *relief {
        Relief::Flat => {}
        Relief::Rough {
            wavelength, extent, ..
        } => {
            let grid = ReliefGrid::new(wavelength, extent);
            let n = grid.samples;
            // ODE's height field lies in its local x-z plane, heights along local +y, sample
            // (x, z) at index x + z n, both from -extent/2. A quarter turn about +x takes local
            // y to world z and local z to world -y: sample (j, i) sits at world (x_j, -z_i).
            let mut heights = Vec::with_capacity(n * n);
            for i in 0..n {
                for j in 0..n {
                    heights.push(relief.height(grid.at(j), -grid.at(i)));
                }
            }
            let turn =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
            world.heightfield(&heights, n, extent, STEP_DEPTH, [0.0; 3], wxyz(&turn));
        }
        Relief::Steps { .. } => {
            for StepBox { half, centre, .. } in step_boxes(relief) {
                world.fixed_box([2.0 * half[0], 2.0 * half[1], 2.0 * half[2]], centre);
            }
        }
    }
}
