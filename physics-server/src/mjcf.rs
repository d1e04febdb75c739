//! The assembled robot on its ground as MJCF, MuJoCo's model format (docs/model.md, "The MuJoCo
//! engine"): what `yamor export --mjcf` writes and what the MuJoCo engine compiles.
//!
//! The model is the [`Layout`] in its initial pose, every value written in full precision:
//!
//! - one MuJoCo body per rigid body: the root's body (with a free joint, unless the root is held
//!   fixed), and each module's lever, nested in the body that carries the module's body part;
//!   every part a box geom with its mass ([`WorldConfig::body_mass`], `lever_mass`; MuJoCo
//!   computes the inertia of a uniform box, as rapier does);
//! - each module's hinge on its lever body: axis the module's `+y`, range `+-HINGE_LIMIT`, `ref`
//!   the initial angle (so the joint's position is the joint angle), damping `b` (the back-EMF);
//! - each servo a general actuator on its hinge: force `k ctrl - k angle - d rate` clamped to
//!   `+-stall torque`; the engine sets `ctrl = target + (d + b) / k * target rate`, which makes it
//!   the servo law's clamped drive `k e + d (rate - omega) + b rate`;
//! - the ground: a plane at the relief's lowest level, the rough relief a height field over its
//!   extent, the staircase one box per step; a slope tilts gravity;
//! - friction on every geom (sliding only: `condim` 3, or 1 without friction), contacts of time
//!   constant `[world.mujoco] contact_time` (`solref`; default 4 ms, twice the step), its step
//!   (default 2 ms) and integrator (default implicitfast).
//!
//! Contacts between a module's body and its lever are excluded (`<contact><exclude>`), as rapier
//! leaves out those of the two bodies a joint joins; every other pair of parts collides.

use crate::config::WorldConfig;
use crate::error::BuildError;
use crate::layout::{Layout, layout, lever_body};
use crate::terrain::{ReliefGrid, STEP_DEPTH, StepBox, place, step_boxes};
use protocol::geometry::{HINGE_LIMIT, Part};
use protocol::scenario::Relief;
use rapier3d::na::Isometry3;
use std::fmt::Write;

/// MuJoCo steps per tick under `config`: the whole number nearest `tick / mujoco.step`, at
/// least 1.
pub fn steps_per_tick(config: &WorldConfig) -> u32 {
    ((config.tick / config.mujoco.step).round() as u32).max(1)
}

/// MuJoCo's contact dimension for a friction coefficient: 3 (normal and sliding friction), or 1
/// (normal only) on frictionless ground, where MuJoCo's pyramidal friction cone degenerates (a
/// snake on it was thrown metres into the air within a second).
pub(crate) fn contact_dimension(friction: f64) -> i32 {
    if friction > 0.0 { 3 } else { 1 }
}

/// What an exported model holds, for a summary line and for tests.
#[derive(Debug, Clone, PartialEq)]
pub struct Mjcf {
    /// The MJCF document.
    pub xml: String,
    /// Bodies of the robot (the world body not counted).
    pub bodies: usize,
    /// Hinges, one per module.
    pub hinges: usize,
    /// Actuators, one per module.
    pub actuators: usize,
    /// Total mass of the robot, kg.
    pub mass: f64,
}

/// The robot in `config`'s world as MJCF, named by its module ids: the checks and the initial
/// pose of [`crate::RobotWorld::build`] (on the terrain at `config.start`).
pub fn export(robot: &protocol::Robot, config: &WorldConfig) -> Result<Mjcf, BuildError> {
    config.validate()?;
    let mut layout = layout(robot, config.collision_shrink)?;
    if config.ground {
        place(&mut layout, &config.terrain.relief, config.start);
    }
    let names: Vec<String> = robot.modules.iter().map(|m| m.id.clone()).collect();
    let xml = write(&layout, config, &robot.name, &names);
    let n = layout.module_frames.len();
    Ok(Mjcf {
        xml,
        bodies: layout.rigid_bodies.len(),
        hinges: n,
        actuators: n,
        mass: n as f64 * (config.body_mass + config.lever_mass),
    })
}

/// Name of rigid body `k`'s MuJoCo body: the root's body part, or a module's lever.
pub(crate) fn body_name(names: &[String], k: usize) -> String {
    if k == 0 {
        format!("{}.body", names[0])
    } else {
        format!("{}.lever", names[k - 1])
    }
}

/// Name of a part's geom.
pub(crate) fn geom_name(names: &[String], module: usize, part: Part) -> String {
    match part {
        Part::Body => format!("{}.body", names[module]),
        Part::Lever => format!("{}.lever", names[module]),
    }
}

/// Name of the ground's plane geom.
pub(crate) const GROUND: &str = "ground";

/// The initial joint angle of module `i` in `layout`, rad: its lever's turn about `+y` relative to
/// its module frame.
pub(crate) fn initial_angle(layout: &Layout, i: usize) -> f64 {
    let rel = layout.module_frames[i].inverse() * layout.rigid_bodies[lever_body(i)];
    let m = rel.rotation.to_rotation_matrix();
    m[(0, 2)].atan2(m[(0, 0)])
}

