//! The rapier3d engine (the default): the robot as impulse-jointed rigid bodies on the ground's
//! colliders, the servo law as one implicit motor row per hinge and rapier step (`motor.rs`).
//!
//! Numerics: [`WorldConfig::steps_per_tick`] rapier steps per tick, each of
//! [`WorldConfig::substeps`] solver substeps of [`WorldConfig::solver_sweeps`] Gauss-Seidel
//! sweeps. Single-threaded and free of hash-map iteration: same inputs give bit-identical
//! trajectories in one process.

mod assemble;
mod ground;
mod motor;

use super::{Engine, ServoState};
use crate::config::WorldConfig;
use crate::layout::Layout;
use assemble::{Assembly, HingeHandles, assemble};
use motor::{limp_command, locked_command, motor_command};
use protocol::pose::Pose;
use rapier3d::math::{Mat3, Pose3};
use rapier3d::prelude::*;

/// Rapier's fine reference: 8 Gauss-Seidel sweeps of 0.125 ms substeps (40 per 5 ms step).
pub(crate) fn fine_reference() -> WorldConfig {
    WorldConfig {
        steps_per_tick: 2,
        substeps: 40,
        solver_sweeps: 8,
        ..WorldConfig::default()
    }
}

/// A robot in a rapier world on its ground.
pub(crate) struct RapierEngine {
    world: PhysicsWorld,
    root: RigidBodyHandle,
    hinges: Vec<HingeHandles>,
    boxes: Vec<(ColliderHandle, Vector)>,
    /// Solver substep, s: the motor impulse over it is the servo's torque.
    substep_dt: f64,
}

impl RapierEngine {
    /// Puts the ground and the robot of `layout` into a new rapier world under `config`.
    pub(crate) fn build(layout: &Layout, config: &WorldConfig) -> RapierEngine {
        let mut world = PhysicsWorld::new();
        world.gravity = to_vector(crate::world::gravity(config));
        let params = &mut world.integration_parameters;
        params.dt = config.dt() as f32;
        params.num_solver_iterations = config.substeps as usize;
        params.num_internal_pgs_iterations = config.solver_sweeps as usize;
        params.length_unit = 1.0;
        params.warmstart_joints = config.warmstart_joints;
        params.static_contact_softness.natural_frequency = config.ground_contact_hz as f32;
        params.friction_model = if config.coulomb_friction {
            FrictionModel::Coulomb
        } else {
            FrictionModel::Simplified
        };
        let Assembly {
            root,
            hinges,
            boxes,
        } = assemble(&mut world, layout, config);
        RapierEngine {
            world,
            root,
            hinges,
            boxes,
            substep_dt: config.substep_dt(),
        }
    }
}

impl Engine for RapierEngine {
    /// [`WorldConfig::steps_per_tick`] rapier steps, each with the motor targets of its own start
    /// time.
    fn step_tick(&mut self, servos: &[ServoState], config: &WorldConfig) {
        let dt = config.dt();
        let h = config.substep_dt();
        let n = config.substeps;
        for step in 0..config.steps_per_tick {
            let elapsed = f64::from(step) * dt;
            for (i, (servo, hinge)) in servos.iter().zip(&self.hinges).enumerate() {
                let (angle, omega) = (self.joint_angle(i), self.joint_rate(i));
                let command = if let Some(angle) = servo.locked {
                    locked_command(angle)
                } else if servo.limp {
                    limp_command(&config.servo)
                } else {
                    let s = servo.setpoint;
                    let target = s.target + s.rate * elapsed;
                    motor_command(&config.servo, target, s.rate, angle, omega, h, n)
                };
                if let Some(joint) = self.world.impulse_joints.get_mut(hinge.drive, false) {
                    joint.data.set_motor(
                        JointAxis::AngX,
                        command.position,
                        command.velocity,
                        command.stiffness,
                        command.damping,
                    );
                    joint
                        .data
                        .set_motor_max_force(JointAxis::AngX, command.max_torque);
                }
            }
            self.world.step();
        }
    }

    /// Every collider's (the ground's and every module part's), so every contact pair gets
    /// `friction` (rapier averages the two).
    fn set_friction(&mut self, friction: f64) {
        for (_, collider) in self.world.colliders.iter_mut() {
            collider.set_friction(friction as f32);
        }
    }

    /// The ground's colliders stay where they are; gravity turns, which is the same physics as
    /// the ground turning about the robot, and can happen between any two steps.
    fn set_gravity(&mut self, gravity: [f64; 3]) {
        self.world.gravity = to_vector(gravity);
    }

    fn root_pose(&self) -> Pose {
        to_pose(self.world.bodies[self.root].position())
    }

    fn joint_angle(&self, module: usize) -> f64 {
        let Some(h) = self.hinges.get(module) else {
            return f64::NAN;
        };
        let (b, l) = (&self.world.bodies[h.body], &self.world.bodies[h.lever]);
        self.world
            .impulse_joints
            .get(h.drive)
            .and_then(|j| j.data.as_revolute())
            .map_or(f64::NAN, |r| f64::from(r.angle(b.rotation(), l.rotation())))
    }

    fn joint_rate(&self, module: usize) -> f64 {
        let Some(h) = self.hinges.get(module) else {
            return f64::NAN;
        };
        let (b, l) = (&self.world.bodies[h.body], &self.world.bodies[h.lever]);
        let axis = *b.rotation() * h.axis_in_body;
        f64::from((l.angvel() - b.angvel()).dot(axis))
    }

    /// From rapier's motor impulse over the last solver substep.
    fn servo_torque(&self, module: usize) -> f64 {
        let Some(h) = self.hinges.get(module) else {
            return f64::NAN;
        };
        // Rapier's motor impulse acts on the first body (the module's body): the lever gets
        // the opposite.
        self.world
            .impulse_joints
            .get(h.drive)
            .map_or(f64::NAN, |j| {
                -f64::from(j.data.motors[JointAxis::AngX as usize].impulse) / self.substep_dt
            })
    }

    fn lowest_point(&self) -> f64 {
        self.boxes
            .iter()
            .map(|(handle, half)| {
                let pose = self.world.colliders[*handle].position();
                let m = Mat3::from_quat(pose.rotation);
                let drop = m.row(2).abs().dot(*half);
                f64::from(pose.translation.z - drop)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Docked parts share a rigid body, so each part's pose is its rigid body's pose composed
    /// with the part's offset in it: that is what rapier keeps as the collider's world position.
    fn part_poses(&self, out: &mut [Pose]) {
        for (slot, (handle, _)) in out.iter_mut().zip(&self.boxes) {
            *slot = to_pose(self.world.colliders[*handle].position());
        }
    }

    fn module_pose(&self, module: usize) -> Option<Pose> {
        let h = self.hinges.get(module)?;
        let frame = *self.world.bodies[h.body].position()
            * self.world.impulse_joints.get(h.drive)?.data.local_frame1;
        // Undo the joint frame's x -> y turn to get back the module frame.
        let unturn = Rotation::from_rotation_z(-std::f32::consts::FRAC_PI_2);
        Some(to_pose(&Pose3::from_parts(
            frame.translation,
            frame.rotation * unturn,
        )))
    }
}

fn to_vector(v: [f64; 3]) -> Vector {
    Vector::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

fn to_pose(p: &rapier3d::math::Pose) -> Pose {
    let t = p.translation;
    let q = p.rotation;
    Pose {
        position: [f64::from(t.x), f64::from(t.y), f64::from(t.z)],
        orientation: [
            f64::from(q.x),
            f64::from(q.y),
            f64::from(q.z),
            f64::from(q.w),
        ],
    }
}
