//! One frame of a recording, drawn: the ground (a plane with a 10 cm grid, or the relief's
//! shaded facets, tilted by the slope: `crate::ground`) and the parts' shadows, every
//! part as a flat-shaded box (depth-buffered), the time, the distance travelled and a distance
//! scale.

use crate::camera::{Camera, Projected};
use crate::ground::Ground;
use crate::palette::{self, GRID, GROUND, GROUND_RAMP, INK, OSCILLATING, RIGID, SHADOW};
use crate::raster::Canvas;
use crate::recording::Recording;
use crate::vector::{V3, add_scaled, dot, sub};
use protocol::pose::Pose;

/// How frames are drawn: image size and view direction. The scale is fitted to the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Azimuth of the eye seen from the robot, rad (`-pi/2`: from the `-y` side, the robot's
    /// initial heading `+x` to the right).
    pub azimuth: f64,
    /// Elevation of the eye, rad, in `(0, pi/2)`.
    pub elevation: f64,
}

impl Default for View {
    /// 480 x 320 px, from the front left of the robot's right side and 28 degrees up.
    fn default() -> View {
        View {
            width: 480,
            height: 320,
            azimuth: -70f64.to_radians(),
            elevation: 28f64.to_radians(),
        }
    }
}

/// Direction the light comes from (unit vector towards the light).
const LIGHT: V3 = [-0.36, -0.48, 0.8];

/// Eight corners of a part's box, world frame, m. Corner `k` has `+h` along axis `a` when bit `a`
/// of `k` is set.
pub fn corners(pose: &Pose, half: [f64; 3]) -> [V3; 8] {
    let axes = [
        pose.rotate([1.0, 0.0, 0.0]),
        pose.rotate([0.0, 1.0, 0.0]),
        pose.rotate([0.0, 0.0, 1.0]),
    ];
    std::array::from_fn(|k| {
        let mut p = pose.position;
        for a in 0..3 {
            let s = if k & (1 << a) != 0 { 1.0 } else { -1.0 };
            p = add_scaled(p, s * half[a], axes[a]);
        }
        p
    })
}

/// The six faces of a box as corner indices (in order around the face) and the axis and sign of
/// their outward normals.
const FACES: [([usize; 4], usize, f64); 6] = [
    ([0, 2, 6, 4], 0, -1.0),
    ([1, 3, 7, 5], 0, 1.0),
    ([0, 1, 5, 4], 1, -1.0),
    ([2, 3, 7, 6], 1, 1.0),
    ([0, 1, 3, 2], 2, -1.0),
    ([4, 5, 7, 6], 2, 1.0),
];

/// A camera for `view` whose scale fits the robot's extent around its root over the whole
/// recording (with a margin), looking at the root of `frame`.
pub fn fitted_camera(recording: &Recording, view: &View, frame: usize) -> Camera {
    let unit = Camera::new(
        view.width,
        view.height,
        1.0,
        [0.0; 3],
        view.azimuth,
        view.elevation,
    );
    // Extents in metres (the unit camera has 1 px per m) around the root, at least 5 cm.
    let (mut ex, mut ey) = (0.05f64, 0.05f64);
    let step = (recording.frames.len() / 200).max(1);
    for f in recording.frames.iter().step_by(step) {
        let root = f.poses.first().map_or([0.0; 3], |p| p.position);
        let camera = unit.looking_at(root);
        for (pose, part) in f.poses.iter().zip(&recording.parts) {
            for c in corners(pose, part.half_extents) {
                let p = camera.project(c);
                ex = ex.max((p.x - f64::from(view.width) / 2.0).abs());
                ey = ey.max((p.y - f64::from(view.height) / 2.0).abs());
            }
        }
    }
    let margin = 0.8;
    let scale =
        (margin * f64::from(view.width) / 2.0 / ex).min(margin * f64::from(view.height) / 2.0 / ey);
    Camera { scale, ..unit }.looking_at(recording.root(frame))
}

/// Draws frame `frame` of `recording` with `camera` (which should look at the frame's root). The
/// distance label is the root's ground-plane distance from where it was in the first frame.
pub fn render_frame(recording: &Recording, frame: usize, camera: &Camera) -> Canvas {
    let mut canvas = Canvas::new(camera.width, camera.height, palette::BACKGROUND);
    let Some(f) = recording.frames.get(frame) else {
        return canvas;
    };
    let ground = &recording.ground;
    let map = ground.map_at(f.time);
    let on_ground;
    let camera = if map == camera.ground {
        camera
    } else {
        on_ground = camera.on_ground(map, recording.root(frame));
        &on_ground
    };
    if ground.has_relief() {
        draw_relief(&mut canvas, camera, ground);
    } else {
        draw_ground(&mut canvas, camera);
    }
    // Shadows straight down onto the ground, then the boxes over everything.
    canvas.clear_depth();
    for (pose, part) in f.poses.iter().zip(&recording.parts) {
        let below: Vec<(f64, f64)> = corners(pose, part.half_extents)
            .iter()
            .map(|c| {
                let p = camera.project([c[0], c[1], ground.height(c[0], c[1])]);
                (p.x, p.y)
            })
            .collect();
        let hull: Vec<Projected> = convex_hull(below)
            .into_iter()
            .map(|(x, y)| Projected { x, y, depth: 0.0 })
            .collect();
        canvas.fill_convex(&hull, SHADOW);
    }
    canvas.clear_depth();
    for (pose, part) in f.poses.iter().zip(&recording.parts) {
        draw_box(
            &mut canvas,
            camera,
            pose,
            part.half_extents,
            if part.rigid { RIGID } else { OSCILLATING },
        );
    }
    let (start, now) = (recording.root(0), recording.root(frame));
    let travelled = (now[0] - start[0]).hypot(now[1] - start[1]);
    canvas.text(8, 8, &format!("t = {:.2} s", f.time), 2, INK);
    let label = format!("x = {travelled:.3} m");
    let w = Canvas::text_width(&label, 2);
    canvas.text(i64::from(camera.width) - 8 - w, 8, &label, 2, INK);
    draw_scale(&mut canvas, camera);
    canvas
}

