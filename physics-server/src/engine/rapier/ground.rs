//! The ground in rapier (docs/model.md, "Terrain"): the colliders of a terrain's relief.
//!
//! - flat: a half-space below `z = 0` (today's ground);
//! - rough: rapier's heightfield collider sampled from `protocol::scenario::Relief::height`,
//!   `protocol::scenario::SAMPLES_PER_WAVELENGTH` samples per wavelength, over the relief's extent, on a
//!   half-space at the relief's lowest level (the ground beyond the extent);
//! - steps: one cuboid per step, on a half-space at the lowest step's level.
//!
//! A slope is not a collider: it turns gravity (`Terrain::up`, in [`crate::RobotWorld`]).

use crate::terrain::{ReliefGrid, StepBox, step_boxes};
use protocol::scenario::Relief;
use rapier3d::prelude::*;

/// Inserts the fixed ground of `relief` with `friction`.
pub(crate) fn insert_ground(world: &mut PhysicsWorld, relief: &Relief, friction: f32) {
    let plain = |shape: SharedShape| {
        ColliderBuilder::new(shape)
            .friction(friction)
            .restitution(0.0)
    };
    let floor = relief.lowest() as f32;
    let (body, _) = world.insert(
        RigidBodyBuilder::fixed(),
        plain(SharedShape::halfspace(Vector::Z)).translation(Vector::new(0.0, 0.0, floor)),
    );
    match *relief {
        Relief::Flat => {}
        Relief::Rough {
            wavelength, extent, ..
        } => {
            let grid = ReliefGrid::new(wavelength, extent);
            let n = grid.samples;
            // Rapier's heightfield lies in its local x-z plane, heights along local +y, row i
            // along +z and column j along +x, both from -extent/2 to extent/2. Turning it a
            // quarter turn about +x takes local y to world z and local z to world -y: sample
            // (i, j) sits at world (x_j, -z_i).
            let heights =
                Array2::from_fn(n, n, |i, j| relief.height(grid.at(j), -grid.at(i)) as f32);
            let scale = Vector::new(extent as f32, 1.0, extent as f32);
            world.insert_collider(
                plain(SharedShape::heightfield(heights, scale))
                    .rotation(Vector::X * std::f32::consts::FRAC_PI_2),
                Some(body),
            );
        }
        Relief::Steps { .. } => {
            for StepBox { half, centre, .. } in step_boxes(relief) {
                world.insert_collider(
                    plain(SharedShape::cuboid(
                        half[0] as f32,
                        half[1] as f32,
                        half[2] as f32,
                    ))
                    .translation(Vector::new(
                        centre[0] as f32,
                        centre[1] as f32,
                        centre[2] as f32,
                    )),
                    Some(body),
                );
            }
        }
    }
}
