//! The servo law on an ODE angular motor, one ODE step at a time (docs/model.md, "The ODE
//! engine").
//!
//! The servo applies `T = clamp(u, +-tau_max) - b omega` with the drive
//! `u = k e + d (rate - omega) + b rate` (`crate::servo`). An ODE motor row drives the joint rate
//! towards a velocity `v` with constraint mixing `cfm`: its torque is `(v - omega') / cfm`
//! (`omega'` the rate at the step's end), bounded by `+-fmax`, solved with the other constraints:
//! a damper of `1 / cfm` N m s/rad, implicit. The law is piecewise linear, and each piece is
//! one such row, chosen from the joint's state at the step's start (as in the rapier engine):
//!
//! - unsaturated (`|u| < tau_max`): `T = k (p - theta') + D (rate - omega')` with `D = d + b` and
//!   `p` the target at the step's end, implicit in the angle too (`theta' = theta + h omega'`):
//!   `T = k (p - theta) + D rate - (h k + D) omega'`, so `cfm = 1 / (h k + D)` and
//!   `v = (k (p - theta) + D rate) / (h k + D)`;
//! - saturated: `T = +-tau_max - b omega' = b (+-omega_max - omega')`: `cfm = 1 / b`,
//!   `v = +-omega_max`.
//!
//! The bound is `tau_max + b |omega|`, the torque-speed line's envelope. Explicit torques
//! (`dJointAddHingeTorque`) would be unstable: the bare lever's `I / (d + b)` is 0.26 ms, and an
//! explicit damper needs steps under twice that. A limp servo is the damper `-b omega'`
//! (unbounded); a locked joint a stiff implicit spring at its angle with the rapier engine's
//! lock constants, unbounded.

use super::super::ServoState;
use crate::config::ServoConfig;
use crate::servo::drive;
use protocol::geometry::HINGE_LIMIT;

/// Stiffness of a locked joint, N m/rad (the rapier engine's).
const LOCK_STIFFNESS: f64 = 400.0;
/// Damping of a locked joint, N m s/rad (the rapier engine's).
const LOCK_DAMPING: f64 = 4.0;

/// One step's motor row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Row {
    /// Target rate, rad/s.
    pub velocity: f64,
    /// Constraint mixing, rad/(N m s): the row is a damper of `1 / cfm`.
    pub cfm: f64,
    /// Torque bound, N m.
    pub max_torque: f64,
}

/// An implicit spring-damper of stiffness `k` (N m/rad) and damping `damping` (N m s/rad)
/// towards the angle `p` (rad) at the step's end and the rate `rate` (rad/s), from the joint at
/// `angle` (rad), over a step of `h` s.
fn spring(k: f64, damping: f64, p: f64, rate: f64, angle: f64, h: f64, max_torque: f64) -> Row {
    let stiff = h * k + damping;
    Row {
        velocity: (k * (p - angle) + damping * rate) / stiff,
        cfm: 1.0 / stiff,
        max_torque,
    }
}

/// The row of a servo in `state` at `elapsed` s into the tick, for a joint at `angle` (rad)
/// turning at `omega` (rad/s), over an ODE step of `h` s. The target is kept inside the hinge
/// range: a servo's pulse range ends where the hinge does.
pub(super) fn row(
    state: &ServoState,
    servo: &ServoConfig,
    elapsed: f64,
    angle: f64,
    omega: f64,
    h: f64,
) -> Row {
    let b = servo.back_emf_damping();
    if let Some(lock) = state.locked {
        return spring(
            LOCK_STIFFNESS,
            LOCK_DAMPING,
            lock,
            0.0,
            angle,
            h,
            f64::INFINITY,
        );
    }
    if state.limp {
        return Row {
            velocity: 0.0,
            cfm: 1.0 / b,
            max_torque: f64::INFINITY,
        };
    }
    let s = state.setpoint;
    let target = s.target + s.rate * elapsed;
    let u = drive(
        servo,
        target.clamp(-HINGE_LIMIT, HINGE_LIMIT),
        s.rate,
        angle,
        omega,
    );
    let max_torque = servo.max_torque + b * omega.abs();
    if u.abs() < servo.max_torque {
        let p = (target + s.rate * h).clamp(-HINGE_LIMIT, HINGE_LIMIT);
        spring(
            servo.stiffness,
            servo.damping + b,
            p,
            s.rate,
            angle,
            h,
            max_torque,
        )
    } else {
        Row {
            velocity: servo.max_speed * u.signum(),
            cfm: 1.0 / b,
            max_torque,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::servo::Setpoint;

    fn servo_at(target: f64, rate: f64) -> ServoState {
        ServoState {
            setpoint: Setpoint { target, rate },
            limp: false,
            locked: None,
        }
    }

    /// The row's torque when the step ends at rate `omega_end` (the angle moving with it).
    fn torque(r: &Row, omega_end: f64) -> f64 {
        ((r.velocity - omega_end) / r.cfm).clamp(-r.max_torque, r.max_torque)
    }

    #[test]
    fn an_unsaturated_row_is_the_servo_law_at_the_steps_end() {
        let servo = ServoConfig::default();
        let b = servo.back_emf_damping();
        let h = 0.002;
        for &(target, rate, angle, omega, omega_end) in &[
            (0.3, 0.0, 0.29, 0.1, 0.05),
            (0.1, 1.5, 0.12, 1.2, 1.3),
            (-0.2, -0.5, -0.15, -0.3, -0.4),
        ] {
            let r = row(&servo_at(target, rate), &servo, 0.0, angle, omega, h);
            // The law with the angle and target both at the step's end.
            let e = (target + rate * h) - (angle + h * omega_end);
            let law = servo.stiffness * e + (servo.damping + b) * (rate - omega_end);
            assert!((torque(&r, omega_end) - law).abs() < 1e-12);
        }
    }

    #[test]
    fn a_saturated_row_is_the_torque_speed_line() {
        let servo = ServoConfig::default();
        let b = servo.back_emf_damping();
        let r = row(&servo_at(1.0, 0.0), &servo, 0.0, 0.0, 2.0, 0.002);
        for omega_end in [0.0, 2.0, 4.0] {
            let line = servo.max_torque - b * omega_end;
            assert!((torque(&r, omega_end) - line).abs() < 1e-12);
        }
        let back = row(&servo_at(-1.0, 0.0), &servo, 0.0, 0.0, 0.0, 0.002);
        assert!((torque(&back, 0.0) + servo.max_torque).abs() < 1e-12);
    }

    #[test]
    fn a_limp_row_is_only_the_back_emf() {
        let servo = ServoConfig::default();
        let state = ServoState {
            limp: true,
            ..servo_at(1.0, 0.0)
        };
        let r = row(&state, &servo, 0.0, 0.0, 0.0, 0.002);
        assert!((torque(&r, 3.0) + servo.back_emf_damping() * 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_locked_row_pulls_back_to_its_angle_whatever_the_setpoint() {
        let servo = ServoConfig::default();
        let state = ServoState {
            locked: Some(0.4),
            ..servo_at(-1.0, 0.0)
        };
        let r = row(&state, &servo, 0.0, 0.39, 0.0, 0.002);
        assert!(torque(&r, 0.0) > 3.0, "{r:?}");
    }
}