/// Draws one box: its faces that look at the camera, flat-shaded from ramp `material`.
pub fn draw_box(canvas: &mut Canvas, camera: &Camera, pose: &Pose, half: [f64; 3], material: u8) {
    let c = corners(pose, half);
    let axes = [
        pose.rotate([1.0, 0.0, 0.0]),
        pose.rotate([0.0, 1.0, 0.0]),
        pose.rotate([0.0, 0.0, 1.0]),
    ];
    let light_norm = dot(LIGHT, LIGHT).sqrt();
    for (idx, axis, sign) in FACES {
        let n = camera.level(axes[axis].map(|v| v * sign));
        if dot(n, camera.forward) >= 0.0 {
            continue;
        }
        let lambert = (dot(n, LIGHT) / light_norm).max(0.0);
        let shade = palette::level(0.45 + 0.55 * lambert);
        let points: Vec<Projected> = idx.iter().map(|&k| camera.project(c[k])).collect();
        canvas.fill_convex(&points, material + shade);
    }
}

/// The relief around the camera's target: its facets, depth-buffered, each shaded by its normal
/// in the level world's light.
fn draw_relief(canvas: &mut Canvas, camera: &Camera, ground: &Ground) {
    // The ground-frame point under the image centre, and a reach that covers the image.
    let t = ground_point(camera);
    let reach = 0.75 * f64::from(camera.width.max(camera.height))
        / camera.scale
        / camera.forward[2].abs().max(0.2);
    let cell = match ground.terrain.relief {
        protocol::scenario::Relief::Rough { wavelength, .. } => wavelength / 6.0,
        _ => reach,
    };
    let facets = ground.surface(
        [t[0] - reach, t[1] - reach],
        [t[0] + reach, t[1] + reach],
        cell,
        120,
    );
    let light_norm = dot(LIGHT, LIGHT).sqrt();
    for facet in &facets {
        let n = camera.level(facet.normal);
        let lambert = (dot(n, LIGHT) / light_norm).max(0.0);
        let points: Vec<Projected> = facet.corners.iter().map(|c| camera.project(*c)).collect();
        canvas.fill_convex(&points, GROUND_RAMP + palette::level(0.45 + 0.55 * lambert));
    }
}

/// The point of the ground's frame that the camera's target is (the inverse of its map).
fn ground_point(camera: &Camera) -> V3 {
    let g = camera.ground;
    let d = sub(camera.target, g.offset);
    // The map's rotation is orthonormal: its inverse is its transpose.
    [
        g.m[0][0] * d[0] + g.m[1][0] * d[1] + g.m[2][0] * d[2],
        g.m[0][1] * d[0] + g.m[1][1] * d[1] + g.m[2][1] * d[2],
        g.m[0][2] * d[0] + g.m[1][2] * d[1] + g.m[2][2] * d[2],
    ]
}

fn draw_ground(canvas: &mut Canvas, camera: &Camera) {
    let t = ground_point(camera);
    let reach = 3.0;
    let quad: Vec<Projected> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|(sx, sy)| camera.project([t[0] + sx * reach, t[1] + sy * reach, 0.0]))
        .collect();
    canvas.fill_convex(&quad, GROUND);
    let spacing = 0.1;
    let (cx, cy) = (
        (t[0] / spacing).round() * spacing,
        (t[1] / spacing).round() * spacing,
    );
    let lines = (reach / spacing) as i64;
    for k in -lines..=lines {
        let o = k as f64 * spacing;
        for (a, b) in [
            ([cx + o, cy - reach, 0.0], [cx + o, cy + reach, 0.0]),
            ([cx - reach, cy + o, 0.0], [cx + reach, cy + o, 0.0]),
        ] {
            let (pa, pb) = (camera.project(a), camera.project(b));
            canvas.line((pa.x, pa.y), (pb.x, pb.y), GRID);
        }
    }
}

/// The distance scale, bottom left: a bar of a round length along the screen's horizontal (which
/// is horizontal in the world too, so its length is true at every depth).
fn draw_scale(canvas: &mut Canvas, camera: &Camera) {
    let max = f64::from(camera.width) / 3.0;
    let length = [1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01]
        .into_iter()
        .find(|l| l * camera.scale <= max)
        .unwrap_or(0.01);
    let px = (length * camera.scale).round() as i64;
    let (x, y) = (10, i64::from(camera.height) - 14);
    canvas.rect(x, y, px, 3, INK);
    canvas.rect(x, y - 5, 2, 13, INK);
    canvas.rect(x + px - 2, y - 5, 2, 13, INK);
    let label = if length >= 1.0 {
        format!("{length} m")
    } else {
        format!("{} cm", (length * 100.0).round())
    };
    canvas.text(x + px + 8, y - 4, &label, 2, INK);
}

/// Convex hull of 2-D points (Andrew's monotone chain), counter-clockwise in pixel coordinates.
fn convex_hull(mut points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * points.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}
