//! robots/fig2.toml, the robot close to the paper's Fig. 2: one oscillating spine module, rigid
//! spine modules, and two mirrored limbs of five oscillating modules whose shoulders sweep
//! forward and back (about a vertical hinge), where eleven's roll about the body's long axis.

use nalgebra::{Isometry3, Vector3};
use protocol::geometry::{Part, child_pose, lever_pose};
use protocol::{ModuleIndex, Robot, Role};
use std::path::Path;

fn library(name: &str) -> Robot {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots")
        .join(format!("{name}.toml"));
    Robot::load(&file).expect("the library robot loads")
}

/// Each module's frame in the root's frame in the initial pose (every lever at its `angle`).
/// The root starts with the identity orientation, so the root frame's `+z` is up.
fn frames(robot: &Robot) -> Vec<Isometry3<f64>> {
    let mut out: Vec<Isometry3<f64>> = Vec::with_capacity(robot.len());
    for m in &robot.modules {
        let frame = match m.dock {
            None => Isometry3::identity(),
            Some(d) => {
                let parent = &robot.modules[d.parent];
                let part = match d.face.part() {
                    Part::Body => Isometry3::identity(),
                    Part::Lever => lever_pose(parent.angle),
                };
                out[d.parent] * part * child_pose(d.face, d.rotation)
            }
        };
        out.push(frame);
    }
    out
}

/// The hinge axis (the module frame's `+y`) in the root's frame.
fn hinge(frames: &[Isometry3<f64>], m: ModuleIndex) -> Vector3<f64> {
    frames[m].rotation * Vector3::y()
}

/// The limb starting at `first`: it and its descendants, down a chain of single children.
fn limb(robot: &Robot, first: ModuleIndex) -> Vec<ModuleIndex> {
    let mut chain = vec![first];
    loop {
        let last = chain[chain.len() - 1];
        let children: Vec<_> = robot.children(last).collect();
        match children.as_slice() {
            [] => return chain,
            [only] => chain.push(*only),
            _ => panic!(
                "limb module {} has several children",
                robot.modules[last].id
            ),
        }
    }
}

/// The root's two limbs, left (the gene) then right (its mirror).
fn limbs(robot: &Robot) -> (Vec<ModuleIndex>, Vec<ModuleIndex>) {
    let on_side = |mirrored: bool| {
        robot
            .children(0)
            .find(|&c| {
                let m = &robot.modules[c];
                m.dock.is_some_and(|d| d.face.is_side()) && m.mirrored == mirrored
            })
            .expect("a limb on the root's side")
    };
    (limb(robot, on_side(false)), limb(robot, on_side(true)))
}

#[test]
fn fig2_has_eleven_oscillating_modules_one_on_the_spine_and_two_limbs_of_five() {
    let robot = library("fig2");
    let oscillating = |ms: &[ModuleIndex]| {
        ms.iter()
            .filter(|&&m| robot.modules[m].role == Role::Oscillating)
            .count()
    };
    let all: Vec<ModuleIndex> = (0..robot.len()).collect();
    assert_eq!(oscillating(&all), 11, "11 oscillating DOF");
    let (left, right) = limbs(&robot);
    assert_eq!((left.len(), right.len()), (5, 5), "limbs of five");
    assert_eq!((oscillating(&left), oscillating(&right)), (5, 5));
    // The spine: everything off the limbs is the oscillating root and rigid modules.
    let spine: Vec<ModuleIndex> = all
        .iter()
        .copied()
        .filter(|m| !left.contains(m) && !right.contains(m))
        .collect();
    assert_eq!(oscillating(&spine), 1, "one oscillating spine module");
    assert!(robot.modules[0].has_oscillator(), "the root oscillates");
    assert!(spine.len() > 1, "rigid spine modules");
}

#[test]
fn fig2s_right_limb_is_the_mirror_image_of_its_left() {
    let robot = library("fig2");
    let (left, right) = limbs(&robot);
    let frames = frames(&robot);
    // Reflection in the plane of symmetry, the root's x-z plane.
    let mirror = |v: Vector3<f64>| Vector3::new(v.x, -v.y, v.z);
    for (k, (&l, &r)) in left.iter().zip(&right).enumerate() {
        let (a, b) = (&robot.modules[l], &robot.modules[r]);
        assert!(!a.mirrored && b.mirrored, "{} / {}", a.id, b.id);
        assert_eq!(a.gene, b.gene, "{} and {} share a gene", a.id, b.id);
        let (da, db) = (a.dock.expect("docked"), b.dock.expect("docked"));
        assert_eq!(db.face, da.face.mirrored(), "{}", b.id);
        assert_eq!(db.rotation, da.rotation.mirrored(), "{}", b.id);
        assert_eq!((a.angle, a.energy, a.role), (b.angle, b.energy, b.role));
        if k > 0 {
            assert_eq!(
                a.phase, b.phase,
                "{}: only the limb's first phase is its own",
                b.id
            );
        }
        // The mirror module sits at the mirror point, and its hinge is the mirrored hinge
        // (up to sense: a reflected hinge turns the other way).
        let (pa, pb) = (frames[l].translation.vector, frames[r].translation.vector);
        assert!((mirror(pa) - pb).norm() < 1e-12, "{}: {pa:?} {pb:?}", b.id);
        let (ha, hb) = (hinge(&frames, l), hinge(&frames, r));
        assert!(
            mirror(ha).cross(&hb).norm() < 1e-12,
            "{}: {ha:?} {hb:?}",
            b.id
        );
    }
}

