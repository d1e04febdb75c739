//! What a module knows of its parent oscillator between messages.

use crate::oscillator::OscillatorState;
use nalgebra::Vector2;
use protocol::message::{StateMessage, Tick};
use protocol::units::{TAU, TICK};

/// The last parent state received, extrapolated along the limit cycle.
///
/// On its limit cycle an oscillator's state rotates at 1 / tau rad/s with constant radius, so the
/// parent's state a time s after its stamp is its stamped state rotated by s / tau. This is exact
/// once the parent has settled and a good guess during transients; it covers the bus delay, lost
/// packets and the inside of each 10 ms window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParentView {
    /// The message received.
    pub message: StateMessage,
}

impl ParentView {
    /// The parent's state at simulated time `t`, s.
    pub fn state_at(&self, t: f64) -> OscillatorState {
        let since = t - self.message.stamp as f64 * TICK;
        let (s, c) = (since / TAU).sin_cos();
        let (x, v) = (self.message.x, self.message.v);
        Vector2::new(x * c + v * s, v * c - x * s)
    }

    /// Age of the state at tick `now`, ticks (saturating).
    pub fn age(&self, now: Tick) -> u32 {
        u32::try_from(now.saturating_sub(self.message.stamp)).unwrap_or(u32::MAX)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extrapolation_follows_the_unperturbed_solution() {
        let a = 0.6;
        let th0: f64 = 0.3;
        let view = ParentView {
            message: StateMessage {
                origin: 0,
                stamp: 100,
                x: a * th0.sin(),
                v: a * th0.cos(),
            },
        };
        for k in 0..50 {
            let t = 1.0 + f64::from(k) * 0.013;
            let th = th0 + (t - 1.0) / TAU;
            let s = view.state_at(t);
            assert!((s.x - a * th.sin()).abs() < 1e-12);
            assert!((s.y - a * th.cos()).abs() < 1e-12);
        }
    }
}