/// The MJCF document of `layout` under `config`; `names` names the modules (MuJoCo names each
/// body, geom, joint and actuator after its module).
pub(crate) fn write(
    layout: &Layout,
    config: &WorldConfig,
    model: &str,
    names: &[String],
) -> String {
    let mut x = String::with_capacity(4096 + 200 * layout.parts.len());
    let g = crate::world::gravity(config);
    let steps = steps_per_tick(config);
    let _ = writeln!(x, "<mujoco model=\"{}\">", escape(model));
    let _ = writeln!(x, "  <compiler angle=\"radian\" autolimits=\"true\"/>");
    let _ = writeln!(
        x,
        "  <option timestep=\"{}\" integrator=\"{}\" gravity=\"{} {} {}\"/>",
        config.tick / f64::from(steps),
        config.mujoco.integrator.mjcf_name(),
        g[0],
        g[1],
        g[2]
    );
    let _ = writeln!(
        x,
        "  <default>\n    <geom condim=\"{}\" friction=\"{} 0.005 0.0001\" solref=\"{} 1\"/>\n  </default>",
        contact_dimension(config.friction),
        config.friction,
        config.mujoco.contact_time
    );
    if config.ground {
        write_hfield_asset(&mut x, &config.terrain.relief);
    }
    let _ = writeln!(x, "  <worldbody>");
    let _ = writeln!(
        x,
        "    <light pos=\"0 0 3\" dir=\"0 0 -1\" directional=\"true\"/>"
    );
    if config.ground {
        write_ground(&mut x, &config.terrain.relief);
    }
    write_body(&mut x, layout, config, names, 0, &Isometry3::identity(), 2);
    let _ = writeln!(x, "  </worldbody>");
    // A module's body and lever never touch (the real lever is a U around the body), whatever
    // holds the body: MuJoCo's parent filter does not apply to a body welded to the world.
    let _ = writeln!(x, "  <contact>");
    for (i, &carrier) in layout.body_of.iter().enumerate() {
        let _ = writeln!(
            x,
            "    <exclude body1=\"{}\" body2=\"{}\"/>",
            escape(&body_name(names, carrier)),
            escape(&body_name(names, lever_body(i)))
        );
    }
    let _ = writeln!(x, "  </contact>");
    let _ = writeln!(x, "  <actuator>");
    let s = &config.servo;
    for name in names {
        let n = escape(name);
        let _ = writeln!(
            x,
            "    <general name=\"{n}\" joint=\"{n}\" gaintype=\"fixed\" gainprm=\"{k}\" \
             biastype=\"affine\" biasprm=\"0 {mk} {md}\" forcelimited=\"true\" \
             forcerange=\"{mt} {t}\"/>",
            k = s.stiffness,
            mk = -s.stiffness,
            md = -s.damping,
            mt = -s.max_torque,
            t = s.max_torque,
        );
    }
    let _ = writeln!(x, "  </actuator>");
    let _ = writeln!(x, "</mujoco>");
    x
}

/// Rigid body `k` and, nested in it, the lever bodies of the modules whose body part it carries.
fn write_body(
    x: &mut String,
    layout: &Layout,
    config: &WorldConfig,
    names: &[String],
    k: usize,
    parent: &Isometry3<f64>,
    depth: usize,
) {
    let pad = "  ".repeat(depth);
    let pose = layout.rigid_bodies[k];
    let _ = writeln!(
        x,
        "{pad}<body name=\"{}\" {}>",
        escape(&body_name(names, k)),
        pose_attributes(&(parent.inverse() * pose))
    );
    if k == 0 {
        if !config.fixed_root {
            let _ = writeln!(x, "{pad}  <freejoint/>");
        }
    } else {
        let i = k - 1;
        let _ = writeln!(
            x,
            "{pad}  <joint name=\"{}\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 1 0\" \
             range=\"{} {}\" ref=\"{}\" damping=\"{}\"/>",
            escape(&names[i]),
            -HINGE_LIMIT,
            HINGE_LIMIT,
            initial_angle(layout, i),
            config.servo.back_emf_damping()
        );
    }
    for part in layout.parts.iter().filter(|p| p.rigid_body == k) {
        let (mass, rgba) = match part.part {
            Part::Body => (config.body_mass, "0.85 0.6 0.2 1"),
            Part::Lever => (config.lever_mass, "0.35 0.35 0.4 1"),
        };
        let h = part.half_extents;
        let _ = writeln!(
            x,
            "{pad}  <geom name=\"{}\" type=\"box\" size=\"{} {} {}\" {} mass=\"{}\" rgba=\"{rgba}\"/>",
            escape(&geom_name(names, part.module, part.part)),
            h.x,
            h.y,
            h.z,
            pose_attributes(&(pose.inverse() * part.box_pose)),
            mass
        );
    }
    for (i, &carrier) in layout.body_of.iter().enumerate() {
        if carrier == k {
            write_body(x, layout, config, names, lever_body(i), &pose, depth + 1);
        }
    }
    let _ = writeln!(x, "{pad}</body>");
}

