//! Adaptive embedded Runge-Kutta-Fehlberg 4(5), the method the paper uses (via GSL's `rkf45`).
//!
//! Why our own and not a crate: each module integrates a 2-D ODE over one 10 ms window a hundred
//! times per simulated second. This 5-stage-pair integrator is a few dozen lines, allocates
//! nothing, owns no time loop (the firmware's tick loop is the time loop), and is plain f64
//! arithmetic in a fixed order, so a module process and the in-process runner produce bit-identical
//! trajectories. ODE crates we looked at own the outer loop or allocate per call.

use nalgebra::SVector;

/// Statistics of one [`Rkf45::integrate`] call.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepStats {
    /// Steps accepted.
    pub accepted: u32,
    /// Steps rejected and retried with a smaller step.
    pub rejected: u32,
    /// The integration gave up: even the smallest step did not give a finite state. The state is
    /// left where the last good step put it.
    pub failed: bool,
}

/// Runge-Kutta-Fehlberg 4(5) with local extrapolation (advances with the 5th-order solution) and
/// the usual step-size control: a step is accepted when every component's error estimate is within
/// `abs_tol + rel_tol * |y|`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rkf45 {
    /// Absolute tolerance per component.
    pub abs_tol: f64,
    /// Relative tolerance per component.
    pub rel_tol: f64,
    /// Step size the next call starts with, s. Adapted as the integration goes.
    pub step: f64,
    /// Smallest step size, s; below it steps are accepted whatever their error (never loops).
    pub min_step: f64,
    /// Largest step size, s.
    pub max_step: f64,
}

impl Default for Rkf45 {
    /// Tolerances of 1e-9 keep the integration error far below every effect we measure
    /// (phase errors of 1e-2 rad, amplitudes to 1e-3) at one or two steps per 10 ms window.
    fn default() -> Self {
        Rkf45 {
            abs_tol: 1e-9,
            rel_tol: 1e-9,
            step: 1e-3,
            min_step: 1e-9,
            max_step: 0.01,
        }
    }
}

// Fehlberg's coefficients.
const C2: f64 = 1.0 / 4.0;
const C3: f64 = 3.0 / 8.0;
const C4: f64 = 12.0 / 13.0;
const C6: f64 = 1.0 / 2.0;
const A21: f64 = 1.0 / 4.0;
const A31: f64 = 3.0 / 32.0;
const A32: f64 = 9.0 / 32.0;
const A41: f64 = 1932.0 / 2197.0;
const A42: f64 = -7200.0 / 2197.0;
const A43: f64 = 7296.0 / 2197.0;
const A51: f64 = 439.0 / 216.0;
const A52: f64 = -8.0;
const A53: f64 = 3680.0 / 513.0;
const A54: f64 = -845.0 / 4104.0;
const A61: f64 = -8.0 / 27.0;
const A62: f64 = 2.0;
const A63: f64 = -3544.0 / 2565.0;
const A64: f64 = 1859.0 / 4104.0;
const A65: f64 = -11.0 / 40.0;
// Fifth-order weights.
const B1: f64 = 16.0 / 135.0;
const B3: f64 = 6656.0 / 12825.0;
const B4: f64 = 28561.0 / 56430.0;
const B5: f64 = -9.0 / 50.0;
const B6: f64 = 2.0 / 55.0;
// Fifth minus fourth order: the error estimate.
const E1: f64 = 1.0 / 360.0;
const E3: f64 = -128.0 / 4275.0;
const E4: f64 = -2197.0 / 75240.0;
const E5: f64 = 1.0 / 50.0;
const E6: f64 = 2.0 / 55.0;

