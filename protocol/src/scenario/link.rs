//! The `[link]` section of a scenario: the Bluetooth emulation of every directed link.
//!
//! ```toml
//! [link]                 # defaults for every link (all zero: the plain bus)
//! latency = 20.0         # ms
//! jitter = 5.0           # ms, mean of the exponential tail
//! loss = 0.1             # independent loss probability per message
//! burst = { p = 0.02, r = 0.25 }   # Gilbert-Elliott bursty loss (optional)
//!
//! [[link.override]]      # one directed link; fields not given keep the defaults
//! from = "master"        # a module id or "master"
//! to = "elbow"
//! loss = 0.5
//! ```
//!
//! Links that carry messages: parent -> child (oscillator states), master -> module (parameter
//! vectors) and module -> master (the module's acknowledgements).

use crate::link::{Endpoint, GilbertElliott, LinkPlan, LinkSpec};
use crate::quote::name;
use crate::robot::Robot;
use serde::{Deserialize, Serialize};

/// The `[link]` section.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSection {
    /// Fixed latency of every link, ms.
    #[serde(default)]
    pub latency: f64,
    /// Mean of the exponential latency tail, ms.
    #[serde(default)]
    pub jitter: f64,
    /// Independent loss probability per message.
    #[serde(default)]
    pub loss: f64,
    /// Bursty (Gilbert-Elliott) loss on top of the independent loss.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burst: Option<GilbertElliott>,
    /// Probability that a message arrives twice.
    #[serde(default)]
    pub duplicate: f64,
    /// Probability that a message is held 1-3 ticks longer.
    #[serde(default)]
    pub reorder: f64,
    /// Single directed links that differ from the defaults.
    #[serde(default, rename = "override", skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<LinkOverride>,
}

/// One `[[link.override]]`: a directed link's own parameters; a field not given keeps the
/// section's default.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkOverride {
    /// Sending end: a module id or "master".
    pub from: String,
    /// Receiving end: a module id or "master".
    pub to: String,
    /// Fixed latency, ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub latency: Option<f64>,
    /// Mean of the exponential latency tail, ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jitter: Option<f64>,
    /// Independent loss probability per message.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loss: Option<f64>,
    /// Bursty loss (replaces the default's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burst: Option<GilbertElliott>,
    /// Probability that a message arrives twice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duplicate: Option<f64>,
    /// Probability that a message is held 1-3 ticks longer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reorder: Option<f64>,
}

/// A `[link]` section problem: the field (as in the file) and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSectionError {
    /// `link.<field>` or `link.override`.
    pub field: &'static str,
    /// What is wrong, naming the override and its field.
    pub problem: String,
}

impl LinkSection {
    /// The default spec of every link.
    pub fn defaults(&self) -> LinkSpec {
        LinkSpec {
            latency: self.latency,
            jitter: self.jitter,
            loss: self.loss,
            burst: self.burst,
            duplicate: self.duplicate,
            reorder: self.reorder,
        }
    }

    /// Validates the section against `robot` and resolves it into the run's [`LinkPlan`].
    pub fn plan(&self, robot: &Robot, run_seed: u64) -> Result<LinkPlan, LinkSectionError> {
        let default = self.defaults();
        default.validate().map_err(|e| LinkSectionError {
            field: default_field(e.field),
            problem: e.to_string(),
        })?;
        let mut plan = LinkPlan::uniform(default, run_seed);
        for (i, o) in self.overrides.iter().enumerate() {
            let at = |what: String| LinkSectionError {
                field: "link.override",
                problem: format!(
                    "override #{} ({} -> {}): {what}",
                    i + 1,
                    name(&o.from),
                    name(&o.to)
                ),
            };
            let from = endpoint(robot, &o.from).ok_or_else(|| {
                at(format!(
                    "field 'from': no module {} in the robot (nor \"master\")",
                    name(&o.from)
                ))
            })?;
            let to = endpoint(robot, &o.to).ok_or_else(|| {
                at(format!(
                    "field 'to': no module {} in the robot (nor \"master\")",
                    name(&o.to)
                ))
            })?;
            let carries = match (from, to) {
                (Endpoint::Master, Endpoint::Module(_))
                | (Endpoint::Module(_), Endpoint::Master) => true,
                (Endpoint::Module(a), Endpoint::Module(b)) => robot.modules[b].parent() == Some(a),
                (Endpoint::Master, Endpoint::Master) => false,
            };
            if !carries {
                return Err(at(
                    "no messages travel on this link (states go parent -> child; \
                               the master talks to every module)"
                        .into(),
                ));
            }
            let spec = o.apply(default);
            spec.validate().map_err(|e| at(format!("{e}")))?;
            if plan.overrides.insert((from, to), spec).is_some() {
                return Err(at("a second override of the same link".into()));
            }
        }
        Ok(plan)
    }
}

impl LinkOverride {
    /// `base` with this override's fields.
    pub fn apply(&self, base: LinkSpec) -> LinkSpec {
        LinkSpec {
            latency: self.latency.unwrap_or(base.latency),
            jitter: self.jitter.unwrap_or(base.jitter),
            loss: self.loss.unwrap_or(base.loss),
            burst: self.burst.or(base.burst),
            duplicate: self.duplicate.unwrap_or(base.duplicate),
            reorder: self.reorder.unwrap_or(base.reorder),
        }
    }
}

fn endpoint(robot: &Robot, name: &str) -> Option<Endpoint> {
    if name == "master" {
        return Some(Endpoint::Master);
    }
    robot.index_of(name).map(Endpoint::Module)
}

fn default_field(field: &str) -> &'static str {
    match field {
        "latency" => "link.latency",
        "jitter" => "link.jitter",
        "loss" => "link.loss",
        "duplicate" => "link.duplicate",
        "reorder" => "link.reorder",
        _ => "link.burst",
    }
}