/// `pos` and `quat` (w x y z) of a pose relative to its parent's frame.
fn pose_attributes(pose: &Isometry3<f64>) -> String {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    format!(
        "pos=\"{} {} {}\" quat=\"{} {} {} {}\"",
        t.x, t.y, t.z, q.w, q.i, q.j, q.k
    )
}

/// The rough relief's height field asset: MuJoCo's first row lies at `y = +extent / 2`, its rows
/// run towards `-y` and its columns from `x = -extent / 2` towards `+x`; MuJoCo scales the elevations to `[0, 1]` of the field's height, so the geom sits
/// at the lowest sample and the field is as tall as the samples' spread.
fn write_hfield_asset(x: &mut String, relief: &Relief) {
    let Relief::Rough {
        wavelength, extent, ..
    } = *relief
    else {
        return;
    };
    let grid = ReliefGrid::new(wavelength, extent);
    let (n, at) = (grid.samples, |k: usize| grid.at(k));
    let (lo, hi) = hfield_range(relief, n, &at);
    let _ = write!(
        x,
        "  <asset>\n    <hfield name=\"relief\" nrow=\"{n}\" ncol=\"{n}\" size=\"{} {} {} {}\" elevation=\"",
        extent / 2.0,
        extent / 2.0,
        (hi - lo).max(1e-9),
        STEP_DEPTH
    );
    for r in 0..n {
        for c in 0..n {
            let sep = if r == 0 && c == 0 { "" } else { " " };
            let _ = write!(x, "{sep}{}", relief.height(at(c), -at(r)) - lo);
        }
    }
    let _ = writeln!(x, "\"/>\n  </asset>");
}

/// The lowest and highest sample of the height field.
fn hfield_range(relief: &Relief, n: usize, at: &dyn Fn(usize) -> f64) -> (f64, f64) {
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    for r in 0..n {
        for c in 0..n {
            let h = relief.height(at(c), at(r));
            range = (range.0.min(h), range.1.max(h));
        }
    }
    range
}

/// The ground's geoms: the plane at the lowest level, and the relief's height field or steps.
fn write_ground(x: &mut String, relief: &Relief) {
    let _ = writeln!(
        x,
        "    <geom name=\"{GROUND}\" type=\"plane\" size=\"0 0 0.05\" pos=\"0 0 {}\" rgba=\"0.6 0.6 0.6 1\"/>",
        relief.lowest()
    );
    match *relief {
        Relief::Flat => {}
        Relief::Rough {
            wavelength, extent, ..
        } => {
            let grid = ReliefGrid::new(wavelength, extent);
            let (lo, _) = hfield_range(relief, grid.samples, &|k| grid.at(k));
            let _ = writeln!(
                x,
                "    <geom name=\"relief\" type=\"hfield\" hfield=\"relief\" pos=\"0 0 {lo}\" rgba=\"0.55 0.5 0.45 1\"/>"
            );
        }
        Relief::Steps { .. } => {
            for StepBox {
                index,
                half,
                centre,
            } in step_boxes(relief)
            {
                let _ = writeln!(
                    x,
                    "    <geom name=\"step{index}\" type=\"box\" size=\"{} {} {}\" pos=\"{} {} {}\" rgba=\"0.55 0.5 0.45 1\"/>",
                    half[0], half[1], half[2], centre[0], centre[1], centre[2]
                );
            }
        }
    }
}

/// A name as an XML attribute value.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

#[cfg(test)]
mod tests {
    use super::*;

    const SNAKE: &str = r#"
name = "snake"
[[module]]
id = "head"
energy = 0.2
[[module]]
id = "tail"
parent = "head"
face = "lever_front"
angle = 0.4
energy = 0.2
phase = 0.0
"#;

    #[test]
    fn the_model_has_one_body_hinge_and_actuator_per_module_and_their_mass() {
        let robot = protocol::Robot::from_toml(SNAKE, None).expect("valid");
        let m = export(&robot, &WorldConfig::default()).expect("exports");
        assert_eq!((m.bodies, m.hinges, m.actuators), (3, 2, 2));
        assert!((m.mass - 2.0 * protocol::geometry::MODULE_MASS).abs() < 1e-12);
        assert_eq!(m.xml.matches("<body ").count(), 3);
        assert_eq!(m.xml.matches("type=\"hinge\"").count(), 2);
        assert_eq!(m.xml.matches("<general ").count(), 2);
        assert!(m.xml.contains("integrator=\"implicitfast\""));
    }

    #[test]
    fn the_hinge_reference_is_the_initial_angle() {
        let robot = protocol::Robot::from_toml(SNAKE, None).expect("valid");
        let l = layout(&robot, 0.0).expect("lays out");
        assert!(initial_angle(&l, 0).abs() < 1e-15);
        assert!((initial_angle(&l, 1) - 0.4).abs() < 1e-15);
    }
}
