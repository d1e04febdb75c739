//! The servo law, engine-independent (docs/model.md, "The servo").
//!
//! The servo of [`crate::ServoConfig`] applies `T = clamp(u, +-tau_max) - b * omega` with the drive
//! `u = k e + d (rate - omega) + b * rate` (e = target - angle, omega = joint rate,
//! `b = tau_max / omega_max`): a saturating PD drive plus the DC motor's back-EMF, i.e. its
//! torque-speed line. A limp servo delivers only `-b * omega`; a locked joint (a failed module set
//! rigid) no longer yields. Each engine maps this law onto its own actuators (rapier:
//! `engine/rapier/motor.rs`); the setpoint's target moves at its rate during the tick.

use crate::config::ServoConfig;

/// What a module asked its servo to do for the current tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Setpoint {
    /// Target angle at the start of the tick, rad.
    pub target: f64,
    /// Target rate during the tick, rad/s.
    pub rate: f64,
}

/// The drive `u` before the clamp, N m, for a target (rad), target rate (rad/s), joint angle
/// (rad) and joint rate (rad/s).
pub(crate) fn drive(servo: &ServoConfig, target: f64, rate: f64, angle: f64, omega: f64) -> f64 {
    let b = servo.back_emf_damping();
    servo.stiffness * (target - angle) + servo.damping * (rate - omega) + b * rate
}
