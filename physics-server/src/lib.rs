//! YaMoR physics: the module model, the servo, the ground, tick stepping, behind one engine
//! boundary.
//!
//! [`RobotWorld::build`] turns a [`protocol::Robot`] into the rigid bodies and hinges of a physics
//! engine ([`WorldConfig::engine`]: rapier3d by default, MuJoCo with the cargo feature `mujoco`,
//! `engine/`) on its ground; [`RobotWorld::set_setpoint`] gives each servo its target angle and
//! rate for the coming tick; [`RobotWorld::step_tick`] advances one bus tick (10 ms); the
//! readouts ([`RobotWorld::root_pose`], [`RobotWorld::joint_angles`], ...) do not allocate. Every
//! constant is a field of [`WorldConfig`] or [`ServoConfig`], documented with its source or the
//! measurement behind it. [`engines_built_in`] lists the engines this binary has.
//!
//! # The model
//!
//! - **Modules**: two boxes per module (body and lever, `protocol::geometry` dimensions), 70 % of
//!   the 0.25 kg in the body (servo, batteries, board: an assumption), 30 % in the lever.
//!   Collision boxes are 0.25 mm smaller per side than the parts, so docked faces never jam.
//! - **Docking** is rigid (Velcro): a child's body part is a collider of the rigid body of the
//!   parent part it is docked on. Rigid bodies: the root's body, plus one per lever carrying the
//!   bodies docked on it. Each module's hinge (axis = module `+y`, limits +-93 degrees) is a
//!   revolute joint between the rigid body holding its body and its lever's (in rapier an
//!   impulse joint), with contacts between the two disabled. Robots whose boxes overlap at build are refused.
//! - **Servo**: `T = clamp(k e + d de/dt + b rate, +-0.73 N m) - b omega`, `b = 0.73 / 6.545`:
//!   a saturating PD drive plus the DC motor's back-EMF, i.e. its torque-speed line (`servo.rs`; `engine/rapier/motor.rs` for how this becomes one implicit
//!   rapier motor row per step).
//! - **World**: `z` up, gravity 9.81 m/s^2 along `-z`, the ground a half-space `z <= 0` with
//!   friction 1.0. The robot starts with the root frame at the origin (identity orientation),
//!   every joint at its initial angle, lifted so its lowest point is at `z = 0`. A scenario's
//!   `[world.terrain]` gives a relief (a heightfield or steps, `terrain.rs`; the robot is lifted
//!   onto it) and a slope, which turns gravity: every pose is then in the ground's frame.
//! - **Numerics** (rapier): 2 rapier steps of 5 ms per tick, 5 solver substeps (1 ms) per step, 6
//!   Gauss-Seidel sweeps per substep, ground contacts at 120 Hz. Single-threaded and free of
//!   hash-map iteration: same inputs give bit-identical trajectories in one process.
//!
//! Units: SI (m, kg, s, rad, N m) everywhere.

pub mod barrier;
mod config;
mod core;
pub mod csv_rows;
mod engine;
mod error;
pub mod faults;
mod layout;
pub mod mjcf;
pub mod node;
pub mod poses;
pub mod records;
mod servo;
pub mod summary;
pub mod telemetry;
mod terrain;
mod world;

pub use config::{ServoConfig, WorldConfig};
pub use core::ServerCore;
pub use csv_rows::CutBack;
pub use engine::{EngineKind, check_built_in, engines_built_in, fine_reference};
pub use error::BuildError;
pub use protocol::pose::Pose;
pub use world::RobotWorld;
