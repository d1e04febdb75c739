//! A link's parameters as scenario files write them.

use serde::{Deserialize, Serialize};

/// Bursty loss: a two-state Gilbert-Elliott chain, stepped once per message.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GilbertElliott {
    /// Probability of going from good to bad, per message.
    pub p: f64,
    /// Probability of going from bad to good, per message (mean burst length 1 / r messages).
    pub r: f64,
    /// Loss probability in the good state.
    #[serde(default)]
    pub loss_good: f64,
    /// Loss probability in the bad state.
    #[serde(default = "one")]
    pub loss_bad: f64,
}

fn one() -> f64 {
    1.0
}

/// One directed link's behaviour. Every field defaults to zero: the plain bus.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Fixed latency, ms.
    #[serde(default)]
    pub latency: f64,
    /// Mean of the exponential latency tail, ms.
    #[serde(default)]
    pub jitter: f64,
    /// Independent loss probability per message.
    #[serde(default)]
    pub loss: f64,
    /// Bursty loss on top of the independent loss.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burst: Option<GilbertElliott>,
    /// Probability that a message arrives twice.
    #[serde(default)]
    pub duplicate: f64,
    /// Probability that a message is held 1-3 ticks longer, so later ones overtake it.
    #[serde(default)]
    pub reorder: f64,
}

/// A link parameter is out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("field '{field}': {value} {problem}")]
pub struct LinkError {
    /// The field, as in scenario files (`burst.p`, ...).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What is wrong.
    pub problem: &'static str,
}

fn probability(field: &'static str, value: f64) -> Result<(), LinkError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(LinkError {
            field,
            value,
            problem: "is not a probability in [0, 1]",
        })
    }
}

fn milliseconds(field: &'static str, value: f64) -> Result<(), LinkError> {
    if value.is_finite() && (0.0..=60_000.0).contains(&value) {
        Ok(())
    } else {
        Err(LinkError {
            field,
            value,
            problem: "is not a delay in [0, 60000] ms",
        })
    }
}

impl LinkSpec {
    /// Checks every field; the error names the first one out of range.
    pub fn validate(&self) -> Result<(), LinkError> {
        milliseconds("latency", self.latency)?;
        milliseconds("jitter", self.jitter)?;
        probability("loss", self.loss)?;
        probability("duplicate", self.duplicate)?;
        probability("reorder", self.reorder)?;
        if let Some(ge) = self.burst {
            probability("burst.p", ge.p)?;
            probability("burst.r", ge.r)?;
            probability("burst.loss_good", ge.loss_good)?;
            probability("burst.loss_bad", ge.loss_bad)?;
            if ge.p > 0.0 && ge.r == 0.0 {
                return Err(LinkError {
                    field: "burst.r",
                    value: ge.r,
                    problem: "must be above 0 when burst.p is (the bad state would never end)",
                });
            }
        }
        Ok(())
    }

    /// Long-run loss rate: independent and bursty loss combined (stationary Gilbert-Elliott).
    pub fn expected_loss(&self) -> f64 {
        let burst = self.burst.map_or(0.0, |ge| {
            if ge.p + ge.r == 0.0 {
                ge.loss_good
            } else {
                (ge.r * ge.loss_good + ge.p * ge.loss_bad) / (ge.p + ge.r)
            }
        });
        1.0 - (1.0 - self.loss) * (1.0 - burst)
    }
}
