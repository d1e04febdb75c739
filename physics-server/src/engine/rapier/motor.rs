//! The servo law (`crate::servo`) turned into rapier motor parameters, one rapier step at a time.
//!
//! The servo of [`crate::ServoConfig`] applies `T = clamp(u, +-tau_max) - b * omega` with the drive
//! `u = k e + d (rate - omega) + b * rate` (e = target - angle, omega = joint rate,
//! `b = tau_max / omega_max`). It is piecewise linear in the joint's state, and each piece is one
//! rapier `ForceBased` motor row, which rapier solves implicitly (stable even though a bare
//! lever's time constant I / b = 0.6 ms is shorter than a solver substep):
//!
//! - unsaturated (`|u| < tau_max`): `T = k e + (d + b) (rate - omega)`: a motor with stiffness
//!   `k`, damping `d + b`, target velocity `rate`;
//! - saturated (`|u| >= tau_max`): `T = +-tau_max - b omega = b (+-omega_max - omega)`: a motor with
//!   stiffness 0, damping `b`, target velocity `+-omega_max`.
//!
//! The piece is chosen from the state at the start of each rapier step; `T` is continuous across
//! the switch, so a late switch costs little. (Two joints, a clamped PD motor plus an unclamped
//! damper, would need the solver to converge between them: with a 0.075 kg lever, one
//! Gauss-Seidel sweep let the lever spin at 17 rad/s.) The motor's force limit is
//! `tau_max + b |omega|`, the envelope of the torque-speed line, so no shock can draw more.
//!
//! Rapier's implicit motor applies `k (p + h v_t - x_next) + D (v_t - v_next)` at each solver
//! substep of length `h`: it aims at the target advanced by one substep. With `p` fixed over a
//! rapier step of `n` substeps while the true target moves at `rate`, aiming at
//! `p0 + rate h (n - 1) / 2` (`p0` the target at the step's start) zeroes the error on average.

use crate::config::ServoConfig;
use crate::servo::drive;
use protocol::geometry::HINGE_LIMIT;

/// Parameters of a hinge's motor during one rapier step (rapier's f32).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MotorCommand {
    /// Motor target position, rad.
    pub position: f32,
    /// Motor target velocity, rad/s.
    pub velocity: f32,
    /// Stiffness, N m/rad.
    pub stiffness: f32,
    /// Damping, N m s/rad.
    pub damping: f32,
    /// Torque limit, N m.
    pub max_torque: f32,
}

/// A limp servo: no drive, only the back-EMF damping `T = -b omega` (motor terminals shorted),
/// which never exceeds `b |omega|` by itself, so it needs no force limit.
pub(crate) fn limp_command(servo: &ServoConfig) -> MotorCommand {
    MotorCommand {
        position: 0.0,
        velocity: 0.0,
        stiffness: 0.0,
        damping: servo.back_emf_damping() as f32,
        max_torque: f32::MAX,
    }
}

/// Stiffness of a locked joint, N m/rad: 1 N m, more than a servo can give, moves it 2.5 mrad.
pub(crate) const LOCK_STIFFNESS: f32 = 400.0;
/// Damping of a locked joint, N m s/rad.
pub(crate) const LOCK_DAMPING: f32 = 4.0;

/// A locked joint (a failed module set rigid): a stiff, unlimited position motor at `angle` (rad),
/// which rapier solves implicitly.
pub(crate) fn locked_command(angle: f64) -> MotorCommand {
    MotorCommand {
        position: angle as f32,
        velocity: 0.0,
        stiffness: LOCK_STIFFNESS,
        damping: LOCK_DAMPING,
        max_torque: f32::MAX,
    }
}

