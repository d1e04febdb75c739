//! The simulated robot on its ground: build, servo setpoints, tick stepping, readouts.

use crate::assemble::{Assembly, HingeHandles, assemble};
use crate::config::WorldConfig;
use crate::error::BuildError;
use crate::layout::layout;
use crate::servo::{Setpoint, limp_command, locked_command, motor_command};
use crate::terrain::place;
use protocol::pose::Pose;
use rapier3d::math::{Mat3, Pose3};
use rapier3d::prelude::*;

/// One module's servo state.
#[derive(Debug, Clone, Copy)]
struct Servo {
    handles: HingeHandles,
    setpoint: Setpoint,
    limp: bool,
    /// Locked at this angle, rad (a failed module "set rigid").
    locked: Option<f64>,
}

/// A YaMoR robot in a rapier world on its ground ([`WorldConfig::terrain`]), stepped one 10 ms
/// tick at a time. Every pose is in the ground's frame: `z` along the normal of its slope.
///
/// Same robot, same configuration and same setpoints give bit-identical trajectories within a
/// process: nothing here iterates a hash map, and rapier runs single-threaded.
pub struct RobotWorld {
    world: PhysicsWorld,
    config: WorldConfig,
    root: RigidBodyHandle,
    servos: Vec<Servo>,
    boxes: Vec<(ColliderHandle, Vector)>,
    ticks: u64,
}

impl RobotWorld {
    /// Checks, without building anything in rapier, that `robot` can be assembled under `config`:
    /// the checks of [`build`](Self::build) up to the initial pose (angles in range, no two parts
    /// of different modules interpenetrating). Cheap: the genetic algorithm calls it on every
    /// offspring.
    pub fn check_assembly(robot: &protocol::Robot, config: &WorldConfig) -> Result<(), BuildError> {
        config.validate()?;
        layout(robot, config.collision_shrink).map(|_| ())
    }