impl Rkf45 {
    /// Integrates dy/dt = f(t, y) from `t0` to `t1` (s), starting at `y`, which it updates.
    pub fn integrate<const N: usize, F>(
        &mut self,
        f: F,
        t0: f64,
        t1: f64,
        y: &mut SVector<f64, N>,
    ) -> StepStats
    where
        F: Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        let mut stats = StepStats::default();
        let mut t = t0;
        let mut h = self.step.clamp(self.min_step, self.max_step);
        while t1 - t > 1e-12 {
            let last = t + h >= t1;
            let h_try = if last { t1 - t } else { h };
            let (y_new, err) = Self::stage(&f, t, y, h_try);
            // `f64::max` drops NaN, so a NaN error (an overflowed step) would read as no error:
            // a step whose result is not finite has an infinite error ratio.
            let ratio = if y_new.iter().all(|v| v.is_finite()) {
                (0..N)
                    .map(|i| {
                        err[i].abs()
                            / (self.abs_tol + self.rel_tol * y[i].abs().max(y_new[i].abs()))
                    })
                    .fold(
                        0.0,
                        |m, r| if r.is_nan() { f64::INFINITY } else { m.max(r) },
                    )
            } else {
                f64::INFINITY
            };
            let factor = if ratio > 0.0 {
                (0.9 * ratio.powf(-0.2)).clamp(0.2, 5.0)
            } else {
                5.0
            };
            if ratio <= 1.0 || (h_try <= self.min_step && ratio.is_finite()) {
                stats.accepted += 1;
                t = if last { t1 } else { t + h_try };
                *y = y_new;
                // A step clipped to end the window says little about the next one: keep `h`
                // unless the error asks for a smaller step.
                if !last || factor < 1.0 {
                    h = (h_try * factor).clamp(self.min_step, self.max_step);
                }
            } else if h_try <= self.min_step {
                // Not even the smallest step gives a finite result: leave `y` as it was.
                stats.failed = true;
                break;
            } else {
                stats.rejected += 1;
                let shrink = if ratio.is_finite() { factor } else { 0.2 };
                h = (h_try * shrink).clamp(self.min_step, self.max_step);
            }
        }
        self.step = h;
        stats
    }

    /// One Fehlberg step of size `h`: the 5th-order solution and the error estimate.
    fn stage<const N: usize, F>(
        f: &F,
        t: f64,
        y: &SVector<f64, N>,
        h: f64,
    ) -> (SVector<f64, N>, SVector<f64, N>)
    where
        F: Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        let k1 = f(t, y);
        let k2 = f(t + C2 * h, &(y + k1 * (A21 * h)));
        let k3 = f(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h));
        let k4 = f(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h));
        let k5 = f(
            t + h,
            &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
        );
        let k6 = f(
            t + C6 * h,
            &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
        );
        let y_new = y + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
        let err = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6) * h;
        (y_new, err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn exponential_decay_matches_the_analytic_solution() {
        let mut rk = Rkf45::default();
        let mut y = SVector::<f64, 1>::new(1.0);
        let mut t = 0.0;
        for _ in 0..300 {
            rk.integrate(|_, y| -y * 2.0, t, t + 0.01, &mut y);
            t += 0.01;
        }
        assert!((y[0] - (-6.0f64).exp()).abs() < 1e-8, "{}", y[0]);
    }

    #[test]
    fn a_harmonic_oscillator_keeps_its_energy_over_many_windows() {
        let mut rk = Rkf45::default();
        let mut y = Vector2::new(0.0, 1.0);
        let mut t = 0.0;
        for _ in 0..2000 {
            rk.integrate(
                |_, s| Vector2::new(s.y * 3.0, -s.x * 3.0),
                t,
                t + 0.01,
                &mut y,
            );
            t += 0.01;
        }
        assert!((y.norm() - 1.0).abs() < 1e-7, "{}", y.norm());
        assert!((y.x - (3.0 * t).sin()).abs() < 1e-6);
    }

    #[test]
    fn a_tiny_energy_far_from_its_cycle_stays_finite() {
        // E = 1e-6 with r = 1: the v equation is stiff (rate ~ 3e6 / s).
        let mut rk = Rkf45::default();
        let mut y = Vector2::new(0.9, 0.35);
        let mut t = 0.0;
        for _ in 0..20 {
            let stats = rk.integrate(
                |_, s| crate::Oscillator::derivative(1e-6, s, 0.0),
                t,
                t + 0.01,
                &mut y,
            );
            assert!(!stats.failed);
            t += 0.01;
        }
        assert!(y.x.is_finite() && y.y.is_finite(), "{y:?}");
        // v collapses at once; x creeps towards the cycle only at d(x^2)/dt ~ -2 E / tau.
        assert!(y.y.abs() < 1e-3 && (y.x - 0.9).abs() < 0.1, "{y:?}");
    }

    #[test]
    fn an_energy_too_small_for_the_smallest_step_fails_and_keeps_the_last_finite_state() {
        // E = 3e-10 (below protocol::units::MIN_ENERGY): the v equation's rate ~ 5e9 / s makes
        // even the 1e-9 s step unstable; the state must never become NaN or infinite.
        let mut rk = Rkf45::default();
        let mut y = Vector2::new(0.9, 0.9);
        let mut failed = false;
        let mut t = 0.0;
        for _ in 0..3 {
            let stats = rk.integrate(
                |_, s| crate::Oscillator::derivative(3e-10, s, 0.0),
                t,
                t + 0.01,
                &mut y,
            );
            failed |= stats.failed;
            assert!(y.x.is_finite() && y.y.is_finite(), "{y:?}");
            t += 0.01;
        }
        assert!(failed, "the integration cannot have succeeded");
    }

    #[test]
    fn a_stiff_start_is_rejected_and_retried_with_smaller_steps() {
        let mut rk = Rkf45 {
            step: 0.01,
            ..Rkf45::default()
        };
        let mut y = SVector::<f64, 1>::new(1.0);
        let stats = rk.integrate(|_, y| -y * 500.0, 0.0, 0.01, &mut y);
        assert!(stats.rejected > 0);
        assert!((y[0] - (-5.0f64).exp()).abs() < 1e-7, "{}", y[0]);
    }
}
