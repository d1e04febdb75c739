//! The YaMoR module's shape and its docking faces.
//!
//! A module is a body (servo, batteries, electronics) and a U-shaped lever joined by one hinge.
//! The module frame has its origin on the hinge axis, `+x` along the module from the body's back
//! face towards the lever's front face, `+y` along the hinge axis and `+z` completing a right-handed
//! frame. The lever frame is the module frame turned about `+y` by the joint angle.
//!
//! Dimensions (paper Section II): 94 mm long including the lever, 45 x 50 mm cross section. We split
//! the length evenly at the hinge axis (47 mm body, 47 mm lever), put the 50 mm side along the hinge
//! axis (the lever's U spans the body's width) and the 45 mm side vertical.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Length of the body from its back face to the hinge axis, m (half of the paper's 94 mm).
pub const BODY_LENGTH: f64 = 0.047;
/// Length of the lever from the hinge axis to its front face, m (half of the paper's 94 mm).
pub const LEVER_LENGTH: f64 = 0.047;
/// Extent along the hinge axis (`y`), m (paper: 50 mm side of the cross section).
pub const WIDTH: f64 = 0.050;
/// Extent across the hinge axis (`z`), m (paper: 45 mm side of the cross section).
pub const HEIGHT: f64 = 0.045;
/// Hinge limit either side of straight, rad: 93 degrees, so the range is 186 degrees
/// ("a little bit more than 180 degrees", paper Section II).
pub const HINGE_LIMIT: f64 = 93.0 * std::f64::consts::PI / 180.0;
/// Mass of a whole module, kg (paper Section II).
pub const MODULE_MASS: f64 = 0.25;

/// Which rigid part of a module a face belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    /// The servo housing; its frame is the module frame.
    Body,
    /// The U-shaped lever; its frame turns about the hinge axis with the joint angle.
    Lever,
}

/// A docking face of a module. A child always docks with its own [`Face::BodyBack`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Face {
    BodyBack,
    BodyLeft,
    BodyRight,
    BodyTop,
    BodyBottom,
    LeverFront,
    LeverLeft,
    LeverRight,
    LeverTop,
    LeverBottom,
}

impl Face {
    /// Every face, in a fixed order.
    pub const ALL: [Face; 10] = [
        Face::BodyBack,
        Face::BodyLeft,
        Face::BodyRight,
        Face::BodyTop,
        Face::BodyBottom,
        Face::LeverFront,
        Face::LeverLeft,
        Face::LeverRight,
        Face::LeverTop,
        Face::LeverBottom,
    ];

