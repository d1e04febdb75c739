//! The servo law on a MuJoCo general actuator (docs/model.md, "The MuJoCo engine").
//!
//! The servo applies `T = clamp(u, +-tau_max) - b omega` with the drive
//! `u = k e + d (rate - omega) + b rate` (`crate::servo`). MuJoCo's general actuator with gain
//! `k` and affine bias `(0, -k, -d)` applies `k ctrl - k angle - d omega`, clamped to its force
//! range `+-tau_max`; with `ctrl = target + (d + b) / k * rate` that is exactly `clamp(u)`. The
//! back-EMF `-b omega` is the hinge's damping, outside the clamp as in the law. The implicitfast
//! integrator takes both velocity terms (`d` and `b`) implicitly, so the stiff bare lever
//! (`I / b` = 0.6 ms) is stable at 2 ms steps.
//!
//! A limp servo is the same actuator with no gain and no bias (the back-EMF damping stays); a
//! locked joint (a failed module set rigid) a stiff, unlimited position actuator at the locked
//! angle, with the rapier engine's lock constants.

use crate::config::ServoConfig;

/// Stiffness of a locked joint, N m/rad (the rapier engine's): 1 N m, more than a servo can give,
/// moves it 2.5 mrad.
const LOCK_STIFFNESS: f64 = 400.0;
/// Damping of a locked joint, N m s/rad (the rapier engine's).
const LOCK_DAMPING: f64 = 4.0;

/// Which law a hinge's actuator applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Mode {
    /// The servo law.
    Servo,
    /// No drive.
    Limp,
    /// Held at an angle.
    Locked,
}

/// The actuator's parameters in one mode: gain, the bias's angle and rate coefficients
/// (N m/rad, N m/rad, N m s/rad) and the force limit (N m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Actuator {
    pub gain: f64,
    pub bias_angle: f64,
    pub bias_rate: f64,
    pub force_limit: f64,
}

/// A force limit no lock reaches, N m (MuJoCo wants a finite range).
const UNLIMITED: f64 = 1e9;

/// The actuator of `mode` for `servo`.
pub(super) fn actuator(mode: Mode, servo: &ServoConfig) -> Actuator {
    match mode {
        Mode::Servo => Actuator {
            gain: servo.stiffness,
            bias_angle: -servo.stiffness,
            bias_rate: -servo.damping,
            force_limit: servo.max_torque,
        },
        Mode::Limp => Actuator {
            gain: 0.0,
            bias_angle: 0.0,
            bias_rate: 0.0,
            force_limit: servo.max_torque,
        },
        Mode::Locked => Actuator {
            gain: LOCK_STIFFNESS,
            bias_angle: -LOCK_STIFFNESS,
            bias_rate: -LOCK_DAMPING,
            force_limit: UNLIMITED,
        },
    }
}

/// The control of a powered servo, rad: the target `target` (clamped to the hinge range, as the
/// servo's pulse range ends where the hinge does) plus the rate feed-forward
/// `(d + b) / k * rate` (`rate` in rad/s).
pub(super) fn servo_control(servo: &ServoConfig, target: f64, rate: f64) -> f64 {
    let limit = protocol::geometry::HINGE_LIMIT;
    let b = servo.back_emf_damping();
    target.clamp(-limit, limit) + (servo.damping + b) / servo.stiffness * rate
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The actuator's force for a control, angle and rate, before MuJoCo adds the joint damping.
    fn force(a: &Actuator, ctrl: f64, angle: f64, omega: f64) -> f64 {
        (a.gain * ctrl + a.bias_angle * angle + a.bias_rate * omega)
            .clamp(-a.force_limit, a.force_limit)
    }

    #[test]
    fn the_actuator_with_the_feed_forward_is_the_clamped_servo_drive() {
        let servo = ServoConfig::default();
        let a = actuator(Mode::Servo, &servo);
        for &(target, rate, angle, omega) in &[
            (0.3, 0.0, 0.29, 0.1),
            (0.1, 1.5, 0.12, 1.2),
            (-0.2, -2.0, -0.1, 0.5),
            (1.0, 0.0, 0.0, 0.0),
        ] {
            let ctrl = servo_control(&servo, target, rate);
            let u = crate::servo::drive(&servo, target, rate, angle, omega);
            let expected = u.clamp(-servo.max_torque, servo.max_torque);
            assert!((force(&a, ctrl, angle, omega) - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn a_limp_actuator_applies_nothing() {
        let a = actuator(Mode::Limp, &ServoConfig::default());
        assert_eq!(force(&a, 0.5, -0.3, 2.0), 0.0);
    }
}
