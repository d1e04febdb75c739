//! The ground in rapier (docs/model.md, "Terrain"): the colliders of a terrain's relief.
//!
//! - flat: a half-space below `z = 0` (today's ground);
//! - rough: rapier's heightfield collider sampled from `protocol::scenario::Relief::height`,
//!   [`SAMPLES_PER_WAVELENGTH`] samples per wavelength, over the relief's extent, on a
//!   half-space at the relief's lowest level (the ground beyond the extent);
//! - steps: one cuboid per step, on a half-space at the lowest step's level.
//!
//! A slope is not a collider: it turns gravity (`Terrain::up`, in [`crate::RobotWorld`]).

use protocol::scenario::{Relief, SAMPLES_PER_WAVELENGTH};
use rapier3d::prelude::*;

/// Thickness of a step's cuboid below the lowest level, m: thick enough that no module
/// tunnels through it in one 5 ms step.
const STEP_DEPTH: f64 = 0.05;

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
            let cells = (extent / wavelength * SAMPLES_PER_WAVELENGTH).ceil() as usize;
            let n = cells.max(1) + 1;
            let cell = extent / cells.max(1) as f64;
            // Rapier's heightfield lies in its local x-z plane, heights along local +y, row i
            // along +z and column j along +x, both from -extent/2 to extent/2. Turning it a
            // quarter turn about +x takes local y to world z and local z to world -y: sample
            // (i, j) sits at world (x_j, -z_i).
            let at = |k: usize| -extent / 2.0 + cell * k as f64;
            let heights = Array2::from_fn(n, n, |i, j| relief.height(at(j), -at(i)) as f32);
            let scale = Vector::new(extent as f32, 1.0, extent as f32);
            world.insert_collider(
                plain(SharedShape::heightfield(heights, scale))
                    .rotation(Vector::X * std::f32::consts::FRAC_PI_2),
                Some(body),
            );
        }
        Relief::Steps {
            height,
            spacing,
            extent,
        } => {
            let last = relief.last_step();
            let bottom = relief.lowest() - STEP_DEPTH;
            for k in -last..=last {
                let top = height * k as f64;
                let half = [spacing / 2.0, extent / 2.0, (top - bottom) / 2.0];
                let centre = [spacing * k as f64, 0.0, (top + bottom) / 2.0];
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
