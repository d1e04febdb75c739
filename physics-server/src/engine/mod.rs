//! The engine boundary of the contract (a stand-in until the boundary's own file is merged).

#[cfg(feature = "mujoco")]
pub(crate) mod mujoco;

use crate::config::WorldConfig;
use crate::servo::Setpoint;
use protocol::pose::Pose;

/// What one module's servo is asked to do during the coming tick (engine-independent).
#[derive(Debug, Clone, Copy)]
#[allow(dead_code)]
pub(crate) struct ServoState {
    pub setpoint: Setpoint,
    pub limp: bool,
    pub locked: Option<f64>,
}

/// An engine of any kind.
#[allow(dead_code)]
pub(crate) type AnyEngine = Box<dyn Engine + Send>;

/// One physics engine holding one assembled robot on its ground.
#[allow(dead_code)]
pub(crate) trait Engine {
    fn step_tick(&mut self, servos: &[ServoState], config: &WorldConfig);
    fn set_friction(&mut self, friction: f64);
    fn set_gravity(&mut self, gravity: [f64; 3]);
    fn root_pose(&self) -> Pose;
    fn joint_angle(&self, module: usize) -> f64;
    fn joint_rate(&self, module: usize) -> f64;
    fn servo_torque(&self, module: usize) -> f64;
    fn lowest_point(&self) -> f64;
    fn part_poses(&self, out: &mut [Pose]);
    fn module_pose(&self, module: usize) -> Option<Pose>;
}
