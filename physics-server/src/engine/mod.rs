//! The boundary between the robot's world and the physics engine that steps it.
//!
//! [`crate::RobotWorld`] holds what does not depend on the engine (the [`WorldConfig`], each
//! module's servo state, the tick count) and drives one [`Engine`]: rapier
//! ([`rapier::RapierEngine`], the default, always built), MuJoCo (`engine/mujoco/`, behind the
//! cargo feature `mujoco`) or ODE (`engine/ode/`, behind the cargo feature `ode`). Every engine is built from the same [`Layout`] (rigid bodies, parts,
//! module frames, already placed on the terrain) and maps the servo law of `crate::servo`
//! (docs/model.md, "The servo") onto its own actuators.

#[cfg(feature = "mujoco")]
mod mujoco;
#[cfg(feature = "ode")]
mod ode;
pub(crate) mod rapier;

use crate::config::WorldConfig;
use crate::error::BuildError;
use crate::layout::Layout;
use crate::servo::Setpoint;
use protocol::pose::Pose;
pub use protocol::scenario::EngineKind;
#[cfg(any(feature = "mujoco", feature = "ode"))]
use rapier3d::na::Isometry3;

/// What one module's servo is asked to do during the coming tick (engine-independent).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ServoState {
    /// Target angle at the tick's start (rad) and target rate during it (rad/s).
    pub setpoint: Setpoint,
    /// No drive torque; the back-EMF damping stays (a dead servo, `DeadServo::Limp`).
    pub limp: bool,
    /// Locked at this angle, rad (a failed module "set rigid"): the joint no longer yields.
    pub locked: Option<f64>,
}

/// One physics engine holding one assembled robot on its ground.
///
/// Poses are in the ground's frame (`z` along the normal of its slope), in module order; every
/// readout of a module index out of range is NaN (or `None`).
pub(crate) trait Engine {
    /// Steps one tick (`config.tick` s), each servo following the servo law of docs/model.md for
    /// its state (module order; as many states as modules).
    fn step_tick(&mut self, servos: &[ServoState], config: &WorldConfig);
    /// Coulomb friction coefficient of every contact from now on (checked finite and >= 0).
    fn set_friction(&mut self, friction: f64);
    /// Gravity vector in the ground's frame, m/s^2 (a slope tilts gravity; checked finite).
    fn set_gravity(&mut self, gravity: [f64; 3]);
    /// Pose of the root module's frame (origin on its hinge axis, `+x` along the module).
    fn root_pose(&self) -> Pose;
    /// Joint angle, rad: the lever's turn about the module's `+y` (hinge) axis relative to its
    /// body, the sign convention of `protocol::geometry::lever_pose`.
    fn joint_angle(&self, module: usize) -> f64;
    /// Joint rate, rad/s: the lever's angular velocity relative to its body, along the hinge.
    fn joint_rate(&self, module: usize) -> f64;
    /// Torque the servo applied on the lever about the hinge during the last step, N m (drive
    /// plus back-EMF).
    fn servo_torque(&self, module: usize) -> f64;
    /// Lowest point of the robot's collision boxes, m (0 resting on level ground).
    fn lowest_point(&self) -> f64;
    /// World pose of every part's box centre, body then lever per module, into `out` (extra
    /// slots are left alone).
    fn part_poses(&self, out: &mut [Pose]);
    /// World pose of a module's body part frame (its module frame).
    fn module_pose(&self, module: usize) -> Option<Pose>;
}

/// An engine of any kind, as [`crate::RobotWorld`] holds it.
pub(crate) type AnyEngine = Box<dyn Engine + Send>;

/// The engines this binary was built with, the default (rapier) first.
pub fn engines_built_in() -> &'static [EngineKind] {
    &[
        EngineKind::Rapier,
        #[cfg(feature = "mujoco")]
        EngineKind::Mujoco,
        #[cfg(feature = "ode")]
        EngineKind::Ode,
    ]
}

/// Whether the binary has `engine`; if not, the error that says how to get it.
pub fn check_built_in(engine: EngineKind) -> Result<(), BuildError> {
    if engines_built_in().contains(&engine) {
        Ok(())
    } else {
        Err(BuildError::EngineMissing { engine })
    }
}

/// The engine's fine reference: today's world under far finer numerics, against which
/// `yamor bench --accuracy` measures every configuration of that engine (docs/model.md, "How
/// accurate the numerics are").
pub fn fine_reference(engine: EngineKind) -> WorldConfig {
    match engine {
        EngineKind::Rapier => rapier::fine_reference(),
        #[cfg(feature = "mujoco")]
        EngineKind::Mujoco => mujoco::fine_reference(),
        #[cfg(feature = "ode")]
        EngineKind::Ode => ode::fine_reference(),
        #[cfg(not(all(feature = "mujoco", feature = "ode")))]
        #[allow(unreachable_patterns)]
        _ => WorldConfig {
            engine,
            ..WorldConfig::default()
        },
    }
}

/// Builds `config.engine` on `layout`.
pub(crate) fn build(layout: &Layout, config: &WorldConfig) -> Result<AnyEngine, BuildError> {
    check_built_in(config.engine)?;
    match config.engine {
        EngineKind::Rapier => Ok(Box::new(rapier::RapierEngine::build(layout, config))),
        #[cfg(feature = "mujoco")]
        EngineKind::Mujoco => mujoco::build(layout, config),
        #[cfg(feature = "ode")]
        EngineKind::Ode => ode::build(layout, config),
        #[cfg(not(all(feature = "mujoco", feature = "ode")))]
        #[allow(unreachable_patterns)]
        _ => Err(BuildError::EngineMissing {
            engine: config.engine,
        }),
    }
}

/// A pose of the project's kind from an f64 isometry.
#[cfg(any(feature = "mujoco", feature = "ode"))]
pub(crate) fn to_pose(p: &Isometry3<f64>) -> Pose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    Pose {
        position: [t.x, t.y, t.z],
        orientation: [q.i, q.j, q.k, q.w],
    }
}