    /// The name used in robot files.
    pub fn name(self) -> &'static str {
        match self {
            Face::BodyBack => "body_back",
            Face::BodyLeft => "body_left",
            Face::BodyRight => "body_right",
            Face::BodyTop => "body_top",
            Face::BodyBottom => "body_bottom",
            Face::LeverFront => "lever_front",
            Face::LeverLeft => "lever_left",
            Face::LeverRight => "lever_right",
            Face::LeverTop => "lever_top",
            Face::LeverBottom => "lever_bottom",
        }
    }

    /// The part that carries this face.
    pub fn part(self) -> Part {
        match self {
            Face::BodyBack
            | Face::BodyLeft
            | Face::BodyRight
            | Face::BodyTop
            | Face::BodyBottom => Part::Body,
            _ => Part::Lever,
        }
    }

    /// The face's image in the robot's plane of symmetry (the module's `x`-`z` plane):
    /// left and right swap, every other face maps to itself.
    pub fn mirrored(self) -> Face {
        match self {
            Face::BodyLeft => Face::BodyRight,
            Face::BodyRight => Face::BodyLeft,
            Face::LeverLeft => Face::LeverRight,
            Face::LeverRight => Face::LeverLeft,
            other => other,
        }
    }

    /// Whether the face lies on a side of the module (left or right, normal along the hinge axis).
    pub fn is_side(self) -> bool {
        self.mirrored() != self
    }

    /// Centre, outward normal and reference tangent of the face, in its part's frame, m.
    ///
    /// The reference tangent `u` fixes the zero of the docking rotation: a child docked with
    /// rotation 0 has its `+z` along `u`. Tangents are chosen so that mirrored faces have mirrored
    /// tangents, which makes the symmetric mapping a pure relabelling of faces and rotations.
    pub fn frame(self) -> FaceFrame {
        let (cx, sx) = (-BODY_LENGTH / 2.0, LEVER_LENGTH / 2.0);
        let (w, h) = (WIDTH / 2.0, HEIGHT / 2.0);
        let (centre, normal, tangent) = match self {
            Face::BodyBack => ([-BODY_LENGTH, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            Face::BodyLeft => ([cx, w, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
            Face::BodyRight => ([cx, -w, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
            Face::BodyTop => ([cx, 0.0, h], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
            Face::BodyBottom => ([cx, 0.0, -h], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]),
            Face::LeverFront => ([LEVER_LENGTH, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            Face::LeverLeft => ([sx, w, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
            Face::LeverRight => ([sx, -w, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
            Face::LeverTop => ([sx, 0.0, h], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
            Face::LeverBottom => ([sx, 0.0, -h], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]),
        };
        FaceFrame {
            centre: Vector3::from(centre),
            normal: Vector3::from(normal),
            tangent: Vector3::from(tangent),
        }
    }
}

impl std::fmt::Display for Face {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A face's centre, outward unit normal and reference unit tangent, in its part's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceFrame {
    /// Centre of the face, m.
    pub centre: Vector3<f64>,
    /// Outward unit normal.
    pub normal: Vector3<f64>,
    /// Unit tangent giving the zero of the docking rotation.
    pub tangent: Vector3<f64>,
}

/// Rotation of a docked child about the face normal, in quarter turns (0 to 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct QuarterTurn(pub u8);

impl QuarterTurn {
    /// Turn angle, rad.
    pub fn radians(self) -> f64 {
        f64::from(self.0 % 4) * std::f64::consts::FRAC_PI_2
    }

    /// The rotation's image in the plane of symmetry: turns about a face normal change sense.
    pub fn mirrored(self) -> QuarterTurn {
        QuarterTurn((4 - self.0 % 4) % 4)
    }
}

/// Pose of a child's module frame in the frame of the parent part that carries `face`.
///
/// The child's back face touches the parent's face centre, the child's `+x` is the face's outward
/// normal, and the child's `+z` is the face tangent turned about the normal by `rotation`.
pub fn child_pose(face: Face, rotation: QuarterTurn) -> Isometry3<f64> {
    let f = face.frame();
    let (s, c) = rotation.radians().sin_cos();
    let x = f.normal;
    let z = f.tangent * c + f.normal.cross(&f.tangent) * s;
    let y = z.cross(&x);
    let m = nalgebra::Matrix3::from_columns(&[x, y, z]);
    // The columns are orthonormal by construction.
    let rotation =
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(m));
    let origin = f.centre + f.normal * BODY_LENGTH;
    Isometry3::from_parts(Translation3::from(origin), rotation)
}

/// Pose of the lever frame in the module frame for a joint angle, rad.
pub fn lever_pose(angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angle),
    )
}

/// Centre of a part's box in that part's frame, m.
pub fn part_box_centre(part: Part) -> Vector3<f64> {
    match part {
        Part::Body => Vector3::new(-BODY_LENGTH / 2.0, 0.0, 0.0),
        Part::Lever => Vector3::new(LEVER_LENGTH / 2.0, 0.0, 0.0),
    }
}

/// Half extents of a part's box, m.
pub fn part_half_extents(part: Part) -> Vector3<f64> {
    let length = match part {
        Part::Body => BODY_LENGTH,
        Part::Lever => LEVER_LENGTH,
    };
    Vector3::new(length / 2.0, WIDTH / 2.0, HEIGHT / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_docking_on_the_lever_front_continues_the_chain() {
        let pose = child_pose(Face::LeverFront, QuarterTurn(0));
        assert!((pose.translation.vector - Vector3::new(0.094, 0.0, 0.0)).norm() < 1e-12);
        assert!(pose.rotation.angle() < 1e-12);
    }

    #[test]
    fn a_quarter_turn_on_the_front_face_turns_the_hinge_axis_vertical() {
        let pose = child_pose(Face::LeverFront, QuarterTurn(1));
        let hinge = pose.rotation * Vector3::y();
        assert!((hinge.z.abs() - 1.0).abs() < 1e-12, "hinge axis {hinge:?}");
    }

    #[test]
    fn every_child_points_out_of_its_face_with_a_right_handed_frame() {
        for face in Face::ALL {
            for r in 0..4 {
                let pose = child_pose(face, QuarterTurn(r));
                let x = pose.rotation * Vector3::x();
                assert!((x - face.frame().normal).norm() < 1e-12, "{face} {r}");
                // The child's back face centre lands on the parent's face centre.
                let back = pose * nalgebra::Point3::new(-BODY_LENGTH, 0.0, 0.0);
                assert!(
                    (back.coords - face.frame().centre).norm() < 1e-12,
                    "{face} {r}"
                );
            }
        }
    }

    #[test]
    fn mirrored_faces_have_mirrored_child_poses() {
        // Reflection in the module's x-z plane, applied to a child pose, equals the pose built from
        // the mirrored face and rotation, up to the child's own y reflection (M R M_local).
        let m = nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
        for face in Face::ALL {
            for r in 0..4 {
                let a = child_pose(face, QuarterTurn(r));
                let b = child_pose(face.mirrored(), QuarterTurn(r).mirrored());
                let ra = m * a.rotation.to_rotation_matrix().matrix() * m;
                let rb = b.rotation.to_rotation_matrix();
                assert!((ra - rb.matrix()).norm() < 1e-12, "{face} {r}");
                assert!((m * a.translation.vector - b.translation.vector).norm() < 1e-12);
            }
        }
    }
}