    /// Builds the world: the ground, the robot resting on it in its initial pose (every joint at
    /// its module's initial angle), every servo holding that angle.
    pub fn build(robot: &protocol::Robot, config: &WorldConfig) -> Result<RobotWorld, BuildError> {
        config.validate()?;
        let mut layout = layout(robot, config.collision_shrink)?;
        if config.ground {
            place(&mut layout, &config.terrain.relief, config.start);
        }
        let mut world = PhysicsWorld::new();
        world.gravity = gravity(config);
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
        } = assemble(&mut world, &layout, config);
        let servos = hinges
            .into_iter()
            .zip(&robot.modules)
            .map(|(handles, module)| Servo {
                handles,
                setpoint: Setpoint {
                    target: module.angle,
                    rate: 0.0,
                },
                limp: false,
                locked: None,
            })
            .collect();
        Ok(RobotWorld {
            world,
            config: *config,
            root,
            servos,
            boxes,
            ticks: 0,
        })
    }

    /// Servo command of module `module` for the coming tick: target angle (rad) at the tick's
    /// start and target rate (rad/s). During the tick the servo follows
    /// `target + rate * (t - t_k)`. Out-of-range modules are ignored; non-finite values hold the
    /// previous setpoint.
    pub fn set_setpoint(&mut self, module: usize, target: f64, rate: f64) {
        if let Some(servo) = self.servos.get_mut(module)
            && target.is_finite()
            && rate.is_finite()
        {
            servo.setpoint = Setpoint { target, rate };
        }
    }

    /// Sets the Coulomb friction coefficient of every collider (the ground's and every module
    /// part's), so every contact pair gets `friction` (rapier averages the two).
    pub fn set_friction(&mut self, friction: f64) {
        if !friction.is_finite() || friction < 0.0 {
            return;
        }
        for (_, collider) in self.world.colliders.iter_mut() {
            collider.set_friction(friction as f32);
        }
        self.config.friction = friction;
    }

    /// Sets the gravitational acceleration, m/s^2, pointing down the slope's vertical
    /// (`-z` on level ground).
    pub fn set_gravity(&mut self, gravity: f64) {
        if !gravity.is_finite() {
            return;
        }
        self.config.gravity = gravity;
        self.world.gravity = self::gravity(&self.config);
    }

    /// Tilts the ground: slope `slope` (degrees) climbing towards `direction` (degrees from
    /// `+x`). The ground's colliders stay where they are; gravity turns
    /// ([`protocol::scenario::Terrain::up`]), which is the same physics as the ground turning
    /// about the robot, and can happen between any two steps.
    pub fn set_slope(&mut self, slope: f64, direction: f64) {
        if !slope.is_finite() || !direction.is_finite() {
            return;
        }
        self.config.terrain.slope = slope;
        self.config.terrain.slope_direction = direction;
        self.world.gravity = gravity(&self.config);
    }

    /// Makes a module's servo limp (no drive torque; the back-EMF damping stays) or powers it
    /// again. A powered servo follows its setpoint.
    pub fn set_limp(&mut self, module: usize, limp: bool) {
        if let Some(servo) = self.servos.get_mut(module) {
            servo.limp = limp;
        }
    }

    /// Locks a module's joint at `angle` (rad), as if the module were rigid, or (`None`) gives it
    /// back to its servo. A failed module "set rigid" (the paper's failure experiment) is locked:
    /// its joint no longer yields to the loads that the torque-limited servo could not hold.
    pub fn set_locked(&mut self, module: usize, angle: Option<f64>) {
        if let Some(servo) = self.servos.get_mut(module) {
            servo.locked = angle.filter(|a| a.is_finite());
        }
    }

    /// Steps one tick: [`WorldConfig::steps_per_tick`] rapier steps, each with the motor targets
    /// of its own start time.
    pub fn step_tick(&mut self) {
        let dt = self.config.dt();
        let h = self.config.substep_dt();
        let n = self.config.substeps;
        for step in 0..self.config.steps_per_tick {
            let elapsed = f64::from(step) * dt;
            for (i, servo) in self.servos.iter().enumerate() {
                let (angle, omega) = (self.joint_angle(i), self.joint_rate(i));
                let command = if let Some(angle) = servo.locked {
                    locked_command(angle)
                } else if servo.limp {
                    limp_command(&self.config.servo)
                } else {
                    let s = servo.setpoint;
                    let target = s.target + s.rate * elapsed;
                    motor_command(&self.config.servo, target, s.rate, angle, omega, h, n)
                };
                if let Some(joint) = self
                    .world
                    .impulse_joints
                    .get_mut(servo.handles.drive, false)
                {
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
        self.ticks += 1;
    }

    /// Simulated time, s: ticks stepped times the tick length.
    pub fn time(&self) -> f64 {
        self.ticks as f64 * self.config.tick
    }

    /// Ticks stepped since the build.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The configuration the world was built with.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// Number of modules.
    pub fn module_count(&self) -> usize {
        self.servos.len()
    }

    /// Pose of the root module's frame (origin on its hinge axis, `+x` along the module).
    pub fn root_pose(&self) -> Pose {
        to_pose(self.world.bodies[self.root].position())
    }

    /// Joint angle of a module, rad: the lever's rotation about the module's `+y` (hinge) axis
    /// relative to its body, the sign convention of `protocol::geometry::lever_pose`. NaN for a
    /// module index out of range.
    pub fn joint_angle(&self, module: usize) -> f64 {
        let Some(servo) = self.servos.get(module) else {
            return f64::NAN;
        };
        let h = &servo.handles;
        let (b, l) = (&self.world.bodies[h.body], &self.world.bodies[h.lever]);
        self.world
            .impulse_joints
            .get(h.drive)
            .and_then(|j| j.data.as_revolute())
            .map_or(f64::NAN, |r| f64::from(r.angle(b.rotation(), l.rotation())))
    }

    /// Joint rate of a module, rad/s: the lever's angular velocity relative to its body, along
    /// the hinge axis. NaN for a module index out of range.
    pub fn joint_rate(&self, module: usize) -> f64 {
        let Some(servo) = self.servos.get(module) else {
            return f64::NAN;
        };
        let h = &servo.handles;
        let (b, l) = (&self.world.bodies[h.body], &self.world.bodies[h.lever]);
        let axis = *b.rotation() * h.axis_in_body;
        f64::from((l.angvel() - b.angvel()).dot(axis))
    }

    /// Every joint angle, rad, into `out` (module order; extra slots are left alone).
    pub fn joint_angles(&self, out: &mut [f64]) {
        for (i, slot) in out.iter_mut().enumerate().take(self.servos.len()) {
            *slot = self.joint_angle(i);
        }
    }

    /// Every joint rate, rad/s, into `out` (module order; extra slots are left alone).
    pub fn joint_rates(&self, out: &mut [f64]) {
        for (i, slot) in out.iter_mut().enumerate().take(self.servos.len()) {
            *slot = self.joint_rate(i);
        }
    }

    /// Torque the servo of a module applied on its lever about the hinge axis during the last
    /// solver substep (drive plus back-EMF), N m, from rapier's motor impulse. NaN out of range.
    pub fn servo_torque(&self, module: usize) -> f64 {
        let Some(servo) = self.servos.get(module) else {
            return f64::NAN;
        };
        // Rapier's motor impulse acts on the first body (the module's body): the lever gets
        // the opposite.
        self.world
            .impulse_joints
            .get(servo.handles.drive)
            .map_or(f64::NAN, |j| {
                -f64::from(j.data.motors[JointAxis::AngX as usize].impulse)
                    / self.config.substep_dt()
            })
    }

    /// Lowest point of the robot's collision boxes, m (0 when it rests on the ground; negative
    /// when it sinks into it).
    pub fn lowest_point(&self) -> f64 {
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

    /// World pose of every part's box centre, axes along the box's edges, into `out`: two per
    /// module, body then lever, in module order (extra slots are left alone). The boxes are
    /// `protocol::geometry::part_half_extents` (the collision boxes are that, shrunk by
    /// [`WorldConfig::collision_shrink`] per side, about the same centre). Docked parts share a
    /// rigid body, so each part's pose is its rigid body's pose composed with the part's offset in
    /// it: that is what rapier keeps as the collider's world position.
    pub fn part_poses(&self, out: &mut [Pose]) {
        for (slot, (handle, _)) in out.iter_mut().zip(&self.boxes) {
            *slot = to_pose(self.world.colliders[*handle].position());
        }
    }

    /// World pose of a module's body part frame (its module frame). `None` out of range.
    pub fn module_pose(&self, module: usize) -> Option<Pose> {
        let h = &self.servos.get(module)?.handles;
        let frame = *self.world.bodies[h.body].position()
            * self.world.impulse_joints.get(h.drive)?.data.local_frame1;
        // Undo the joint frame's x -> y turn to get back the module frame.
        let unturn = Rotation::from_rotation_z(-std::f32::consts::FRAC_PI_2);
        Some(to_pose(&Pose3::from_parts(
            frame.translation,
            frame.rotation * unturn,
        )))
    }

    /// The underlying rapier world, read-only (rendering, snapshots, diagnostics).
    pub fn physics(&self) -> &PhysicsWorld {
        &self.world
    }
}

/// Gravity in the ground's frame: `-g` along the terrain's vertical. On level ground exactly
/// `(0, 0, -g)`, as before terrains existed.
fn gravity(config: &WorldConfig) -> Vector {
    let g = config.gravity;
    if config.terrain.slope == 0.0 {
        return Vector::new(0.0, 0.0, -g as f32);
    }
    let up = config.terrain.up();
    Vector::new(
        (-g * up[0]) as f32,
        (-g * up[1]) as f32,
        (-g * up[2]) as f32,
    )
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
