//! The link sweep's `[powell]` section (launch/src/experiment/powell.rs runs it).

use protocol::link::LinkSpec;
use protocol::scenario::OptimizerStart;
use serde::{Deserialize, Serialize};

/// The `[powell]` section of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowellSpec {
    /// Simulated minutes per optimisation.
    pub minutes: f64,
    /// Latencies, ms.
    pub latency: Vec<f64>,
    /// Where Powell starts (default: the robot file's gait and a random start).
    #[serde(default = "both_starts")]
    pub starts: Vec<OptimizerStart>,
    /// Seeds (default `[1]`).
    #[serde(default = "first_seed")]
    pub seeds: Vec<u64>,
    /// Independent loss on every link.
    #[serde(default)]
    pub loss: f64,
}

fn both_starts() -> Vec<OptimizerStart> {
    vec![OptimizerStart::Robot, OptimizerStart::Random]
}
fn first_seed() -> Vec<u64> {
    vec![1]
}

impl PowellSpec {
    /// Checks the section within a sweep whose links have `jitter` (ms): the field (as
    /// written) and the problem.
    pub fn validate(&self, jitter: f64) -> Result<(), (&'static str, String)> {
        let max = protocol::scenario::MAX_DURATION / 60.0;
        if !(self.minutes.is_finite() && self.minutes > 0.0 && self.minutes <= max) {
            return Err((
                "powell.minutes",
                format!("{} is not in (0, {max}] simulated minutes", self.minutes),
            ));
        }
        for (which, empty) in [
            ("powell.latency", self.latency.is_empty()),
            ("powell.starts", self.starts.is_empty()),
            ("powell.seeds", self.seeds.is_empty()),
        ] {
            if empty {
                return Err((which, "needs at least one value".into()));
            }
        }
        for &latency in &self.latency {
            LinkSpec {
                latency,
                jitter,
                loss: self.loss,
                ..LinkSpec::default()
            }
            .validate()
            .map_err(|e| {
                let field = if e.field == "loss" {
                    "powell.loss"
                } else {
                    "powell.latency"
                };
                (field, e.to_string())
            })?;
        }
        Ok(())
    }
}
