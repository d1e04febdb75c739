//! What a module knows of its parent oscillator between messages: the last state received, used
//! as the scenario's `[firmware] parent_state` policy says (docs/model.md, "Module clocks and the
//! parent's state").

use crate::oscillator::OscillatorState;
use nalgebra::Vector2;
use protocol::clock::{ModuleClock, ParentState};
use protocol::message::{StateMessage, Tick};
use protocol::units::{TAU, TICK};

/// The last parent state received, and the tick it arrived at.
///
/// On its limit cycle an oscillator's state rotates at 1 / tau rad/s with constant radius, so the
/// parent's state a time s after a known state is that state rotated by s / tau. The policies
/// differ in which s they know: `hold` uses none (the paper's firmware), `extrapolate-local` the
/// time since the state arrived on the child's own clock, `extrapolate-synced` the time since it
/// was stamped, on a clock all modules share (exact once the parent has settled: it covers the bus
/// delay, lost packets and the inside of each 10 ms window).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParentView {
    /// The message received.
    pub message: StateMessage,
    /// The tick at whose start it was delivered.
    pub arrived: Tick,
}

/// `(x, v)` rotated along the limit cycle by `since` s.
fn rotated(x: f64, v: f64, since: f64) -> OscillatorState {
    let (s, c) = (since / TAU).sin_cos();
    Vector2::new(x * c + v * s, v * c - x * s)
}

impl ParentView {
    /// The parent's state as the firmware sees it at time `local` on the child's clock `clock`,
    /// s, under `policy`.
    pub fn state_at(
        &self,
        policy: ParentState,
        clock: &ModuleClock,
        local: f64,
    ) -> OscillatorState {
        let (x, v) = (self.message.x, self.message.v);
        match policy {
            ParentState::Hold => Vector2::new(x, v),
            ParentState::ExtrapolateLocal => rotated(x, v, local - clock.local(self.arrived)),
            ParentState::ExtrapolateSynced => rotated(
                x,
                v,
                clock.true_time(local) - self.message.stamp as f64 * TICK,
            ),
        }
    }

    /// Age of the state at tick `now`, ticks (saturating).
    pub fn age(&self, now: Tick) -> u32 {
        u32::try_from(now.saturating_sub(self.message.stamp)).unwrap_or(u32::MAX)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(a: f64, th0: f64) -> ParentView {
        ParentView {
            message: StateMessage {
                origin: 0,
                stamp: 100,
                x: a * th0.sin(),
                v: a * th0.cos(),
            },
            arrived: 104,
        }
    }

    #[test]
    fn synced_extrapolation_follows_the_unperturbed_solution() {
        let (a, th0) = (0.6, 0.3);
        let view = view(a, th0);
        for k in 0..50 {
            let t = 1.0 + f64::from(k) * 0.013;
            let th = th0 + (t - 1.0) / TAU;
            let s = view.state_at(ParentState::ExtrapolateSynced, &ModuleClock::IDEAL, t);
            assert!((s.x - a * th.sin()).abs() < 1e-12);
            assert!((s.y - a * th.cos()).abs() < 1e-12);
        }
    }

    #[test]
    fn local_extrapolation_starts_at_arrival_on_the_childs_clock() {
        let (a, th0) = (0.6, 0.3);
        let view = view(a, th0);
        let clock = ModuleClock {
            rate: 200.0,
            offset: 7.0,
        };
        let arrival = clock.local(104);
        for k in 0..20 {
            let local = arrival + f64::from(k) * 0.004;
            let th = th0 + (local - arrival) / TAU;
            let s = view.state_at(ParentState::ExtrapolateLocal, &clock, local);
            assert!((s.x - a * th.sin()).abs() < 1e-12);
            assert!((s.y - a * th.cos()).abs() < 1e-12);
        }
    }

    #[test]
    fn hold_uses_the_state_as_received() {
        let view = view(0.6, 0.3);
        let s = view.state_at(ParentState::Hold, &ModuleClock::IDEAL, 123.0);
        assert_eq!((s.x, s.y), (view.message.x, view.message.v));
    }
}