/// fig2's shoulders turn about a vertical hinge (they sweep the limb forward and back) and the
/// limb's hinges alternate vertical and horizontal; eleven's shoulders turn about the root's long
/// axis (they roll the limb up and down).
#[test]
fn fig2s_shoulders_sweep_forward_and_back_where_elevens_roll_about_the_long_axis() {
    let vertical = |h: Vector3<f64>| (h.z.abs() - 1.0).abs() < 1e-12;
    let along_long_axis = |h: Vector3<f64>| (h.x.abs() - 1.0).abs() < 1e-12;
    let fig2 = library("fig2");
    let frames2 = frames(&fig2);
    for limb in [limbs(&fig2).0, limbs(&fig2).1] {
        for (k, &m) in limb.iter().enumerate() {
            let h = hinge(&frames2, m);
            if k % 2 == 0 {
                assert!(vertical(h), "fig2 {}: hinge {h:?}", fig2.modules[m].id);
            } else {
                assert!(
                    along_long_axis(h),
                    "fig2 {}: hinge {h:?}",
                    fig2.modules[m].id
                );
            }
        }
    }
    let eleven = library("eleven");
    let frames11 = frames(&eleven);
    for limb in [limbs(&eleven).0, limbs(&eleven).1] {
        let h = hinge(&frames11, limb[0]);
        assert!(along_long_axis(h), "eleven's shoulder: hinge {h:?}");
    }
}

/// The no-slip kinematic bound of a limb, m/s (docs/reproduction.md, "The no-slip kinematic
/// bound"): with the limb flat, its sweeping (vertical) hinges at lateral distances r_k and its
/// foot (the last lever's front face) at r_foot, the foot reaches forward at most
/// max sum_k s_k sin(theta_1 + ... + theta_k) over |theta_k| <= A (s_k the distance from the k-th
/// sweeping hinge to the next, or to the foot); its stroke D is twice that, and a planted foot
/// carries the body at most D per period. The maximum is taken over a grid, so from below.
fn no_slip_bound(robot: &Robot, limb: &[ModuleIndex]) -> f64 {
    let frames = frames(robot);
    let lateral = |p: nalgebra::Point3<f64>| p.y.abs();
    let mut reach: Vec<f64> = limb
        .iter()
        .filter(|&&m| hinge(&frames, m).z.abs() > 1.0 - 1e-12)
        .map(|&m| lateral(frames[m] * nalgebra::Point3::origin()))
        .collect();
    let last = limb[limb.len() - 1];
    let foot = frames[last]
        * lever_pose(robot.modules[last].angle)
        * nalgebra::Point3::new(protocol::geometry::LEVER_LENGTH, 0.0, 0.0);
    reach.push(lateral(foot));
    let segments: Vec<f64> = reach.windows(2).map(|w| w[1] - w[0]).collect();
    let a = protocol::units::MAX_ENERGY.sqrt();
    let steps: u32 = 90;
    let grid: Vec<f64> = (0..=steps)
        .map(|j| -a + 2.0 * a * f64::from(j) / f64::from(steps))
        .collect();
    let mut best: f64 = 0.0;
    let mut index = vec![0u32; segments.len()];
    loop {
        let (mut turn, mut x) = (0.0, 0.0);
        for (s, &j) in segments.iter().zip(&index) {
            turn += grid[j as usize];
            x += s * f64::sin(turn);
        }
        best = best.max(x);
        // The next grid point, as an odometer.
        let Some(k) = index.iter().position(|&j| j < steps) else {
            break;
        };
        index[k] += 1;
        index[..k].iter_mut().for_each(|j| *j = 0);
    }
    2.0 * best / protocol::units::PERIOD
}

#[test]
fn the_no_slip_bound_of_a_limb_of_five_is_0_29_m_s_for_eleven_and_0_38_m_s_for_fig2() {
    let a = protocol::units::MAX_ENERGY.sqrt();
    let length = 5.0 * (protocol::geometry::BODY_LENGTH + protocol::geometry::LEVER_LENGTH);
    let coarse = 2.0 * length * a.sin() / protocol::units::PERIOD;
    assert!(
        (coarse - 0.364).abs() < 5e-4,
        "the rigid limb's bound {coarse} m/s"
    );
    let eleven = library("eleven");
    let fig2 = library("fig2");
    let bound = |robot: &Robot| {
        let (left, right) = limbs(robot);
        let (l, r) = (no_slip_bound(robot, &left), no_slip_bound(robot, &right));
        assert!((l - r).abs() < 1e-12, "mirrored limbs, one bound: {l} {r}");
        l
    };
    let (b11, b2) = (bound(&eleven), bound(&fig2));
    assert!((b11 - 0.287).abs() < 2e-3, "eleven: {b11} m/s");
    assert!((b2 - 0.381).abs() < 2e-3, "fig2: {b2} m/s");
}
