//! Poses of bodies in the world frame, as the physics server reports them.

#[cfg(feature = "bus")]
use iceoryx2::prelude::ZeroCopySend;

/// A rigid pose in the world frame (`z` up, the ground is the plane `z = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
#[cfg_attr(feature = "bus", derive(ZeroCopySend), type_name("yamor::Pose"))]
pub struct Pose {
    /// Position, m.
    pub position: [f64; 3],
    /// Orientation as a unit quaternion `[x, y, z, w]`.
    pub orientation: [f64; 4],
}

impl Default for Pose {
    /// The world frame itself: origin, identity orientation.
    fn default() -> Self {
        Pose {
            position: [0.0; 3],
            orientation: [0.0, 0.0, 0.0, 1.0],
        }
    }
}

impl Pose {
    /// Position in the ground plane `[x, y]`, m.
    pub fn planar(&self) -> [f64; 2] {
        [self.position[0], self.position[1]]
    }

    /// Heading (yaw), rad in `(-pi, pi]`: the direction of the frame's `+x` axis projected onto
    /// the ground plane, measured from the world `+x` towards `+y`.
    pub fn heading(&self) -> f64 {
        let [x, y, z, w] = self.orientation;
        // First column of the rotation matrix: the image of +x.
        let ex = 1.0 - 2.0 * (y * y + z * z);
        let ey = 2.0 * (x * y + w * z);
        ey.atan2(ex)
    }

    /// The image of a vector given in this frame, in world coordinates.
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let [qx, qy, qz, qw] = self.orientation;
        let u = [qx, qy, qz];
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        // v' = v + 2 w (u x v) + 2 u x (u x v)
        let t = cross(u, v);
        let t2 = cross(u, t);
        [
            v[0] + 2.0 * (qw * t[0] + t2[0]),
            v[1] + 2.0 * (qw * t[1] + t2[1]),
            v[2] + 2.0 * (qw * t[2] + t2[2]),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_about_z_heads_along_y() {
        let h = std::f64::consts::FRAC_PI_4;
        let pose = Pose {
            position: [0.0; 3],
            orientation: [0.0, 0.0, h.sin(), h.cos()],
        };
        assert!((pose.heading() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let x = pose.rotate([1.0, 0.0, 0.0]);
        assert!((x[0]).abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12);
    }
}
