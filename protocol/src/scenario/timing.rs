//! The `[firmware]` and `[clocks]` sections of a scenario: how a module uses its parent's state
//! between messages, and each module's own clock (docs/model.md, "Module clocks and the parent's
//! state"; [`crate::clock`]).
//!
//! ```toml
//! [firmware]
//! parent_state = "hold"     # or "extrapolate-local", "extrapolate-synced"
//!
//! [clocks]
//! ppm = 50.0                # rate errors drawn per module, uniform in [-50, +50] ppm
//! offset = 0.5              # start offsets drawn per module, uniform in [0, 0.5] s
//! [[clocks.module]]         # one module's clock, exactly (fields not given are drawn)
//! id = "shoulder"
//! ppm = 100.0
//! ```
//!
//! The draws come from the scenario's seed and the module's index ([`clock_seed`]), so a run
//! stays a pure function of (scenario, seed).

use crate::clock::{ClockPlan, ModuleClock, ParentState};
use crate::quote::name;
use crate::robot::Robot;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The `[firmware]` section.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FirmwareSection {
    /// How the parent's last state is used until the next one arrives (default `hold`, the
    /// paper's firmware).
    #[serde(default)]
    pub parent_state: ParentState,
}

/// Largest rate error, ppm (1 %). Watch crystals are within 20 ppm and cheap ones within 100;
/// 1 % is an RC oscillator, beyond which a "10 ms" tick means nothing.
pub const MAX_PPM: f64 = 10_000.0;

/// Largest start offset, s (an hour).
pub const MAX_OFFSET: f64 = 3_600.0;

/// The `[clocks]` section.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClocksSection {
    /// Rate errors are drawn per module uniformly in [-ppm, +ppm], ppm, in [0, MAX_PPM].
    #[serde(default)]
    pub ppm: f64,
    /// Start offsets are drawn per module uniformly in [0, offset], s, in [0, MAX_OFFSET].
    #[serde(default)]
    pub offset: f64,
    /// Modules whose clock is given, not drawn.
    #[serde(default, rename = "module", skip_serializing_if = "Vec::is_empty")]
    pub modules: Vec<ClockOverride>,
}

/// One `[[clocks.module]]`: a module's clock as given.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClockOverride {
    /// The module's id.
    pub id: String,
    /// Its rate error, ppm, in [-MAX_PPM, MAX_PPM] (not given: drawn).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ppm: Option<f64>,
    /// Its start offset, s, in [0, MAX_OFFSET] (not given: drawn).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

/// A `[clocks]` problem: the field, as in the file, and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {problem}")]
pub struct ClocksSectionError {
    /// `clocks.ppm`, `clocks.offset`, `clocks.module.id`, `clocks.module.ppm`, ...
    pub field: &'static str,
    /// What is wrong with it.
    pub problem: String,
}

/// The seed of module `module`'s clock draws in a run with seed `run_seed` (SplitMix64).
pub fn clock_seed(run_seed: u64, module: usize) -> u64 {
    let mut z = run_seed ^ (module as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x434C_4F43; // "CLOC"
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn in_range(
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
    why: &str,
) -> Result<(), ClocksSectionError> {
    if value.is_finite() && (min..=max).contains(&value) {
        return Ok(());
    }
    Err(ClocksSectionError {
        field,
        problem: format!(
            "{} is outside [{min}, {max}]: {why}",
            crate::quote::value(value)
        ),
    })
}

const PPM_WHY: &str = "a crystal is within 100 ppm; 1 % is an RC oscillator";
const OFFSET_WHY: &str = "s, from 0 to an hour";

impl ClocksSection {
    /// Validates the section against `robot` and draws every module's clock from `run_seed`.
    pub fn plan(&self, robot: &Robot, run_seed: u64) -> Result<ClockPlan, ClocksSectionError> {
        in_range("clocks.ppm", self.ppm, 0.0, MAX_PPM, PPM_WHY)?;
        in_range("clocks.offset", self.offset, 0.0, MAX_OFFSET, OFFSET_WHY)?;
        let mut clocks: Vec<ModuleClock> = (0..robot.len())
            .map(|i| {
                let mut rng = ChaCha8Rng::seed_from_u64(clock_seed(run_seed, i));
                let u_rate: f64 = rng.random();
                let u_offset: f64 = rng.random();
                ModuleClock {
                    rate: self.ppm * (2.0 * u_rate - 1.0),
                    offset: self.offset * u_offset,
                }
            })
            .collect();
        let mut given = vec![false; robot.len()];
        for (n, o) in self.modules.iter().enumerate() {
            let at = |field: &'static str, e: ClocksSectionError| ClocksSectionError {
                field,
                problem: format!("module #{} ({}): {}", n + 1, name(&o.id), e.problem),
            };
            let i = robot.index_of(&o.id).ok_or_else(|| ClocksSectionError {
                field: "clocks.module.id",
                problem: format!("module #{}: no module {} in the robot", n + 1, name(&o.id)),
            })?;
            if std::mem::replace(&mut given[i], true) {
                return Err(ClocksSectionError {
                    field: "clocks.module.id",
                    problem: format!("module #{}: a second clock for {}", n + 1, name(&o.id)),
                });
            }
            if let Some(ppm) = o.ppm {
                in_range("clocks.module.ppm", ppm, -MAX_PPM, MAX_PPM, PPM_WHY)
                    .map_err(|e| at("clocks.module.ppm", e))?;
                clocks[i].rate = ppm;
            }
            if let Some(offset) = o.offset {
                in_range("clocks.module.offset", offset, 0.0, MAX_OFFSET, OFFSET_WHY)
                    .map_err(|e| at("clocks.module.offset", e))?;
                clocks[i].offset = offset;
            }
        }
        Ok(ClockPlan { clocks })
    }
}
