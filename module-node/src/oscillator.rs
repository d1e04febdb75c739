//! The CPG's canonical oscillator (paper Eq. 2).

use nalgebra::Vector2;
use protocol::units::{ALPHA, TAU};

/// State (x, v) of an oscillator, stored as the vector's (x, y): x is the output, rad;
/// dx/dt = v / tau, so v is in rad too.
pub type OscillatorState = Vector2<f64>;

/// The nonlinear oscillator of paper Eq. 2:
///
/// ```text
/// tau dx/dt = v
/// tau dv/dt = -alpha ((x^2 + v^2 - E) / E) v - x + p
/// ```
///
/// Unperturbed (p = 0) it converges to x(t) = sqrt(E) sin(t / tau + phi): amplitude sqrt(E) rad,
/// period 2 pi tau = 2 s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    /// E, rad^2: the squared amplitude of the limit cycle.
    pub energy: f64,
    /// Current state (x, v).
    pub state: OscillatorState,
}

impl Oscillator {
    /// An oscillator with energy E (rad^2) starting in `state`.
    pub fn new(energy: f64, state: OscillatorState) -> Self {
        Oscillator { energy, state }
    }

    /// Time derivative of the state (x, v) under perturbation p, per second.
    pub fn derivative(energy: f64, state: &OscillatorState, p: f64) -> OscillatorState {
        let (x, v) = (state.x, state.y);
        let r2 = x * x + v * v;
        let dx = v / TAU;
        let dv = (-ALPHA * ((r2 - energy) / energy) * v - x + p) / TAU;
        Vector2::new(dx, dv)
    }

    /// Amplitude of the limit cycle, rad.
    pub fn amplitude(&self) -> f64 {
        self.energy.sqrt()
    }

    /// Phase theta = atan2(x, v), rad: x = r sin(theta), v = r cos(theta), and theta grows at
    /// 1 / tau on the limit cycle.
    pub fn phase(state: &OscillatorState) -> f64 {
        state.x.atan2(state.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_cycle_is_a_fixed_orbit_of_the_equations() {
        // On x = A sin(t/tau), v = A cos(t/tau) the damping term vanishes and the flow is a pure
        // rotation at 1 / tau.
        let e: f64 = 0.5;
        let a = e.sqrt();
        for k in 0..16 {
            let th = f64::from(k) * 0.4;
            let s = Vector2::new(a * th.sin(), a * th.cos());
            let d = Oscillator::derivative(e, &s, 0.0);
            let expect = Vector2::new(a * th.cos(), -a * th.sin()) / TAU;
            assert!((d - expect).norm() < 1e-12);
        }
    }
}
