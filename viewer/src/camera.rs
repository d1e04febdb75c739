//! The fixed-orientation orthographic camera: it looks at the robot from one direction all run
//! long and follows the root across the ground.
//!
//! The camera's view direction is given by its azimuth and elevation: the eye sits in the
//! direction `d = (cos el cos az, cos el sin az, sin el)` from the point it looks at (`z` up), and
//! looks along `f = -d`. Screen axes: `right = normalize(f x z)` (always horizontal), `up = right
//! x f`. A world point `p` maps to the pixel
//!
//! ```text
//! sx = width / 2  + scale * (p - target) . right
//! sy = height / 2 - scale * (p - target) . up
//! depth = (p - target) . f          (larger is farther)
//! ```
//!
//! with `scale` in pixels per metre; pixel `(i, j)` covers `[i, i + 1) x [j, j + 1)`. A point of
//! the ground's frame (where poses are recorded) is first taken to the level world by the
//! camera's [`Camera::ground`] map (`crate::ground`: the identity on level ground).

use crate::vector::{Affine, V3, cross, dot, normalize, sub};

/// An orthographic camera of fixed orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Pixels per metre.
    pub scale: f64,
    /// The world point at the image centre, m.
    pub target: V3,
    /// Unit vector along the view direction (into the screen).
    pub forward: V3,
    /// Unit vector along the screen's `+x` (horizontal in the world).
    pub right: V3,
    /// Unit vector along the screen's up (`-y` of the pixel grid).
    pub up: V3,
    /// The map from the ground's frame to the level world the camera looks at.
    pub ground: Affine,
}

/// A projected point: pixel coordinates and depth along the view direction, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projected {
    /// Pixel column coordinate, px (pixel `i` spans `[i, i + 1)`).
    pub x: f64,
    /// Pixel row coordinate, px, downwards.
    pub y: f64,
    /// Distance along the view direction from the target's plane, m (larger is farther).
    pub depth: f64,
}

impl Camera {
    /// A camera looking at `target` from azimuth `azimuth` and elevation `elevation` (rad; the
    /// elevation must be in `(0, pi/2)`, strictly, so the view is never straight down).
    pub fn new(
        width: u32,
        height: u32,
        scale: f64,
        target: V3,
        azimuth: f64,
        elevation: f64,
    ) -> Camera {
        let (se, ce) = elevation.sin_cos();
        let (sa, ca) = azimuth.sin_cos();
        let eye = [ce * ca, ce * sa, se];
        let forward = [-eye[0], -eye[1], -eye[2]];
        let right = normalize(cross(forward, [0.0, 0.0, 1.0]));
        let up = cross(right, forward);
        Camera {
            width,
            height,
            scale,
            target,
            forward,
            right,
            up,
            ground: Affine::IDENTITY,
        }
    }

    /// The same camera looking at another point.
    pub fn looking_at(&self, target: V3) -> Camera {
        Camera { target, ..*self }
    }

    /// The same camera on another ground, looking at the same point of the ground's frame
    /// (`target` is taken as a point of the old ground and re-mapped).
    pub fn on_ground(&self, ground: Affine, target: V3) -> Camera {
        Camera {
            ground,
            target: ground.apply(target),
            ..*self
        }
    }

    /// A direction of the ground's frame in the level world (normals for shading).
    pub fn level(&self, v: V3) -> V3 {
        self.ground.rotate(v)
    }

    /// Projects a point of the ground's frame, m.
    pub fn project(&self, p: V3) -> Projected {
        let d = sub(self.ground.apply(p), self.target);
        Projected {
            x: f64::from(self.width) / 2.0 + self.scale * dot(d, self.right),
            y: f64::from(self.height) / 2.0 - self.scale * dot(d, self.up),
            depth: dot(d, self.forward),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_side_view_puts_world_x_to_the_right_and_z_up() {
        let c = Camera::new(100, 80, 200.0, [0.0; 3], -std::f64::consts::FRAC_PI_2, 1e-6);
        let p = c.project([0.1, 0.0, 0.05]);
        assert!((p.x - 70.0).abs() < 1e-6, "{p:?}");
        assert!((p.y - 30.0).abs() < 1e-3, "{p:?}");
        // The eye is at -y: a point at +y is farther.
        assert!(c.project([0.0, 0.1, 0.0]).depth > 0.0);
    }
}
