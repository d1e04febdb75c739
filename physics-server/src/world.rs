//! The simulated robot on its ground, whatever engine steps it: build, servo setpoints, world
//! changes, tick stepping, readouts.

use crate::config::WorldConfig;
use crate::engine::{self, AnyEngine, ServoState};
use crate::error::BuildError;
use crate::layout::layout;
use crate::servo::Setpoint;
use crate::terrain::place;
use protocol::pose::Pose;

/// A YaMoR robot in a physics engine ([`WorldConfig::engine`]) on its ground
/// ([`WorldConfig::terrain`]), stepped one 10 ms tick at a time. Every pose is in the ground's
/// frame: `z` along the normal of its slope.
///
/// The world keeps what does not depend on the engine (the configuration in force, each module's
/// servo state, the tick count) and drives one engine (`crate::engine`). Same robot, same
/// configuration and same setpoints give bit-identical trajectories within a process: every
/// engine runs single-threaded, and nothing here iterates a hash map.
pub struct RobotWorld {
    engine: AnyEngine,
    config: WorldConfig,
    servos: Vec<ServoState>,
    ticks: u64,
}

impl RobotWorld {
    /// Checks, without building anything in an engine, that `robot` can be assembled under
    /// `config`: the engine is built in, and the checks of [`build`](Self::build) up to the
    /// initial pose (angles in range, no two parts of different modules interpenetrating). Cheap:
    /// the genetic algorithm calls it on every offspring.
    pub fn check_assembly(robot: &protocol::Robot, config: &WorldConfig) -> Result<(), BuildError> {
        config.validate()?;
        engine::check_built_in(config.engine)?;
        layout(robot, config.collision_shrink).map(|_| ())
    }

    /// Builds the world: the ground, the robot resting on it in its initial pose (every joint at
    /// its module's initial angle), every servo holding that angle.
    pub fn build(robot: &protocol::Robot, config: &WorldConfig) -> Result<RobotWorld, BuildError> {
        config.validate()?;
        engine::check_built_in(config.engine)?;
        let mut layout = layout(robot, config.collision_shrink)?;
        if config.ground {
            place(&mut layout, &config.terrain.relief, config.start);
        }
        let engine = engine::build(&layout, config)?;
        let servos = robot
            .modules
            .iter()
            .map(|module| ServoState {
                setpoint: Setpoint {
                    target: module.angle,
                    rate: 0.0,
                },
                limp: false,
                locked: None,
            })
            .collect();
        Ok(RobotWorld {
            engine,
            config: *config,
            servos,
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

    /// Sets the Coulomb friction coefficient of every contact (the ground's and between
    /// modules). Negative or non-finite values are ignored.
    pub fn set_friction(&mut self, friction: f64) {
        if !friction.is_finite() || friction < 0.0 {
            return;
        }
        self.engine.set_friction(friction);
        self.config.friction = friction;
    }

    /// Sets the gravitational acceleration, m/s^2, pointing down the slope's vertical
    /// (`-z` on level ground).
    pub fn set_gravity(&mut self, gravity: f64) {
        if !gravity.is_finite() {
            return;
        }
        self.config.gravity = gravity;
        self.engine.set_gravity(self::gravity(&self.config));
    }

    /// Tilts the ground: slope `slope` (degrees) climbing towards `direction` (degrees from
    /// `+x`). The ground stays where it is; gravity turns
    /// ([`protocol::scenario::Terrain::up`]), which is the same physics as the ground turning
    /// about the robot, and can happen between any two steps.
    pub fn set_slope(&mut self, slope: f64, direction: f64) {
        if !slope.is_finite() || !direction.is_finite() {
            return;
        }
        self.config.terrain.slope = slope;
        self.config.terrain.slope_direction = direction;
        self.engine.set_gravity(gravity(&self.config));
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

    /// Steps one tick: every servo follows its state for [`WorldConfig::tick`] s.
    pub fn step_tick(&mut self) {
        self.engine.step_tick(&self.servos, &self.config);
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

    /// The configuration in force: the one the world was built with, with the changes since
    /// (friction, gravity, slope).
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// Number of modules.
    pub fn module_count(&self) -> usize {
        self.servos.len()
    }

    /// Pose of the root module's frame (origin on its hinge axis, `+x` along the module).
    pub fn root_pose(&self) -> Pose {
        self.engine.root_pose()
    }

    /// Joint angle of a module, rad: the lever's rotation about the module's `+y` (hinge) axis
    /// relative to its body, the sign convention of `protocol::geometry::lever_pose`. NaN for a
    /// module index out of range.
    pub fn joint_angle(&self, module: usize) -> f64 {
        self.engine.joint_angle(module)
    }

    /// Joint rate of a module, rad/s: the lever's angular velocity relative to its body, along
    /// the hinge axis. NaN for a module index out of range.
    pub fn joint_rate(&self, module: usize) -> f64 {
        self.engine.joint_rate(module)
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
    /// step (drive plus back-EMF), N m. NaN out of range.
    pub fn servo_torque(&self, module: usize) -> f64 {
        self.engine.servo_torque(module)
    }

    /// Lowest point of the robot's collision boxes, m (0 when it rests on the ground; negative
    /// when it sinks into it).
    pub fn lowest_point(&self) -> f64 {
        self.engine.lowest_point()
    }

    /// World pose of every part's box centre, axes along the box's edges, into `out`: two per
    /// module, body then lever, in module order (extra slots are left alone). The boxes are
    /// `protocol::geometry::part_half_extents` (the collision boxes are that, shrunk by
    /// [`WorldConfig::collision_shrink`] per side, about the same centre).
    pub fn part_poses(&self, out: &mut [Pose]) {
        self.engine.part_poses(out);
    }

    /// World pose of a module's body part frame (its module frame). `None` out of range.
    pub fn module_pose(&self, module: usize) -> Option<Pose> {
        self.engine.module_pose(module)
    }
}

/// Gravity in the ground's frame, m/s^2: `-g` along the terrain's vertical. On level ground
/// exactly `(0, 0, -g)`, as before terrains existed.
pub(crate) fn gravity(config: &WorldConfig) -> [f64; 3] {
    let g = config.gravity;
    if config.terrain.slope == 0.0 {
        return [0.0, 0.0, -g];
    }
    let up = config.terrain.up();
    [-g * up[0], -g * up[1], -g * up[2]]
}
