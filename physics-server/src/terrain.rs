//! The robot's initial pose lifted onto the ground's relief (docs/model.md, "Terrain"), for
//! every engine. Each engine builds the relief's own colliders (rapier: `engine/rapier/ground.rs`):
//!
//! - flat: a half-space below `z = 0` (today's ground);
//! - rough: a heightfield sampled from `protocol::scenario::Relief::height`,
//!   `protocol::scenario::SAMPLES_PER_WAVELENGTH` samples per wavelength, over the relief's
//!   extent, on a half-space at the relief's lowest level (the ground beyond the extent);
//! - steps: one box per step, on a half-space at the lowest step's level.
//!
//! A slope is not a collider: it turns gravity (`Terrain::up`), in [`crate::RobotWorld`].

use crate::layout::Layout;
use protocol::scenario::{Relief, SAMPLES_PER_WAVELENGTH};
use rapier3d::na::{Point3, Translation3, Vector3};

/// Thickness of a step's box below the lowest level, m: thick enough that no module tunnels
/// through it in one 5 ms step. MuJoCo's height field takes it as its base's depth too.
pub(crate) const STEP_DEPTH: f64 = 0.05;

/// The sample grid of a rough relief's height field, the same in every engine:
/// [`SAMPLES_PER_WAVELENGTH`] samples per wavelength over the extent, sample `k` of a row or
/// column at [`ReliefGrid::at`]`(k)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ReliefGrid {
    /// Samples per side.
    pub samples: usize,
    /// Spacing of the samples, m.
    pub cell: f64,
    /// Side of the sampled square, m.
    pub extent: f64,
}

impl ReliefGrid {
    /// The grid of a rough relief of `wavelength` over `extent` (both m).
    pub(crate) fn new(wavelength: f64, extent: f64) -> ReliefGrid {
        let cells = ((extent / wavelength * SAMPLES_PER_WAVELENGTH).ceil() as usize).max(1);
        ReliefGrid {
            samples: cells + 1,
            cell: extent / cells as f64,
            extent,
        }
    }

    /// Coordinate of sample `k` along a side, m, from `-extent / 2` to `extent / 2`.
    pub(crate) fn at(&self, k: usize) -> f64 {
        -self.extent / 2.0 + self.cell * k as f64
    }
}

/// One step of a staircase relief as a box, m: its half extents and its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepBox {
    /// Step number, negative below the origin's step.
    pub index: i64,
    /// Half extents along x, y, z, m.
    pub half: [f64; 3],
    /// Centre, m.
    pub centre: [f64; 3],
}

/// The boxes of a staircase relief, one per step, each reaching [`STEP_DEPTH`] below the lowest
/// step; none for another relief.
pub(crate) fn step_boxes(relief: &Relief) -> Vec<StepBox> {
    let Relief::Steps {
        height,
        spacing,
        extent,
    } = *relief
    else {
        return Vec::new();
    };
    let last = relief.last_step();
    let bottom = relief.lowest() - STEP_DEPTH;
    (-last..=last)
        .map(|k| {
            let top = height * k as f64;
            StepBox {
                index: k,
                half: [spacing / 2.0, extent / 2.0, (top - bottom) / 2.0],
                centre: [spacing * k as f64, 0.0, (top + bottom) / 2.0],
            }
        })
        .collect()
}

/// Samples per side of a part's footprint when looking for the highest ground under it: 1 cm
/// apart or closer for a module's parts, finer than any relief's features (a wave of at least
/// 5 cm, a step of at least 5 cm).
const FOOTPRINT_SAMPLES: usize = 9;

/// Moves the robot of `layout` (resting on `z = 0` at the origin) to `start` in the ground plane
/// and onto the relief: lifted (or lowered) so that the part whose footprint sees the highest
/// ground above its lowest corner just touches it. On a relief the other parts then hang up to
/// a few mm above the ground and settle in the first ticks; nothing starts inside the ground.
/// A flat ground at the origin leaves the layout untouched.
pub(crate) fn place(layout: &mut Layout, relief: &Relief, start: [f64; 2]) {
    if *relief == Relief::Flat && start == [0.0, 0.0] {
        return;
    }
    let shift = Translation3::new(start[0], start[1], 0.0);
    let mut lift = f64::NEG_INFINITY;
    for part in &layout.parts {
        let pose = shift * part.box_pose;
        let h = part.half_extents;
        let corners: Vec<Vector3<f64>> = (0..8)
            .map(|k| {
                let s = |a: usize| if k & (1 << a) != 0 { 1.0 } else { -1.0 };
                (pose * Point3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z)).coords
            })
            .collect();
        let (lo, hi) = corners.iter().fold(
            ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
            |(lo, hi), c| {
                (
                    std::array::from_fn(|a| lo[a].min(c[a])),
                    std::array::from_fn(|a| hi[a].max(c[a])),
                )
            },
        );
        let last = (FOOTPRINT_SAMPLES - 1) as f64;
        let mut ground = f64::NEG_INFINITY;
        for i in 0..FOOTPRINT_SAMPLES {
            for j in 0..FOOTPRINT_SAMPLES {
                let x = lo[0] + (hi[0] - lo[0]) * i as f64 / last;
                let y = lo[1] + (hi[1] - lo[1]) * j as f64 / last;
                ground = ground.max(relief.height(x, y));
            }
        }
        lift = lift.max(ground - lo[2]);
    }
    let mv = Translation3::new(start[0], start[1], lift);
    for pose in layout
        .module_frames
        .iter_mut()
        .chain(layout.rigid_bodies.iter_mut())
    {
        *pose = mv * *pose;
    }
    for p in &mut layout.parts {
        p.box_pose = mv * p.box_pose;
    }
}