/// The motor command for one rapier step.
///
/// `target_at_step` is the setpoint's target at the start of the step (rad), `rate` its rate
/// (rad/s), `angle` and `omega` the joint's state (rad, rad/s), `substep_dt` the solver substep (s)
/// and `substeps` their number per step. The commanded position is kept within the hinge range:
/// a servo's pulse range ends where the hinge does, so it never pushes into its own end stop.
pub(crate) fn motor_command(
    servo: &ServoConfig,
    target_at_step: f64,
    rate: f64,
    angle: f64,
    omega: f64,
    substep_dt: f64,
    substeps: u32,
) -> MotorCommand {
    let b = servo.back_emf_damping();
    let target = target_at_step.clamp(-HINGE_LIMIT, HINGE_LIMIT);
    let u = drive(servo, target, rate, angle, omega);
    let max_torque = (servo.max_torque + b * omega.abs()) as f32;
    if u.abs() < servo.max_torque {
        let centred = target + rate * substep_dt * f64::from(substeps.saturating_sub(1)) / 2.0;
        MotorCommand {
            position: centred.clamp(-HINGE_LIMIT, HINGE_LIMIT) as f32,
            velocity: rate as f32,
            stiffness: servo.stiffness as f32,
            damping: (servo.damping + b) as f32,
            max_torque,
        }
    } else {
        MotorCommand {
            position: 0.0,
            velocity: (servo.max_speed * u.signum()) as f32,
            stiffness: 0.0,
            damping: b as f32,
            max_torque,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_servo_at_its_still_target_commands_its_own_angle() {
        let servo = ServoConfig::default();
        let c = motor_command(&servo, 0.3, 0.0, 0.3, 0.0, 0.001, 5);
        assert_eq!(c.position, 0.3f32);
        assert_eq!(c.velocity, 0.0);
        assert_eq!(c.stiffness, servo.stiffness as f32);
        assert_eq!(c.max_torque, 0.73f32);
    }

    #[test]
    fn a_large_error_saturates_into_a_velocity_motor_at_full_speed() {
        let servo = ServoConfig::default();
        let c = motor_command(&servo, 1.0, 0.0, 0.0, 0.0, 0.001, 5);
        assert_eq!(c.stiffness, 0.0);
        assert_eq!(c.velocity, servo.max_speed as f32);
        // At rest the velocity motor delivers b * omega_max = the stall torque.
        let stall = f64::from(c.damping) * f64::from(c.velocity);
        assert!((stall - servo.max_torque).abs() < 1e-6);
        let back = motor_command(&servo, -1.0, 0.0, 0.0, 0.0, 0.001, 5);
        assert_eq!(back.velocity, -servo.max_speed as f32);
    }

    #[test]
    fn a_moving_target_is_aimed_at_mid_step() {
        let servo = ServoConfig::default();
        let (h, n, rate) = (0.001, 5, 0.5);
        let c = motor_command(&servo, 0.0, rate, 0.0, rate, h, n);
        assert!((f64::from(c.position) - rate * h * 2.0).abs() < 1e-7);
        assert_eq!(c.velocity, rate as f32);
    }

    #[test]
    fn the_torque_law_is_continuous_across_saturation() {
        // Just below the clamp, the unsaturated law gives the same torque as the saturated one.
        let servo = ServoConfig::default();
        let b = servo.back_emf_damping();
        let omega = 3.0;
        let e = (servo.max_torque - 1e-9 + servo.damping * omega) / servo.stiffness;
        let lin = motor_command(&servo, e, 0.0, 0.0, omega, 0.001, 1);
        let t_lin = f64::from(lin.stiffness) * e + f64::from(lin.damping) * (0.0 - omega);
        let sat = motor_command(&servo, e + 1e-6, 0.0, 0.0, omega, 0.001, 1);
        let t_sat = f64::from(sat.damping) * (f64::from(sat.velocity) - omega);
        assert!((t_lin - t_sat).abs() < 1e-5, "{t_lin} vs {t_sat}");
        assert!((t_sat - (servo.max_torque - b * omega)).abs() < 1e-5);
    }

    #[test]
    fn commands_stay_inside_the_hinge_range() {
        let servo = ServoConfig::default();
        let c = motor_command(&servo, 3.0, 0.0, HINGE_LIMIT, 0.0, 0.001, 5);
        assert!(f64::from(c.position) <= HINGE_LIMIT as f32 as f64);
    }
}
