//! Module clocks and the firmware's timing: what each module's own crystal says, and how its
//! firmware uses the parent's state between messages (docs/model.md, "Module clocks and the
//! parent's state").
//!
//! The physics server keeps true time: tick k starts at t_k = k * 10 ms. Module i's clock reads
//! `c_i(t) = offset_i + (1 + rate_i * 1e-6) t` s, its rate error `rate_i` in ppm. The firmware
//! runs once per server tick (the lockstep protocol) and integrates its oscillator across
//! [c_i(t_k), c_i(t_k+1)] of its own time, so its oscillator runs `rate_i` ppm fast in true time.

use crate::message::Tick;
use crate::robot::ModuleIndex;
use crate::units::TICK;
use serde::{Deserialize, Serialize};

/// How a module's firmware uses its parent's last state until the next one arrives (the
/// scenario's `[firmware] parent_state`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum ParentState {
    /// The paper's firmware: the last state received, as it is, until the next one.
    #[default]
    Hold,
    /// The last state rotated along the limit cycle by the time since it arrived, on the child's
    /// own clock (the transit delay is not known).
    ExtrapolateLocal,
    /// The last state rotated by the time since it was stamped, on a clock every module shares
    /// (an ideal piconet clock: an assumption, see docs/model.md).
    ExtrapolateSynced,
}

impl ParentState {
    /// Every policy, in the order the docs list them.
    pub const ALL: [ParentState; 3] = [
        ParentState::Hold,
        ParentState::ExtrapolateLocal,
        ParentState::ExtrapolateSynced,
    ];

    /// The name as written in a scenario.
    pub fn name(self) -> &'static str {
        match self {
            ParentState::Hold => "hold",
            ParentState::ExtrapolateLocal => "extrapolate-local",
            ParentState::ExtrapolateSynced => "extrapolate-synced",
        }
    }
}

impl std::fmt::Display for ParentState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A parent-state policy name that is none of the three.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "firmware.parent_state: \"{0}\" is not \"hold\", \"extrapolate-local\" or \"extrapolate-synced\""
)]
pub struct UnknownParentState(pub String);

impl std::str::FromStr for ParentState {
    type Err = UnknownParentState;
    fn from_str(s: &str) -> Result<ParentState, UnknownParentState> {
        ParentState::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| UnknownParentState(s.to_string()))
    }
}

impl TryFrom<String> for ParentState {
    type Error = UnknownParentState;
    fn try_from(s: String) -> Result<ParentState, UnknownParentState> {
        s.parse()
    }
}

impl From<ParentState> for String {
    fn from(p: ParentState) -> String {
        p.name().to_string()
    }
}

/// One module's clock.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleClock {
    /// Rate error, ppm: the clock gains `rate * 1e-6` s per true second.
    pub rate: f64,
    /// What the clock reads at true time 0, s.
    pub offset: f64,
}

impl ModuleClock {
    /// The ideal clock: no rate error, no offset.
    pub const IDEAL: ModuleClock = ModuleClock {
        rate: 0.0,
        offset: 0.0,
    };

    /// Local seconds per true second.
    pub fn speed(&self) -> f64 {
        1.0 + self.rate * 1e-6
    }

    /// What the clock reads at the start of server tick `tick`, s. (The ideal clock reads
    /// `tick * TICK` exactly.)
    pub fn local(&self, tick: Tick) -> f64 {
        self.offset + (tick as f64 * TICK) * self.speed()
    }

    /// The true time at which the clock reads `local`, s (exact inverse of [`ModuleClock::local`]
    /// for the ideal clock).
    pub fn true_time(&self, local: f64) -> f64 {
        (local - self.offset) / self.speed()
    }
}

/// Every module's clock in one run, by module index (a module past the end has the ideal one).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClockPlan {
    /// The clocks, by module index.
    pub clocks: Vec<ModuleClock>,
}

impl ClockPlan {
    /// Module `module`'s clock.
    pub fn clock(&self, module: ModuleIndex) -> ModuleClock {
        self.clocks
            .get(module)
            .copied()
            .unwrap_or(ModuleClock::IDEAL)
    }

    /// Whether every clock is ideal.
    pub fn is_ideal(&self) -> bool {
        self.clocks.iter().all(|c| *c == ModuleClock::IDEAL)
    }
}

/// What every module's firmware is timed by: the parent-state policy and the clocks.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FirmwareTiming {
    /// How the parent's state is used between messages.
    pub parent_state: ParentState,
    /// Every module's clock.
    pub clocks: ClockPlan,
}

impl FirmwareTiming {
    /// The policy `parent_state` with ideal clocks.
    pub fn with_policy(parent_state: ParentState) -> FirmwareTiming {
        FirmwareTiming {
            parent_state,
            clocks: ClockPlan::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ideal_clock_reads_the_server_ticks_exactly() {
        for k in [0u64, 1, 7, 12_345, 360_000] {
            let local = ModuleClock::IDEAL.local(k);
            assert_eq!(local, k as f64 * TICK);
            assert_eq!(ModuleClock::IDEAL.true_time(local), local);
        }
    }

    #[test]
    fn a_clock_100_ppm_fast_gains_a_tick_in_100_seconds() {
        let c = ModuleClock {
            rate: 100.0,
            offset: 3.0,
        };
        let gained = c.local(10_000) - c.offset - 100.0;
        assert!((gained - TICK).abs() < 1e-9, "{gained}");
        assert!((c.true_time(c.local(10_000)) - 100.0).abs() < 1e-9);
    }

    #[test]
    fn every_policy_name_reads_back_and_a_wrong_one_names_the_field() {
        for p in ParentState::ALL {
            assert_eq!(p.name().parse::<ParentState>(), Ok(p));
        }
        let err = "extrapolate".parse::<ParentState>().expect_err("unknown");
        assert!(err.to_string().contains("firmware.parent_state"), "{err}");
    }
}
